"""Steady straight tow and static solves (docs/model.md §6)."""

import numpy as np
import pytest

from towopt import KNOT, SteadySolver, build_system, load_scenario, solve_steady

from .conftest import BARE, make, newton_slack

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
        # taut everywhere: every element beyond the slack blend, on the linear branch
        ea = np.repeat(
            [x.axial_stiffness for x in sc.cable.sections], system.layout.section_elements
        )
        assert np.all(res.element_tension > ea * sc.cable.slack_blend)
        # equilibrium of the whole: top tension balances body and cable loads, so it exceeds
        # the body tension; the body sits astern and below
        assert res.tension_tow_point > res.tension_body
        assert res.layback > 0 and res.depth > 0
        depths.append(res.depth)
    assert depths[0] > depths[1] > depths[2]  # faster tow, shallower body


def test_mirrored_current_gives_a_mirrored_solution():
    system = build_system(make(environment={"current": [0.0, 0.4, 0.0]}))
    a = solve_steady(system)
    b = solve_steady(build_system(make(environment={"current": [0.0, -0.4, 0.0]})))
    assert a.converged and b.converged
    assert abs(a.body_position[1]) > 1.0  # the side current does push the body sideways
    # both balance to the Newton tolerance; the attitude to the moment imbalance over the
    # tow point arm's stiffness |F| |r_T|
    force, length = newton_slack(a.tolerance, a.element_tension.min(), system)
    tilt = force / (np.linalg.norm(a.body_force) * np.linalg.norm(system.scenario.body.tow_point))
    np.testing.assert_allclose(a.nodes * [1, -1, 1], b.nodes, rtol=0, atol=length)
    np.testing.assert_allclose(a.body_euler * [-1, 1, -1], b.body_euler, rtol=0, atol=tilt)
    np.testing.assert_allclose(a.element_tension, b.element_tension, rtol=0, atol=force)


def test_pinned_and_rigid_link_couplings_differ_only_in_where_G_hangs():
    # The rigid link (Eq. 30-31) joins the cable end to G by a stiff bar of length |r_T|
    # along the cable's pull F, and applies the pull's moment as if at r_T. So the cable, F
    # and the body's attitude are the pinned ones, and only G moves: from x_end - R^T r_T
    # (pinned) to x_end - |r_T| (1 + |F| / EA_bar) F / |F|, to the Newton tolerance (the
    # attitude to the moment imbalance over the arm's stiffness |F| |r_T|).
    from towopt.system import RIGID_LINK_STIFFNESS

    for knots in (5, 15):
        tow = {"type": "straight", "speed_knots": float(knots)}
        sc = make(tow=tow)
        system = build_system(sc)
        pinned = solve_steady(system)
        link = solve_steady(build_system(make(tow=tow, body__coupling="rigid-link")))
        assert pinned.converged and link.converged
        imbalance, length = newton_slack(pinned.tolerance, pinned.element_tension.min(), system)
        F = pinned.body_force
        arm = np.array(sc.body.tow_point)
        np.testing.assert_allclose(link.nodes, pinned.nodes, rtol=0, atol=length)
        np.testing.assert_allclose(link.body_force, F, rtol=0, atol=imbalance)
        tilt = imbalance / (np.linalg.norm(F) * np.linalg.norm(arm))
        np.testing.assert_allclose(link.body_euler, pinned.body_euler, rtol=0, atol=tilt)
        roll, pitch, yaw = pinned.body_euler
        assert max(abs(roll), abs(yaw)) < tilt  # a straight tow in still water: pitch only
        c, s = np.cos(pitch), np.sin(pitch)
        arm_global = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]) @ arm  # R^T r_T
        end = pinned.nodes[-1]
        np.testing.assert_allclose(pinned.body_position, end - arm_global, rtol=0, atol=length)
        bar = RIGID_LINK_STIFFNESS * min(x.axial_stiffness for x in sc.cable.sections)
        hang = np.linalg.norm(arm) * (1 + np.linalg.norm(F) / bar) * F / np.linalg.norm(F)
        np.testing.assert_allclose(link.body_position, end - hang, rtol=0, atol=length)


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
    system = build_system(make(tow={"type": "fixed"}))
    res = solve_steady(system)
    assert res.converged
    # At rest the cable pulls straight up at r_T with the wet weight (m - rho V) g, buoyancy
    # rho V g acts up at r_B: no moment about G when
    # tan(pitch) = -((m - rho V) x_T + rho V x_B) / ((m - rho V) z_T + rho V z_B), to the
    # moment imbalance (the Newton tolerance) over the arm's stiffness |F| |r_T|.
    body, rho = system.scenario.body, system.scenario.environment.water_density
    wet, buoyant = body.mass - rho * body.volume, rho * body.volume
    (x_t, _, z_t), (x_b, _, z_b) = body.tow_point, body.centre_of_buoyancy
    pitch = np.arctan(-(wet * x_t + buoyant * x_b) / (wet * z_t + buoyant * z_b))
    tilt = 2 * res.tolerance / (np.linalg.norm(res.body_force) * np.hypot(x_t, z_t))
    assert res.body_euler[1] == pytest.approx(pitch, abs=tilt)
    assert abs(res.body_euler[0]) < tilt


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
