"""``fswgen emit``: C99 and numba code of the exact and the simplified model."""

from __future__ import annotations

from pathlib import Path

import click

from fswgen.cli.options import (
    Progress,
    check_factor,
    load_robot_with_warnings,
    model_dir_option,
    quiet_option,
    robot_option,
)
from fswgen.errors import FswgenError
from fswgen.io.files import atomic_write_text

LANGUAGES = ("c", "numba")


@click.command()
@robot_option
@click.option("--kt", type=float, default=None, help="Step 2 factor (default 0.05).")
@click.option("--kp", type=float, default=None, help="Step 3 factor (default 0.01).")
@click.option("--kw", type=float, default=None, help="kw factor on M_ki qdd_i of T (default 0).")
@click.option("--norm", type=click.Choice(["max", "sum", "rms"]), default=None, help="Mapping g of eq. 3.31.")
@click.option(
    "--from",
    "from_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Emit this simplified.json instead of simplifying again.",
)
@click.option(
    "--exact-only",
    is_flag=True,
    help="Only the exact model (M, H, G, T, Me, JtF; the observer on M, H): no simplification is run.",
)
@click.option("--lang", default="c,numba", show_default=True, help="Comma-separated: c, numba.")
@click.option("--cmake", is_flag=True, help="Also write a CMakeLists.txt building the C code as a static library.")
@click.option(
    "--out",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Folder of the generated code.",
)
@model_dir_option
@quiet_option
def emit(robot_path, kt, kp, kw, norm, from_path, exact_only, lang, cmake, out, model_dir, quiet) -> None:
    """C99 and numba code of the exact and the simplified model (M, H, G, T, Me, Ms, Hs, Ts)."""
    from fswgen.dynamics.cache import model_for
    from fswgen.emit.program import cmake_file, emitted_files
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.simplified_json import read_simplified, simplification_from
    from fswgen.simplify.steps import Settings, simplify

    languages = [x.strip() for x in lang.split(",") if x.strip()]
    for x in languages:
        if x not in LANGUAGES:
            raise FswgenError(f"--lang: unknown language '{x}' (c, numba)")
    if cmake and "c" not in languages:
        raise FswgenError("--cmake: builds the C code; add c to --lang")
    robot = load_robot_with_warnings(robot_path)
    progress = Progress(quiet)
    if exact_only and (from_path is not None or any(v is not None for v in (kt, kp, kw, norm))):
        raise FswgenError("--exact-only: no simplification is emitted; drop --from/--kt/--kp/--kw/--norm")
    if exact_only:
        model, result = model_for(robot, model_dir, progress=progress.stage)[0], None
    elif from_path is not None:  # every input checked before the model is derived
        if any(v is not None for v in (kt, kp, kw, norm)):
            raise FswgenError("--from: give either --from or --kt/--kp/--kw/--norm, not both")
        data = read_simplified(from_path, robot)
        model = model_for(robot, model_dir, progress=progress.stage)[0]
        result = simplification_from(data, model, from_path)
    else:
        settings = Settings().updated(kt=kt, kp=kp, kw=kw, norm=norm)
        for name in ("kt", "kp", "kw"):
            check_factor(name, getattr(settings, name))
        model = model_for(robot, model_dir, progress=progress.stage)[0]
        progress.stage(f"simplifying over the joint limits (kt {settings.kt:g}, kp {settings.kp:g})")
        result = simplify(model, box_from_limits(robot), settings)
    progress.stage("emitting " + " and ".join(languages))
    files = emitted_files(model, result, languages)
    if cmake:
        files["CMakeLists.txt"] = cmake_file(robot.name)
    folder = Path(out)
    for name in sorted(files):
        atomic_write_text(folder / name, files[name])
        click.echo(f"wrote {folder / name}")
