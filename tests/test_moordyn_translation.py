"""Smoke test of the towopt -> MoorDyn translation (studies/peers/moordyn): the same physics
in MoorDyn's conventions. MoorDyn itself is optional (towopt[peers])."""

import importlib.util
import math
from pathlib import Path

import pytest

from towopt import parse_scenario

spec = importlib.util.spec_from_file_location(
    "translate", Path(__file__).parents[1] / "studies" / "peers" / "moordyn" / "translate.py"
)
translate = importlib.util.module_from_spec(spec)
spec.loader.exec_module(translate)


def _table(text, header):
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if header in line) + 3
    rows = []
    for line in lines[start:]:
        if line.startswith("---"):
            break
        rows.append(line.split())
    return rows


def test_translation_converts_drag_damping_and_axes():
    sc = parse_scenario(translate.peer_scenario_data(335.0, 9, 10.0))
    text = translate.moordyn_input(sc)
    types = _table(text, "LINE TYPES")
    bare = dict(
        zip(["name", "d", "m", "EA", "BA", "EI", "Cd", "Ca", "CdAx", "CaAx"], types[0], strict=True)
    )
    assert float(bare["Cd"]) == pytest.approx(1.8)  # normal drag per d l: the same number
    assert float(bare["CdAx"]) == pytest.approx(1.8 * 0.0059 / math.pi)  # axial per pi d l
    assert float(bare["BA"]) == pytest.approx(0.01 * 2.625e7)  # c EA
    assert float(bare["CaAx"]) == 0.0 and float(bare["Ca"]) == 1.0
    points = _table(text, "POINTS")
    assert points[0][1] == "Coupled" and all(float(p[4]) <= 0 for p in points)  # z up
    body = points[-1]
    assert body[1] == "Free" and float(body[5]) == 3250.0 and float(body[7]) == pytest.approx(0.626)
    lines = _table(text, "LINES")
    assert [row[2:4] for row in lines] == [["2", "1"], ["3", "2"]]  # bare on top, fairing below
    assert [int(row[5]) for row in lines] == [9, 3]


def test_moordyn_accepts_the_translation(tmp_path):
    moordyn = pytest.importorskip("moordyn")
    sc = parse_scenario(translate.peer_scenario_data(0.0, 0, 10.0))
    path = tmp_path / "lines.txt"
    path.write_text(translate.moordyn_input(sc))
    system = moordyn.Create(str(path))
    moordyn.Init(system, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    depth = -moordyn.GetPointPos(moordyn.GetPoint(system, 2))[2]
    moordyn.Close(system)
    assert depth == pytest.approx(125.0, rel=0.01)  # hanging: the cable length, stretched
