"""``fswgen import rsi``: KUKA RSI telegrams (the layout of ROS-Industrial's kuka_rsi_hw_interface)
to the robot-log CSV that identify reads: units converted, channels checked, the sample file read."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fswgen.cli import main
from fswgen.errors import FswgenError
from fswgen.fsw.robot_log import read_robot_log
from fswgen.fsw.rsi_log import rsi_log_table

SAMPLE = Path(__file__).resolve().parents[1] / "docs" / "samples" / "rsi_exchange.xml"


def _telegrams(axes: np.ndarray, currents: np.ndarray, fz: np.ndarray, ipoc0: int = 1000, tag: str = "MACur") -> str:
    """RSI text as a logger records it: per cycle the robot's <Rob> and the sensor's <Sen>."""
    out = ['<?xml version="1.0"?>', "<RSILog>"]
    for k in range(axes.shape[0]):
        ipoc = ipoc0 + 12 * k
        a = " ".join(f'A{j + 1}="{v:.6f}"' for j, v in enumerate(axes[k]))
        c = " ".join(f'A{j + 1}="{v:.4f}"' for j, v in enumerate(currents[k]))
        out.append(
            f'<Rob Type="KUKA"><RIst X="1950.0" Y="{k:.1f}" Z="900.0" A="180.0" B="0.0" C="180.0"/>'
            f'<AIPos {a}/><ASPos {a}/><{tag} {c}/><FT Fx="1.0" Fy="2.0" Fz="{fz[k]:.2f}" Mx="0" My="0" Mz="0.5"/>'
            f'<Delay D="0"/><IPOC>{ipoc}</IPOC></Rob>'
        )
        out.append(
            f'<Sen Type="ImFree"><RKorr X="0" Y="0" Z="{-0.5 * k:.3f}" A="0" B="0" C="0"/><IPOC>{ipoc}</IPOC></Sen>'
        )
    out.append("</RSILog>")
    return "\n".join(out) + "\n"


def test_rsi_telegrams_become_a_robot_log_identify_reads(tmp_path, capsys):
    rng = np.random.default_rng(2)
    k = np.arange(40)
    axes = np.column_stack(
        [np.full(40, 5.0), -60 + 0.01 * k, 100 - 0.02 * k, np.zeros(40), 50 + 0.01 * k, 3 * np.ones(40)]
    )
    currents = rng.uniform(-20, 20, (40, 6))
    fz = 2000.0 + 150.0 * k
    path = tmp_path / "weld.xml"
    path.write_text(_telegrams(axes, currents, fz), encoding="utf-8")
    with pytest.raises(SystemExit) as exc:
        main(["import", "rsi", str(path), "--out", str(tmp_path / "weld.csv"), "--current-scale", "0.5"])
    assert exc.value.code == 0 and "40 telegrams over 0.468 s" in capsys.readouterr().out
    log = read_robot_log(tmp_path / "weld.csv", 6)  # what identify reads
    np.testing.assert_allclose(log.t, 0.012 * k, atol=1e-12)
    np.testing.assert_allclose(log.theta_l, np.radians(axes), atol=1e-9)
    np.testing.assert_allclose(log.current, 0.5 * np.round(currents, 4), atol=1e-9)
    np.testing.assert_allclose(log.fz, fz, atol=1e-9)
    np.testing.assert_allclose(log.columns["Py"], k / 1000.0, atol=1e-12)
    np.testing.assert_allclose(log.columns["RKz"], -0.5e-3 * k, atol=1e-12)


def test_the_sample_exchange_reads_and_other_channel_names(tmp_path):
    names, table = rsi_log_table(SAMPLE)
    assert table.shape == (4, len(names)) and names[:2] == ["t", "thetal1"]
    assert table[:, names.index("Fzm")].tolist() == [-50.0, 350.0, 750.0, 1150.0]
    axes, currents = np.zeros((3, 6)), np.ones((3, 6))
    path = tmp_path / "cur.xml"
    path.write_text(_telegrams(axes, currents, np.zeros(3), tag="Cur"), encoding="utf-8")
    names, table = rsi_log_table(path, currents="Cur", current_scale=2.0)
    assert np.all(table[:, names.index("I3")] == 2.0)


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (("<MACur", "<Currents"), "telegram 1 (IPOC 1000): no <MACur> element (motor currents"),
        (("<IPOC>1012</IPOC></Rob>", "<IPOC>990</IPOC></Rob>"), "IPOC 990 does not increase"),
        (('Fz="0.00"', 'Fz="abc"'), "not a number"),
        (("</Rob>", "</Rob"), "not well-formed XML"),
        (('A3="0.000000"', 'A9="1"'), "<AIPos> has no attribute A3"),
    ],
)
def test_bad_rsi_logs_name_the_telegram_and_the_channel(tmp_path, edit, words):
    path = tmp_path / "bad.xml"
    path.write_text(_telegrams(np.zeros((3, 6)), np.ones((3, 6)), np.zeros(3)).replace(*edit, 1), encoding="utf-8")
    with pytest.raises(FswgenError, match=words.replace("(", r"\(").replace(")", r"\)")):
        rsi_log_table(path)
