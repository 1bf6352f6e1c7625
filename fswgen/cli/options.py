"""What the commands share: the robot option, option groups, argument parsing and output helpers."""

from __future__ import annotations

import contextlib
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from fswgen.errors import FswgenError
from fswgen.io.files import atomic_write_bytes
from fswgen.io.text_table import text_table

if TYPE_CHECKING:
    import numpy as np

    from fswgen.robot import Robot


class Finite(click.FloatRange):
    """A finite number, optionally within a range (click's FloatRange lets NaN through: every
    comparison with NaN is false)."""

    name = "number"

    def convert(self, value, param, ctx):
        result = super().convert(value, param, ctx)
        if not math.isfinite(result):
            self.fail(f"{value!r} is not a finite number.", param, ctx)
        return result


SPEED_UNITS = {"m/s": 1.0, "mm/s": 1e-3, "mm/min": 1e-3 / 60.0}
"""The units a speed option takes, in m/s."""


class Speed(click.ParamType):
    """A positive speed with its unit, returned in m/s: ``0.0067m/s``, ``6.7mm/s`` or ``400mm/min``
    (the welding-speed unit of FSW datasheets). A bare number is the old mm/min spelling: still
    read as mm/min, with a deprecation warning."""

    name = "speed"

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        text = str(value).strip().replace(" ", "")
        for unit, factor in sorted(SPEED_UNITS.items(), key=lambda item: -len(item[0])):
            if text.endswith(unit):
                number, scale = text[: -len(unit)], factor
                break
        else:
            number, scale = text, None
        try:
            magnitude = float(number)
        except ValueError:
            self.fail(f"{value!r} is not a speed: write e.g. 400mm/min, 6.7mm/s or 0.0067m/s", param, ctx)
        if not math.isfinite(magnitude) or magnitude <= 0:
            self.fail(f"{value!r} is not a positive finite speed.", param, ctx)
        if scale is None:
            click.echo(
                f"warning: {param.opts[0] if param else 'speed'} {value}: a bare number is the deprecated "
                f"mm/min spelling; write the unit ({value}mm/min, or SI: {magnitude / 60000:.6g}m/s)",
                err=True,
            )
            scale = SPEED_UNITS["mm/min"]
        return magnitude * scale


POSITIVE = Finite(min=0, min_open=True)
NON_NEGATIVE = Finite(min=0)


def robot_option(function):
    """``--robot/-r FILE`` and ``--payload FILE`` (kept for :func:`load_robot_with_warnings`)."""
    function = click.option(
        "--payload",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        expose_value=False,
        callback=_keep_payload,
        help="A payload file ({payload: {frame, mass, com, inertia}}, or a list) added to the robot's, "
        "e.g. the spindle of the day.",
    )(function)
    return click.option(
        "--robot",
        "-r",
        "robot_path",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        help="Robot file (YAML). Default: the bundled KUKA KR500-2MT.",
    )(function)


def _keep_payload(context: click.Context, _param, value):
    context.meta["fswgen.payload"] = value
    return value


def model_dir_option(function):
    return click.option(
        "--model-dir",
        type=click.Path(file_okay=False, path_type=Path),
        default=None,
        help="Folder of the model cache (model.json, compiled cells). Default: this robot file's folder "
        "in the user cache (~/.cache/fswgen; FSWGEN_CACHE overrides).",
    )(function)


def old_out_option(function):
    """``--out`` where it named the model cache (info, derive, check): kept, with a warning."""
    return click.option(
        "--out", "old_out", type=click.Path(file_okay=False, path_type=Path), default=None, hidden=True
    )(function)


def model_dir_from(model_dir: Path | None, old_out: Path | None) -> Path | None:
    """--model-dir, or the deprecated --out of the command line."""
    if old_out is not None:
        click.echo("warning: --out for the model folder is deprecated here: use --model-dir", err=True)
        return model_dir if model_dir is not None else old_out
    return model_dir


def load_robot_with_warnings(robot_path: Path | None, always: bool = False) -> Robot:
    """The robot file (default the bundled KR500), its warnings printed on stderr the first time
    this robot file is used with this user cache (``always``: every time); ``fswgen info`` lists
    them in its output as well."""
    from fswgen.dynamics.cache import default_model_dir
    from fswgen.robot import bundled_robot_path, load_robot

    context = click.get_current_context(silent=True)
    payload = context.meta.get("fswgen.payload") if context is not None else None
    robot = load_robot(robot_path if robot_path is not None else bundled_robot_path(), payload)
    if not robot.warnings:
        return robot
    marker = default_model_dir(robot) / "warnings-shown"
    if always or not marker.exists():
        for warning in robot.warnings:
            click.echo(f"warning: {warning}", err=True)
        try:
            marker.parent.mkdir(parents=True, exist_ok=True)
            marker.write_text("\n".join(robot.warnings) + "\n", encoding="utf-8")
        except OSError:
            pass  # a cache that cannot be written: the warnings come again next time
    return robot


