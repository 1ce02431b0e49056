"""Steady straight tow and static solves (docs/model.md §6)."""

import numpy as np
import pytest

from towopt import KNOT, SteadySolver, build_system, load_scenario, solve_steady

from .conftest import BARE, make

PAPER_FILES = ["cable125_straight", "cable293_straight", "cable460_straight"]


@pytest.mark.parametrize("name", PAPER_FILES)
@pytest.mark.parametrize("convention", ["total", "component"])
def test_paper_configurations_converge_from_a_naive_start(name, convention):
    sc = load_scenario(f"scenarios/paper/{name}.toml")
    sc = sc.model_copy(update={"cable": sc.cable.model_copy(update={"drag_speed": convention})})
    system = build_system(sc)
    solver = SteadySolver(system)
    depths = []
    for knots in (5, 10, 15):
        res = solve_steady(system, [knots * KNOT, 0, 0], solver=solver)
        assert res.converged, res.message
        assert res.iterations <= 12
        assert np.all(res.element_tension > 0) and np.all(np.isfinite(res.nodes))
        # equilibrium of the whole: top tension balances body and cable loads, so it exceeds
        # the body tension; the body sits astern and below
        assert res.tension_tow_point > res.tension_body
        assert res.layback > 0 and res.depth > 0
        depths.append(res.depth)
    assert depths[0] > depths[1] > depths[2]  # faster tow, shallower body


def test_mirrored_current_gives_a_mirrored_solution():
    a = solve_steady(build_system(make(environment={"current": [0.0, 0.4, 0.0]})))
    b = solve_steady(build_system(make(environment={"current": [0.0, -0.4, 0.0]})))
    assert a.converged and b.converged
    assert abs(a.body_position[1]) > 1.0  # the side current does push the body sideways
    np.testing.assert_allclose(a.nodes * [1, -1, 1], b.nodes, atol=1e-6)
    np.testing.assert_allclose(a.body_euler * [-1, 1, -1], b.body_euler, atol=1e-8)
    np.testing.assert_allclose(a.element_tension, b.element_tension, rtol=1e-9)


def test_pinned_and_rigid_link_couplings_agree_on_depth():
    # The rigid link joins the cable end to G by a bar of length |r_T| = 1.49 m along the
    # cable, instead of at the body's tow point; the depths differ by less than that arm.
    for knots in (5, 15):
        tow = {"type": "straight", "speed_knots": float(knots)}
        pinned = solve_steady(build_system(make(tow=tow)))
        link = solve_steady(build_system(make(tow=tow, body__coupling="rigid-link")))
        assert pinned.converged and link.converged
        assert abs(pinned.depth - link.depth) < 0.5, (pinned.depth, link.depth)
        assert link.tension_body == pytest.approx(pinned.tension_body, rel=0.01)


def test_hanging_point_mass_tension_is_the_weight_below():
    body = {"type": "point", "mass": 2000.0, "volume": 0.3}
    sc = make(cable={"sections": [BARE]}, body=body, tow={"type": "fixed"})
    res = solve_steady(build_system(sc))
    assert res.converged
    rho, g = 1025.0, 9.81
    w = (BARE["mass_per_length"] - rho * np.pi * BARE["diameter"] ** 2 / 4) * g
    n, L = BARE["elements"], BARE["length"]
    mid = (np.arange(n) + 0.5) * L / n
    expected = (2000.0 - rho * 0.3) * g + w * (L - mid)
    np.testing.assert_allclose(res.element_tension, expected, rtol=1e-9)
    # the end forces: the ship holds the whole wet weight, the cable holds the body's
    wet_body = (2000.0 - rho * 0.3) * g
    np.testing.assert_allclose(res.tow_point_force, [0, 0, wet_body + w * L], rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(res.body_force, [0, 0, -wet_body], rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(res.nodes[:, :2], 0, atol=1e-9)
    stretch = np.sum(expected / BARE["axial_stiffness"]) * L / n
    assert res.depth == pytest.approx(L + stretch, rel=1e-9)


def test_rigid_body_hangs_with_its_tow_point_above_the_centre_of_gravity():
    res = solve_steady(build_system(make(tow={"type": "fixed"})))
    assert res.converged
    # at rest the cable pulls straight up at r_T = (0.25, 0, -1.468): the body pitches until
    # the tow point is above G, tan(pitch) = 0.25/1.468 (buoyancy moment is tiny)
    assert np.degrees(res.body_euler[1]) == pytest.approx(
        np.degrees(np.arctan2(0.25, 1.468)), abs=0.2
    )
    assert abs(res.body_euler[0]) < 1e-9


def test_one_built_model_serves_a_range_of_speeds():
    system = build_system(make())
    solver = SteadySolver(system)
    prev = None
    for knots in np.linspace(4, 16, 7):
        res = solve_steady(
            system, [knots * KNOT, 0, 0], solver=solver, guess=None if prev is None else prev.q
        )
        assert res.converged
        if prev is not None:
            assert res.iterations <= 8  # from the marched guess
        prev = res
