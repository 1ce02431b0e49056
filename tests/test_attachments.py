"""Attachments in the line (docs/model.md §4.1): clump weights, floats, depressors.

Static balances worked by hand: a hanging line's tension steps by a clump's wet weight; a
neutrally buoyant float without drag changes nothing; a depressor's downforce and weight
are what the cable holds; bad positions are refused.
"""

import numpy as np
import pytest

from towopt import build_system, parse_scenario, solve_steady
from towopt.errors import ScenarioError

from .conftest import scenario_dict

RHO, G = 1025.0, 9.81
LINE = {
    "name": "line",
    "length": 100.0,
    "elements": 10,
    "diameter": 0.03,
    "mass_per_length": 2.0,
    "axial_stiffness": 1e7,
    "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.01},
}


def hanging(attachments, body=None):
    """A 100 m line hanging from a fixed tow point in still water, a point mass below."""
    data = {
        "cable": {"sections": [LINE], "attachments": attachments},
        "body": body or {"type": "point", "mass": 300.0, "volume": 0.02},
        "tow": {"type": "fixed"},
    }
    return solve_steady(build_system(parse_scenario(data)))


def test_a_clump_steps_the_tension_of_a_hanging_line_by_its_wet_weight():
    # a vertical line: each element's tension (at its middle) is the wet weight below that
    # point, so across node 4 (40 m down) it steps by the clump's wet weight plus the
    # line's wet weight over one element (half an element either side)
    clump = {"name": "clump", "position": 40.0, "mass": 800.0, "volume": 0.1}
    res = hanging([clump])
    w = (2.0 - RHO * np.pi * 0.03**2 / 4) * G  # wet weight per metre
    wet_clump = (800.0 - RHO * 0.1) * G
    step = res.element_tension[3] - res.element_tension[4]
    assert step == pytest.approx(wet_clump + 10.0 * w, rel=1e-9)
    plain = hanging([])
    assert res.tension_tow_point - plain.tension_tow_point == pytest.approx(wet_clump, rel=1e-9)
    np.testing.assert_allclose(res.nodes[:, :2], 0.0, atol=1e-9)  # still hanging straight


def test_a_neutrally_buoyant_float_without_drag_changes_nothing():
    # mass = rho V and no drag: neither weight nor any steady force; added mass acts only
    # on accelerations. The towed paper system is the same to round-off.
    float_ = {"position": 335.0, "mass": 205.0, "volume": 0.2, "added_mass": 50.0}
    with_float = scenario_dict()
    with_float["cable"]["attachments"] = [float_]
    a = solve_steady(build_system(parse_scenario(with_float)))
    b = solve_steady(build_system(parse_scenario(scenario_dict())))
    np.testing.assert_allclose(a.nodes, b.nodes, atol=1e-7)
    assert a.tension_tow_point == pytest.approx(b.tension_tow_point, rel=1e-10)


def test_a_depressor_pulls_down_by_its_downforce_and_wet_weight():
    # a point-body depressor towed at U in still water: the cable's end force on it balances
    # its wet weight plus the downforce 1/2 rho CLA U^2 (vertically) and its drag
    # 1/2 rho CdA U^2 (horizontally), exactly (a steady state: no inertia)
    U = 4.0
    body = {"type": "point", "mass": 1000.0, "volume": 0.1, "drag_area": 0.4, "lift_area": 0.8}
    data = {
        "cable": {"sections": [{**LINE, "length": 300.0, "elements": 15}]},
        "body": body,
        "tow": {"type": "straight", "speed_knots": U / 0.514444},
    }
    res = solve_steady(build_system(parse_scenario(data)))
    f = res.body_force  # the cable's pull on the depressor
    assert -f[2] == pytest.approx((1000 - RHO * 0.1) * G + 0.5 * RHO * 0.8 * U**2, rel=1e-8)
    assert f[0] == pytest.approx(0.5 * RHO * 0.4 * U**2, rel=1e-6)
    deeper = solve_steady(
        build_system(parse_scenario({**data, "body": {**body, "lift_area": 0.0}}))
    )
    assert res.depth > deeper.depth + 10.0  # the downforce buys depth


def test_attachments_are_parameters_and_the_cable_above_holds_them():
    # a sweep can change an attachment's mass without rebuilding: the tow point's pull
    # grows by the added wet weight exactly in a hanging line
    clump = {"position": 50.0, "mass": 400.0}
    data = {
        "cable": {"sections": [LINE], "attachments": [clump]},
        "body": {"type": "point", "mass": 300.0},
        "tow": {"type": "fixed"},
    }
    system = build_system(parse_scenario(data))
    p = system.parameters.copy()
    p[system.parameter_names.index("cable.attachments.0.mass")] = 600.0
    heavier = solve_steady(system, p=p)
    base = solve_steady(system)
    assert heavier.tension_tow_point - base.tension_tow_point == pytest.approx(200 * G, rel=1e-9)


@pytest.mark.parametrize(
    "attachment, message",
    [
        (
            {"position": 45.0},
            "attachments.0.position = 45: not at a node; the nearest are at 40 and 50 m",
        ),
        ({"position": 100.0}, "beyond the cable's inner nodes"),
        ({"position": -5.0}, "attachments.0.position"),
        ({"position": 50.0, "mass": -1.0}, "attachments.0.mass"),
        ({"position": 50.0, "colour": "red"}, "unknown key"),
    ],
)
def test_bad_attachments_are_refused_naming_the_field(attachment, message):
    data = {
        "cable": {"sections": [LINE], "attachments": [attachment]},
        "body": {"type": "point", "mass": 300.0},
        "tow": {"type": "fixed"},
    }
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_scenario(data, "two.toml")


def test_an_inline_depressor_adds_its_downforce_to_the_line_above():
    # a dragless line (and body) towed at U hangs straight down; a depressor at 40 m adds
    # its wet weight plus the downforce 1/2 rho CLA U^2 to the tension above it, exactly
    U = 3.0
    line = {**LINE, "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0}}
    depressor = {"position": 40.0, "mass": 300.0, "volume": 0.04, "lift_area": 0.6}
    data = {
        "cable": {"sections": [line], "attachments": [depressor]},
        "body": {"type": "point", "mass": 300.0, "volume": 0.02},
        "tow": {"type": "straight", "speed_knots": U / 0.514444},
    }
    res = solve_steady(build_system(parse_scenario(data)))
    w = (2.0 - RHO * np.pi * 0.03**2 / 4) * G
    step = res.element_tension[3] - res.element_tension[4]
    load = (300.0 - RHO * 0.04) * G + 0.5 * RHO * 0.6 * U**2
    assert step == pytest.approx(load + 10.0 * w, rel=1e-9)
    np.testing.assert_allclose(res.nodes[:, 0] - res.nodes[0, 0], 0.0, atol=1e-6)
