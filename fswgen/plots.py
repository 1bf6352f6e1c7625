"""PNG figures of a simplification (matplotlib, Agg): Fig. 3.5, 3.7–3.10 and 3.12 styles.

Functions return the figure's PNG bytes; the CLI writes them. PNG metadata is fixed so that the
same input gives the same bytes.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fswgen.kinematics.trajectory import Trajectory
from fswgen.simplify.accuracy import ModelPair

_METADATA = {"Software": None}


def png_bytes(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, metadata=_METADATA)
    plt.close(fig)
    return buffer.getvalue()


def ratio_histogram(ratios: tuple[float, ...], component: str, kt: float) -> bytes:
    """Histogram of |T_i| / max |T_i| in 5 % bins, with kt marked (Fig. 3.5)."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    bins = np.linspace(0.0, 1.0, 21)
    ax.hist(np.array(ratios), bins=bins, color="#4477aa", edgecolor="white")
    ax.axvline(kt, color="#cc3311", linestyle="--", label=f"kt = {100 * kt:g} %")
    ax.set_xlabel("|T_i| / max |T_i| [-]")
    ax.set_ylabel("number of terms [count]")
    ax.set_title(f"{component}: term norms after step 1")
    ax.legend()
    fig.tight_layout()
    return png_bytes(fig)


