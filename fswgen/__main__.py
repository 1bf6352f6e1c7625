"""``python -m fswgen``: the same command line as the ``fswgen`` script."""

from fswgen.cli import main

main()