def parse_vector(text: str, option: str, count: int, degrees_mask: list[bool] | None = None) -> np.ndarray:
    """``count`` finite numbers separated by commas or blanks; masked entries from degrees to radians."""
    import numpy as np

    parts = [p for p in text.replace(",", " ").split() if p]
    if len(parts) != count:
        raise FswgenError(f"{option}: expected {count} values, got {len(parts)}")
    values = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise FswgenError(f"{option}: '{part}' is not a number") from None
        if not math.isfinite(value):
            raise FswgenError(f"{option}: '{part}' is not finite")
        values.append(value)
    array = np.array(values)
    if degrees_mask is not None:
        array = np.where(degrees_mask, np.radians(array), array)
    return array


def revolute_mask(robot: Robot) -> list[bool]:
    return [f.sigma == 0 for f in robot.joint_frames]


def joint_out(robot: Robot, q, deg: bool) -> list[float]:
    """Joint values for printing: revolute joints in degrees with ``deg``."""
    return [math.degrees(v) if deg and rev else float(v) for v, rev in zip(q, revolute_mask(robot), strict=True)]


def check_factor(name: str, value: float) -> float:
    if not math.isfinite(value) or value < 0:
        raise FswgenError(f"--{name}: must be a non-negative number, got {value}")
    return value


def float_list(text: str, option: str) -> list[float]:
    values = []
    for part in text.split(","):
        try:
            values.append(check_factor(option, float(part)))
        except ValueError:
            raise FswgenError(f"--{option}: '{part}' is not a number") from None
    return values


def table(headers: list[str], rows: list[list[str]]) -> str:
    return "\n".join(text_table(headers, rows))


def write_figures(folder: Path, figures: dict[str, bytes]) -> None:
    for name, data in figures.items():
        atomic_write_bytes(Path(folder) / name, data)


FRAMES_FIGURE = "frames.png, the modified-DH frames at q = 0 (to check the robot file)"


def write_frames_figure(robot: Robot, plots_dir: Path | None) -> None:
    """frames.png into ``plots_dir`` (nothing without one), and say so."""
    if plots_dir is None:
        return
    from fswgen.plots import frames_figure

    write_figures(plots_dir, {"frames.png": frames_figure(robot)})
    click.echo(f"frames: {Path(plots_dir) / 'frames.png'}", err=True)


def simplification_options(function):
    """--kt --kp --kw --norm --form --trajectory --margin --points --seed --quiet (simplify, check)."""
    for option in reversed(
        [
            click.option("--kt", type=float, default=None, help="Step 2 factor (eq. 3.31). Default 0.05."),
            click.option("--kp", type=float, default=None, help="Step 3 factor (eq. 3.32). Default 0.01."),
            click.option(
                "--kw", type=float, default=None, help="Factor on the products M_ki qdd_i of T (eq. 3.40). Default 0."
            ),
            click.option(
                "--norm",
                type=click.Choice(["max", "sum", "rms"]),
                default=None,
                help="Mapping g of eq. 3.31. Default max.",
            ),
            click.option(
                "--form",
                type=click.Choice(["auto", "harmonic"]),
                default=None,
                help="Ms, Hs, Ts: auto = step 4, the exact recursion with its negligible nodes fixed, where that "
                "is cheaper than the harmonic sums; harmonic = the sums of steps 1-3. Default auto.",
            ),
            click.option(
                "--trajectory",
                "trajectories",
                multiple=True,
                type=click.Path(dir_okay=False, path_type=Path),
                help="Trajectory CSV (repeatable): the box becomes the union of their ranges; errors along each.",
            ),
            click.option(
                "--margin",
                type=NON_NEGATIVE,
                default=0.0,
                show_default=True,
                help="Widen the trajectories' box by this fraction of each interval's width on both sides.",
            ),
            click.option(
                "--points",
                type=click.IntRange(1),
                default=100_000,
                show_default=True,
                help="Random states for the error analysis.",
            ),
            click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random states."),
            click.option("--quiet", is_flag=True, help="No progress lines on stderr."),
        ]
    ):
        function = option(function)
    return function


def filter_options(function):
    """The zero-phase filter chain of §4.5 (filter, identify)."""
    for option in reversed(
        [
            click.option(
                "--rpm", type=POSITIVE, default=1100.0, show_default=True, help="Spindle speed Ω (band-stops)."
            ),
            click.option(
                "--median",
                type=click.IntRange(min=1),
                default=5,
                show_default=True,
                help="Median window (samples, odd).",
            ),
            click.option(
                "--average",
                type=click.IntRange(min=1),
                default=5,
                show_default=True,
                help="Moving average (samples, odd).",
            ),
            click.option("--lowpass", type=POSITIVE, default=8.3, show_default=True, help="Butterworth cut-off (Hz)."),
        ]
    ):
        function = option(function)
    return function