def components_along(pair: ModelPair, traj: Trajectory, names: list[str]) -> bytes:
    """Original vs simplified components along a trajectory (Fig. 3.7–3.10), in SI units. The T
    panels leave out the Coulomb friction Fc sign(q̇), the same in both curves, which would only
    chatter where a joint's velocity crosses zero."""
    robot = pair.full.robot
    prismatic = [f.sigma == 1 for f in robot.joint_frames]
    M, Ms = pair.full.inertia_matrix(traj.q), pair.simplified.inertia_matrix(traj.q)
    H, Hs = pair.full.bias(traj.q, traj.qd), pair.simplified.bias(traj.q, traj.qd)
    viscous = np.array([f.Fv for f in robot.friction]) * traj.qd
    T = np.einsum("pij,pj->pi", M, traj.qdd) + H + viscous
    Ts = np.einsum("pij,pj->pi", Ms * pair.kw_mask, traj.qdd) + Hs + viscous
    fig, axes = plt.subplots(len(names), 1, figsize=(7.0, 1.8 * len(names) + 0.6), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=True):
        kind, idx = name[0], name[1:]
        if kind == "M":
            i, j = int(idx[0]) - 1, int(idx[1]) - 1
            full, simp = M[:, i, j], Ms[:, i, j]
            unit = ("kg m^2", "kg m", "kg")[prismatic[i] + prismatic[j]]
            label = name
        else:
            i = int(idx) - 1
            full, simp = (H[:, i], Hs[:, i]) if kind == "H" else (T[:, i], Ts[:, i])
            unit = "N" if prismatic[i] else "N m"
            label = name if kind == "H" else f"{name} - Fc sign(qd)"
        ax.plot(traj.t, full, color="#222222", linewidth=1.2, label="original")
        ax.plot(traj.t, simp, color="#cc3311", linewidth=1.0, linestyle="--", label="simplified")
        ax.set_ylabel(f"{label} [{unit}]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[0, 0].set_title(traj.name)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return png_bytes(fig)


def pareto_figure(rows: list[dict]) -> bytes:
    """Total number of terms of M and H vs global RMS error (Fig. 3.12): one line per kp and error
    kind, its points ordered by kt, each labelled with its kt."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    kps = sorted({r["kp"] for r in rows})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, kp in enumerate(kps):
        line = sorted((r for r in rows if r["kp"] == kp), key=lambda r: r["kt"])
        y = [r["terms_M"] + r["terms_H"] for r in line]
        for i, (key, marker, style) in enumerate((("M", "o", "-"), ("H", "s", "--"), ("T", "^", ":"))):
            x = [100 * r[f"rms_{key}"] for r in line]
            if len(kps) > 1:  # a colour per kp, a line style per error
                label, colour = f"{key}, kp {100 * kp:g} %", colours[c % len(colours)]
            else:
                label, colour = f"global RMS error of {key}", colours[i]
            ax.plot(x, y, marker=marker, linestyle=style, color=colour, label=label)
        for r in line:
            ax.annotate(
                f"kt {100 * r['kt']:g} %",
                (100 * r["rms_T"], r["terms_M"] + r["terms_H"]),
                fontsize=7,
                xytext=(4, 2),
                textcoords="offset points",
            )
    ax.set_xlabel("global RMS error [%]")
    ax.set_ylabel("terms in M and H [count]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return png_bytes(fig)


def simulation_figures(log, estimate, reference: np.ndarray | None = None) -> dict[str, bytes]:
    """Fig. 5.22–5.26 style: axial force (true, measured, estimated, and the desired force
    ``reference`` under force control) and the tool path (desired, true, estimated) of a
    simulation log; ``estimate`` may be None."""
    out = {}
    fig, ax = plt.subplots(figsize=(7.0, 3.4))
    if reference is not None:
        ax.plot(log.t, reference, color="#117733", linestyle=":", linewidth=1.2, label="Fz desired")
    ax.plot(log.t, -log.wrench[:, 2], color="#222222", linewidth=1.2, label="Fz true")
    ax.plot(log.t, log.fz_measured, color="#999999", linewidth=0.8, label="Fz measured")
    if estimate is not None:
        ax.plot(log.t, estimate.wrench[:, 2], color="#cc3311", linestyle="--", linewidth=1.0, label="Fz estimated")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("axial force on the tool [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out["force.png"] = png_bytes(fig)
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.0), sharex=True)
    for i, (ax, label) in enumerate(zip(axes, ("x", "y", "z"), strict=True)):
        ax.plot(log.t, 1000 * log.tool_desired[:, i], color="#222222", linewidth=1.2, label="desired")
        ax.plot(log.t, 1000 * log.tool[:, i], color="#4477aa", linewidth=1.0, label="true")
        if estimate is not None:
            ax.plot(
                log.t, 1000 * estimate.tool[:, i], color="#cc3311", linestyle="--", linewidth=1.0, label="estimated"
            )
        ax.set_ylabel(f"tool {label} [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    out["tool_path.png"] = png_bytes(fig)
    return out


def rigid_figures(log) -> dict[str, bytes]:
    """The rigid arm under computed torque: each joint's tracking error q_d − q (mrad or mm) and
    held torque over time, and the tool's position error |P_d − P|."""
    from fswgen.kinematics.cycle import CYCLE

    n = log.q.shape[1]
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 7.0), sharex=True)
    error = log.joint_errors()
    for j in range(n):
        axes[0].plot(log.t, 1000 * error[:, j], linewidth=0.9, label=f"q{j + 1}")
        axes[1].plot(log.t[:-1], log.tau[:, j], linewidth=0.9, label=f"tau{j + 1}")
    axes[0].set_ylabel("q_d - q [mrad or mm]")
    axes[1].set_ylabel("joint torque [N m or N]")
    axes[2].plot(log.t, 1000 * log.tool_errors(), color="#222222", linewidth=1.0)
    axes[2].set_ylabel("tool position error [mm]")
    axes[2].set_xlabel(f"time [s] (control period {1000 * float(log.t[1] - log.t[0]):g} ms, log {1000 * CYCLE:g} ms)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=min(n, 7))
    axes[1].legend(fontsize=7, ncol=min(n, 7))
    fig.tight_layout()
    return {"rigid_tracking.png": png_bytes(fig)}


def torque_analysis_figures(log, result) -> dict[str, bytes]:
    """Fig. 3.22 (the measured motor currents) and, per joint, the torque parts of eq. 3.46 along
    the log: M q̈, the Coriolis and centrifugal torques, G, friction and the gearbox torque Γ."""
    n = log.current.shape[1]
    out = {}
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    for j in range(n):
        ax.plot(log.t, log.current[:, j], linewidth=0.9, label=f"axis {j + 1}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("motor current [A]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=min(n, 6))
    fig.tight_layout()
    out["currents.png"] = png_bytes(fig)
    rows = (n + 1) // 2
    fig, axes = plt.subplots(rows, 2, figsize=(8.0, 2.0 * rows + 0.6), sharex=True, squeeze=False)
    labels = {
        "TRacc": "M qdd",
        "Hc": "Coriolis + centrifugal",
        "G": "G",
        "Ffr": "friction",
        "Gamma": "Gamma (currents)",
    }
    for j in range(n):
        ax = axes[j // 2][j % 2]
        for part, label in labels.items():
            style = {"color": "#222222", "linewidth": 1.2} if part == "Gamma" else {"linewidth": 0.8}
            ax.plot(result.t, result.series[part][:, j], label=label, **style)
        ax.set_ylabel(f"joint {j + 1} [N m]")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    if n % 2:
        axes[-1][1].set_visible(False)
        if rows > 1:
            axes[-2][1].set_xlabel("time [s]")
            axes[-2][1].xaxis.set_tick_params(labelbottom=True)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    out["torques.png"] = png_bytes(fig)
    return out


def lumped_along_figure(along: dict) -> bytes:
    """Fig. 5.3: the lumped robot stiffness, damping and mass along the tool's axis over a seam."""
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 6.0), sharex=True)
    for ax, (name, unit, scale) in zip(
        axes, (("KRz", "N/m", 1.0), ("fRz", "N s/m", 1.0), ("MRz", "kg", 1.0)), strict=True
    ):
        ax.plot(along["t"], along[name] * scale, color="#4477aa", linewidth=1.1)
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return png_bytes(fig)


