"""The FSW cell on 7 axes: the KR500 on a linear track (tests/data/kr500_track.yaml), a redundant
arm, through the whole force-control path of the thesis' chapter 5 on the command line."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from fswgen.cli import main

DATA = Path(__file__).resolve().parent / "data"
PROCESS = Path(__file__).resolve().parents[1] / "robots" / "processes" / "al6082_nonlinear.yaml"
START = "1.5,-2.007,0.942"
"""The thesis' seam start moved 1.64 m along the track (at its own start, the carriage is at its limit)."""


@pytest.mark.slow  # builds and compiles a 7-axis cell
def test_the_force_loop_holds_9_kN_on_a_kr500_on_a_track(tmp_path, capsys):
    """trajectory linear, design-force --plant cell and simulate --force-control on the 7-axis cell:
    the seam's joint rates are J⁺ of the seam's velocity, the design linearises the cell through J⁺,
    and the controller it designs holds the axial force of the nonlinear process model at the
    desired 9 kN (the last second's mean within 1 %, its standard deviation under 1 %). Before, the
    seam refused every point as singular and the cell's 6-joint corrections failed on J's shape."""
    robot = DATA / "kr500_track.yaml"
    seam, controller, log = tmp_path / "seam.csv", tmp_path / "fc.json", tmp_path / "log.csv"
    model_dir = ["--model-dir", str(tmp_path / "cache"), "--quiet"]
    for args in (
        ["trajectory", "linear", "-r", str(robot), "--start", START, "--duration", "4", "--out", str(seam)],
        ["design-force", "-r", str(robot), "--plant", "cell", "--start", START, "--json", str(controller), *model_dir],
        [
            *["simulate", "-r", str(robot), "--trajectory", str(seam), "--process", str(PROCESS)],
            *["--force-control", str(controller), "--observer", "none", "--out", str(log), *model_dir],
        ],
    ):
        with pytest.raises(SystemExit) as exc:
            main(args if args[0] != "trajectory" else [*args, "--quiet"])
        assert exc.value.code == 0, (args[0], capsys.readouterr().err)
    rows = list(csv.DictReader(log.open()))
    t = np.array([float(r["t"]) for r in rows])
    fz = np.array([float(r["Fz"]) for r in rows])
    last = fz[t >= t[-1] - 1.0]
    assert abs(np.mean(last) / 9000.0 - 1.0) < 0.01 and np.std(last) < 90.0, (np.mean(last), np.std(last))