def filter_settings(rpm, median, average, lowpass):
    from fswgen.fsw.filters import FilterSettings

    settings = FilterSettings(median=median, average=average, spindle_rpm=rpm, lowpass=lowpass)
    settings.check()
    return settings


class Progress:
    """What a long command is doing, on stderr: on a terminal a bar with an estimate of the time
    left (when the number of steps is known), otherwise one plain line per stage; nothing with
    ``--quiet``. Outputs go to stdout, so piping them stays clean."""

    def __init__(self, quiet: bool, label: str = "fswgen") -> None:
        self.quiet, self.label = quiet, label
        self.terminal = sys.stderr.isatty()

    def stage(self, text: str) -> None:
        """One line: what starts now."""
        if not self.quiet:
            click.echo(f"{self.label}: {text}", err=True)

    def steps(self, count: int, text: str):
        """A context manager for ``count`` steps: ``.update(1)`` after each."""
        if self.quiet or not self.terminal:
            self.stage(f"{text} ({count} steps)" if count > 2 else text)
            return _NoBar()
        return click.progressbar(length=count, label=f"{self.label}: {text}", file=sys.stderr, show_eta=True)


class _NoBar:
    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def update(self, steps: int, current_item=None) -> None:
        return None


def json_option(what: str):
    """``--json FILE``, the one JSON convention of every command: write ``what`` to FILE; ``--json``
    alone or ``--json -`` prints it on stdout instead, the text then going to stderr."""

    def decorate(function):
        return click.option(
            "--json",
            "json_target",
            type=click.Path(dir_okay=False, allow_dash=True, path_type=Path),
            is_flag=False,
            flag_value="-",
            default=None,
            metavar="FILE",
            help=f"Write {what} to FILE; --json alone (or -) prints it on stdout instead of the text.",
        )(function)

    return decorate


def json_to_stdout(target: Path | None) -> bool:
    return target is not None and str(target) == "-"


@contextlib.contextmanager
def text_output(target: Path | None):
    """The command's text on stdout, or on stderr when ``--json -`` puts the JSON on stdout."""
    if json_to_stdout(target):
        with contextlib.redirect_stdout(sys.stderr):
            yield
    else:
        yield


def write_json(target: Path | None, text: str, label: str) -> None:
    """The JSON to ``--json``'s file (atomically, then says so) or to stdout."""
    if target is None:
        return
    if json_to_stdout(target):
        click.echo(text, nl=not text.endswith("\n"))
        return
    from fswgen.io.files import atomic_write_text

    atomic_write_text(target, text)
    click.echo(f"{label}: {target}")


def plots_option(what: str):
    """``--plots DIR``, the one figure convention: ``what`` says which figures go there."""

    def decorate(function):
        return click.option(
            "--plots",
            "plots_dir",
            type=click.Path(file_okay=False, path_type=Path),
            default=None,
            help=f"Write {what} into this folder.",
        )(function)

    return decorate


def poles_option(function):
    """``--poles p1,p2,p3``: the simulated cabinet's joint-loop poles (simulate, design-force)."""
    return click.option(
        "--poles",
        "poles_text",
        default=None,
        help="The simulated cabinet's joint-loop poles p1,p2,p3 (rad/s, eq. 5.80; a complex pair as "
        "-27+20j,-27-20j; default: the robot file's drives.cascade_poles, else -15,-50,-80).",
    )(function)


def design_start_option(function):
    """``--start x,y,z``: where the cell's 2 mm steps are made and the force loop is designed."""
    return click.option(
        "--start",
        "start_text",
        default=None,
        help="The tool position x,y,z (m, tool down) of the cell's 2 mm steps and the design: the linear "
        "seam's start. Default: the thesis' IS1709J start (-0.14,-2.007,0.942).",
    )(function)


def design_start(start_text: str | None) -> tuple[float, float, float] | None:
    """The ``--start`` point, or None for the thesis' seam start."""
    if start_text is None:
        return None
    x, y, z = (float(v) for v in parse_vector(start_text, "--start", 3))
    return (x, y, z)


def robot_with_poles(robot: Robot, poles_text: str | None) -> Robot:
    """The robot with the ``--poles`` of the command line, when given (see ``with_cascade_poles``)."""
    if poles_text is None:
        return robot
    from fswgen.sim.controller import with_cascade_poles

    return with_cascade_poles(robot, [p for p in poles_text.replace(",", " ").split() if p])


def quiet_option(function):
    return click.option("--quiet", is_flag=True, help="No progress lines on stderr.")(function)