def cell_tuning_figure(responses: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]) -> bytes:
    """The 2 mm steps (§5.4), one panel per direction: the measured displacement model (eq. 5.26),
    the cell before and after tuning; ``responses[d]`` = (t, measured, before, after) in m."""
    names = [d for d in ("x", "y", "z") if d in responses]
    fig, axes = plt.subplots(len(names), 1, figsize=(7.0, 2.4 * len(names) + 0.6), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=True):
        t, target, before, after = responses[name]
        ax.plot(t, target * 1e3, color="#222222", linewidth=1.4, label="measured model G_R (eq. 5.26)")
        ax.plot(t, before * 1e3, color="#999999", linestyle=":", linewidth=1.1, label="cell before tuning")
        ax.plot(t, after * 1e3, color="#cc3311", linestyle="--", linewidth=1.1, label="tuned cell")
        ax.set_ylabel(f"tool position {name.upper()}c [mm]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return png_bytes(fig)


def identification_figures(t: np.ndarray, measured: np.ndarray, fitted: np.ndarray, title: str) -> dict[str, bytes]:
    """Fig. 4.17–4.19, 4.23 style (filtered vs fitted Fz with the error below) and Fig. 4.20–4.24
    style (error histogram with the Gaussian of the same mean and deviation)."""
    from scipy import stats

    error = measured - fitted
    out = {}
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 5.0), sharex=True)
    top.plot(t, measured, color="#222222", linewidth=1.0, label="filtered Fz")
    top.plot(t, fitted, color="#cc3311", linestyle="--", linewidth=1.0, label="fitted Fz")
    top.set_ylabel("axial force [N]")
    top.set_title(title, fontsize=9)
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    bottom.plot(t, error, color="#4477aa", linewidth=0.8)
    bottom.set_ylabel("error of Fz [N]")
    bottom.set_xlabel("time [s]")
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    out["fit.png"] = png_bytes(fig)
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    _, edges, _ = ax.hist(error, bins=30, color="#88aacc", edgecolor="#4477aa", label="error histogram")
    grid = np.linspace(edges[0], edges[-1], 200)
    width = edges[1] - edges[0]
    mean, std = float(np.mean(error)), float(np.std(error, ddof=1))
    ax.plot(grid, error.size * width * stats.norm.pdf(grid, mean, std), color="#cc3311", label="estimated Gaussian")
    ax.set_xlabel("error of axial force [N]")
    ax.set_ylabel("population [count]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out["histogram.png"] = png_bytes(fig)
    return out


def robot_identification_figures(t: np.ndarray, measured: np.ndarray, predicted: np.ndarray) -> dict[str, bytes]:
    """Measured and predicted joint torques of ``identify-robot``, one panel per joint, and the error."""
    n = measured.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(7.0, 1.6 * n + 0.6), sharex=True)
    for j, ax in enumerate(np.atleast_1d(axes)):
        ax.plot(t, measured[:, j], color="#222222", linewidth=0.9, label="measured")
        ax.plot(t, predicted[:, j], color="#cc3311", linestyle="--", linewidth=0.9, label="predicted (Y beta)")
        ax.plot(t, measured[:, j] - predicted[:, j], color="#4477aa", linewidth=0.7, label="error")
        ax.set_ylabel(f"joint {j + 1} [N m]", fontsize=8)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return {"torques.png": png_bytes(fig)}


