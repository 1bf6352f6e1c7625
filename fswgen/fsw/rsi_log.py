"""``fswgen import rsi``: a recorded KUKA RSI exchange as fswgen's robot-log CSV.

RSI (Robot Sensor Interface, KR C2/C4) exchanges one XML telegram per interpolation cycle: the
robot sends ``<Rob Type="KUKA">`` with the fixed elements ``<RIst X Y Z A B C/>`` (actual tool
pose, mm and deg), ``<RSol .../>`` (set-point pose), ``<AIPos A1..A6/>`` (actual axis positions,
deg, from the motor encoders through the gears), ``<ASPos .../>`` (set-point axis positions),
``<Delay D/>`` and ``<IPOC>`` (the cycle's time stamp, ms); the sensor answers ``<Sen Type="...">``
with its corrections (``<RKorr X Y Z A B C/>``, mm and deg, or ``<AK A1..A6/>``) and the same IPOC.
This layout is the one of KUKA's RSI Ethernet object as used by the ROS-Industrial
``kuka_rsi_hw_interface`` (``rsi_state.h``, ``rsi_command.h``, ``ros_rsi_ethernet.xml``).

Motor currents and the force sensor are not fixed RSI elements: each cell's RSI configuration
sends them under names of its own. The importer reads them from the elements named by
``currents`` (default ``MACur``, attributes A1..An, multiplied by ``current_scale`` into A) and
``force`` (default ``FT``, attributes Fx Fy Fz Mx My Mz in N and N m; Fzm = Fz).

The file is the telegrams one after the other as a logger records them (``<Rob>`` and optionally
``<Sen>`` documents, with or without XML declarations or an enclosing root element).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from fswgen.errors import FswgenError
from fswgen.io.files import read_text

_DOCUMENT = re.compile(r"<(Rob|Sen)\b.*?</\1>", re.S)


def _attributes(element: ET.Element, names: list[str], where: str, tag: str) -> list[float]:
    values = []
    for name in names:
        raw = element.get(name)
        if raw is None:
            raise FswgenError(f"{where}: <{tag}> has no attribute {name}")
        try:
            value = float(raw)
        except ValueError:
            raise FswgenError(f'{where}: <{tag} {name}="{raw}">: not a number') from None
        if not math.isfinite(value):
            raise FswgenError(f'{where}: <{tag} {name}="{raw}">: not finite')
        values.append(value)
    return values


def rsi_log_table(
    path: str | Path, n: int = 6, currents: str = "MACur", current_scale: float = 1.0, force: str = "FT"
) -> tuple[list[str], np.ndarray]:
    """(column names, rows) of the robot log: t (s from the first IPOC), thetal1..n (rad), I1..n (A),
    Fzm and Fx Fy Fz Cx Cy Cz (N, N m), Px Py Pz (m, RIst), and with the sensor's answers the RSI
    corrections RKx RKy RKz (m)."""
    path = Path(path)
    text = read_text(path, "RSI log")
    text = re.sub(r"<!--.*?-->", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)  # lines kept
    robot, sensor = [], {}
    for k, match in enumerate(_DOCUMENT.finditer(text)):
        try:
            element = ET.fromstring(match.group(0))
        except ET.ParseError as exc:
            line = text.count("\n", 0, match.start()) + 1
            raise FswgenError(f"{path}: line {line}: telegram {k + 1} is not well-formed XML ({exc})") from None
        ipoc_element = element.find("IPOC")
        where = f"{path}: telegram {k + 1}"
        if ipoc_element is None or not (ipoc_element.text or "").strip().isdigit():
            raise FswgenError(f"{where}: no <IPOC> time stamp")
        ipoc = int(ipoc_element.text.strip())
        if element.tag == "Sen":
            correction = element.find("RKorr")
            if correction is not None:
                sensor[ipoc] = [v / 1000.0 + 0.0 for v in _attributes(correction, ["X", "Y", "Z"], where, "RKorr")]
            continue
        where = f"{where} (IPOC {ipoc})"
        row: dict[str, float] = {"ipoc": ipoc}
        for tag, names in (("AIPos", [f"A{j}" for j in range(1, n + 1)]), (currents, None), (force, None)):
            found = element.find(tag)
            if found is None:
                what = {"AIPos": "axis positions", currents: "motor currents (--currents names it)"}.get(
                    tag, "force sensor (--force names it)"
                )
                raise FswgenError(f"{where}: no <{tag}> element ({what})")
            if tag == "AIPos":
                row.update(
                    {f"thetal{j}": math.radians(v) for j, v in enumerate(_attributes(found, names, where, tag), 1)}
                )
            elif tag == currents:
                amps = _attributes(found, [f"A{j}" for j in range(1, n + 1)], where, tag)
                row.update({f"I{j}": current_scale * v for j, v in enumerate(amps, 1)})
            else:
                wrench = _attributes(found, ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], where, tag)
                row.update(dict(zip(["Fx", "Fy", "Fz", "Cx", "Cy", "Cz"], wrench, strict=True)))
        pose = element.find("RIst")
        if pose is not None:
            x, y, z = _attributes(pose, ["X", "Y", "Z"], where, "RIst")
            row.update({"Px": x / 1000.0, "Py": y / 1000.0, "Pz": z / 1000.0})
        robot.append(row)
    if len(robot) < 2:
        raise FswgenError(f"{path}: {len(robot)} <Rob> telegram(s); a log needs at least 2")
    ipocs = np.array([r["ipoc"] for r in robot], dtype=float)
    if np.any(np.diff(ipocs) <= 0):
        bad = int(np.argmax(np.diff(ipocs) <= 0)) + 2
        raise FswgenError(f"{path}: telegram {bad}: IPOC {int(ipocs[bad - 1])} does not increase")
    names = ["t", *[f"thetal{j}" for j in range(1, n + 1)], *[f"I{j}" for j in range(1, n + 1)], "Fzm"]
    names += ["Fx", "Fy", "Fz", "Cx", "Cy", "Cz"]
    if all("Px" in r for r in robot):
        names += ["Px", "Py", "Pz"]
    t = (ipocs - ipocs[0]) / 1000.0
    columns = {"t": t, "Fzm": np.array([r["Fz"] for r in robot])}
    for name in names:
        if name not in columns:
            columns[name] = np.array([r[name] for r in robot])
    if sensor:
        corrections = np.array([sensor.get(int(i), [np.nan, np.nan, np.nan]) for i in ipocs])
        for k, name in enumerate(("RKx", "RKy", "RKz")):
            names.append(name)
            columns[name] = corrections[:, k]
    return names, np.column_stack([columns[name] for name in names])