def force_design_figures(controller, loop, delay: float, margins=None) -> dict[str, bytes]:
    """Bode diagrams of the force controller and of the open loop (Fig. 5.14–5.15) and the open
    loop's Nichols plot (Fig. 5.13), the delay included in the loop's phase; with ``margins``
    (the continuous loop's) the crossover and the phase margin are marked."""
    w = np.logspace(-2, 3, 600)
    out = {}
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.4), sharex=True)
    for system, label, extra in ((controller, "controller G_FC", 0.0), (loop, "open loop", delay)):
        h = np.array([complex(np.squeeze(system(1j * x))) for x in w])
        axes[0].semilogx(w, 20 * np.log10(np.abs(h)), label=label)
        axes[1].semilogx(w, np.degrees(np.unwrap(np.angle(h)) - w * extra), label=label)
    if margins is not None:
        wc, pm = margins.crossover, margins.phase_margin
        for ax in axes:
            ax.axvline(wc, color="#999999", linewidth=0.8, linestyle=":")
        axes[0].axhline(0.0, color="#999999", linewidth=0.8)
        axes[1].axhline(-180.0, color="#999999", linewidth=0.8)
        axes[1].plot([wc, wc], [-180.0, pm - 180.0], color="#cc3311", linewidth=2.0, label=f"phase margin {pm:.1f} deg")
        axes[1].annotate(
            f"{pm:.1f} deg at {wc:.2f} rad/s", (wc, pm - 180.0), fontsize=7, xytext=(4, 4), textcoords="offset points"
        )
        axes[1].legend(fontsize=8)
    axes[0].set_ylabel("magnitude [dB]")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_xlabel("frequency [rad/s]")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    out["bode.png"] = png_bytes(fig)
    h = np.array([complex(np.squeeze(loop(1j * x))) for x in w])
    phase = np.degrees(np.unwrap(np.angle(h)) - w * delay)
    fig, ax = plt.subplots(figsize=(6.0, 4.6))
    ax.plot(phase, 20 * np.log10(np.abs(h)), color="#4477aa")
    ax.axhline(0.0, color="#999999", linewidth=0.8)
    ax.axvline(-180.0, color="#999999", linewidth=0.8)
    ax.set_xlabel("open-loop phase [deg]")
    ax.set_ylabel("open-loop gain [dB]")
    ax.set_title("Nichols chart of the force loop", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out["nichols.png"] = png_bytes(fig)
    return out


def spectrum_figure(result, column: str) -> bytes:
    """The flat-top amplitude spectrum of a log column, the amplitudes ``spectrum`` prints, with
    its peaks marked (Fig. 5.28)."""
    fig, ax = plt.subplots(figsize=(7.0, 3.4))
    ax.plot(result.frequency, result.flat_top, color="#4477aa", linewidth=1.0, label="flat-top amplitude")
    for f, a in result.peaks:
        ax.plot([f], [a], "v", color="#cc6677", markersize=5)
        ax.annotate(f"{f:.2f} Hz", (f, a), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"{column} amplitude [log units]")
    ax.set_title("flat-top amplitude spectrum, linear trend removed", fontsize=9)
    ax.margins(y=0.15)  # room above the highest peak for its label
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return png_bytes(fig)


def simplification_figures(
    result, trajectories: dict[str, Trajectory], component: str | None = None
) -> dict[str, bytes]:
    """``histogram_<C>.png`` (term-norm ratios of component C, Fig. 3.5; default M44, or M11 for
    fewer joints) and, per trajectory stem, ``<stem>_M.png`` and ``<stem>_T.png`` (exact against
    simplified components along it, Fig. 3.13–3.16)."""
    from fswgen.errors import FswgenError

    n = result.original.n
    name = component or ("M44" if n >= 4 else "M11")
    if name not in result.steps:
        raise FswgenError(f"--histogram: no component '{name}' (e.g. M11, M21, H1)")
    figures = {f"histogram_{name}.png": ratio_histogram(result.steps[name].ratios, name, result.settings.kt)}
    pair = ModelPair(result)
    m_names = [c for c in ("M11", "M21", "M22", "M41") if c in result.steps]
    for stem, traj in trajectories.items():
        figures[f"{stem}_M.png"] = components_along(pair, traj, m_names)
        figures[f"{stem}_T.png"] = components_along(pair, traj, [f"T{i}" for i in range(1, n + 1)])
    return figures


def identification_run_figures(t: np.ndarray, run, kind: str, method: str) -> dict[str, bytes]:
    """The measured and fitted force in contact of an identification from a robot log (Fig. 4.13)."""
    from fswgen.fsw.identification import contact_mask

    keep = contact_mask(run.dp, run.fz)
    if kind == "second-order":  # fitted on every sample from the first contact on (its dynamics)
        keep = np.arange(t.size) >= int(np.argmax(keep))
    return identification_figures(
        t[keep], run.fz[keep], run.result.fitted, f"{kind} model, plunge depth by the {method} method"
    )


def static_identification_figures(results: dict) -> dict[str, bytes]:
    """Per force column of a static test table: measured against fitted, one point per test, with
    the line of equality (``static_<column>.png``; Fig. 4.3-4.6 style)."""
    out = {}
    for name, r in results.items():
        fig, ax = plt.subplots(figsize=(4.8, 4.4))
        ax.plot(r.measured, r.fitted, "o", color="#4477aa", markersize=4, label="tests")
        low = float(min(np.min(r.measured), np.min(r.fitted)))
        high = float(max(np.max(r.measured), np.max(r.fitted)))
        ax.plot([low, high], [low, high], color="#cc3311", linewidth=1.0, label="fitted = measured")
        ax.set_xlabel(f"measured {name} [units of the table]")
        ax.set_ylabel(f"fitted {name} [units of the table]")
        ax.set_title(f"{name}: static power model, RMS error {r.errors.rms_percent:.2f} %", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        out[f"static_{name}.png"] = png_bytes(fig)
    return out


def frames_figure(robot) -> bytes:
    """The robot's modified-DH frames at q = 0, in 3-D, for checking a robot file or an import.

    Each frame j is drawn from its antecedent's origin along the path of its row
    (:func:`fswgen.kinematics.transforms.row_paths`: b along z_ant, d along the common normal, r
    along z_j); then its axes (x red, y green, z blue)
    and number, each joint's axis z_j as a dashed line through O_j and each body's centre of mass
    as a dot whose area goes with its mass. Everything is in the world frame (the robot file's
    ``base`` applied)."""
    from fswgen.kinematics.transforms import frame_transforms, row_paths

    T = frame_transforms(robot, np.zeros(robot.n))
    paths = row_paths(robot, np.zeros(robot.n))
    origins = T[:, :3, 3]
    if robot.has_base:  # the world's origin is drawn too
        origins = np.vstack([origins, np.zeros(3)])
    span = float(np.ptp(origins, axis=0).max())
    size = max(span, 0.1)
    axis_length = 0.1 * size
    fig = plt.figure(figsize=(7.0, 6.6))
    ax = fig.add_subplot(projection="3d")
    for f in robot.frames:
        ax.plot(*paths[f.j].T, color="0.25" if f.is_joint else "0.55", linewidth=2.0 if f.is_joint else 1.2)
        if f.is_joint:
            o, z = T[f.j, :3, 3], T[f.j, :3, 2]
            line = np.array([o - 1.5 * axis_length * z, o + 1.5 * axis_length * z])
            ax.plot(*line.T, color="tab:blue", linestyle="--", linewidth=0.8)
    labels: list[tuple[np.ndarray, list[str]]] = []  # frames at one origin share a label
    if robot.has_base:  # the world (the source's base frame), where the robot file's base puts frame 0
        for k, color in enumerate(("tab:red", "tab:green", "tab:blue")):
            tip = axis_length * np.eye(3)[k]
            ax.plot([0.0, tip[0]], [0.0, tip[1]], [0.0, tip[2]], color=color, linewidth=0.8, alpha=0.5)
        ax.plot(*np.array([np.zeros(3), T[0, :3, 3]]).T, color="0.55", linestyle=":", linewidth=1.0)
        labels.append((np.zeros(3), ["world"]))
    for j in range(len(robot.frames) + 1):
        o = T[j, :3, 3]
        for k, color in enumerate(("tab:red", "tab:green", "tab:blue")):
            tip = o + axis_length * T[j, :3, k]
            ax.plot([o[0], tip[0]], [o[1], tip[1]], [o[2], tip[2]], color=color, linewidth=1.0)
        name = f"{j} (tool)" if j == robot.tool_frame else str(j)
        same = next((names for at, names in labels if np.linalg.norm(at - o) <= 1e-9 * size), None)
        if same is None:
            labels.append((o, [name]))
        else:
            same.append(name)
    for o, names in labels:
        ax.text(*(o + 0.03 * size), ", ".join(names), fontsize=8)
    masses = [(b.j, b.M, b.center_of_mass()) for b in robot.inertia if b.M > 0]
    if masses:
        heaviest = max(m for _, m, _ in masses)
        points = np.array([T[j, :3, :3] @ c + T[j, :3, 3] for j, _, c in masses])
        areas = [12.0 + 120.0 * m / heaviest for _, m, _ in masses]
        ax.scatter(*points.T, s=areas, color="tab:orange", alpha=0.7, depthshade=False, label="centre of mass")
        ax.legend(loc="upper left", fontsize=8)
    middle = 0.5 * (origins.min(axis=0) + origins.max(axis=0))
    half = 0.55 * size
    ax.set_xlim(middle[0] - half, middle[0] + half)
    ax.set_ylim(middle[1] - half, middle[1] + half)
    ax.set_zlim(middle[2] - half, middle[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{robot.name}: modified-DH frames at q = 0 (x red, y green, z blue)", fontsize=10)
    return png_bytes(fig)
