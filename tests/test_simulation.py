"""Time-domain simulation (docs/model.md §7, §8): steady start, failures, outputs, backends."""

import math

import numpy as np
import pytest

from towopt import (
    GeneralizedAlpha,
    Newmark,
    SimulationError,
    Simulator,
    build_system,
    build_tow_path,
    load_result,
    load_scenario,
    simulate,
)

from .conftest import make, newton_slack

UTURN = "scenarios/paper/cable460_uturn_15kn.toml"


def test_run_started_from_the_steady_tow_stays_there():
    sc = make(tow={"type": "straight", "speed_knots": 10.0})
    system = build_system(sc)
    res = simulate(system, duration=200.0, dt=0.1, backend="vm")
    assert res.complete
    # Only unbalanced residuals can move it: the steady start's (within its tolerance, the
    # same 1e-9 of the force scale) and a step's. Applied suddenly, an imbalance moves a
    # force by at most twice itself, and the nodes by that over the cable's stiffness.
    imbalance = res.attrs["newton_tolerance"] + res.attrs["max_step_residual"]  # [N]
    force, length = newton_slack(imbalance, res.element_tension.min(), system)
    assert np.ptp(res.tension_body) < force  # [N], over 200 s
    assert np.ptp(res.body_depth) < length  # [m]


def test_netcdf_file_has_the_documented_variables_and_no_temporary_is_left(tmp_path):
    out = tmp_path / "run.nc"
    system = build_system(load_scenario(UTURN))
    res = simulate(system, duration=30.0, backend="vm", output=out)
    ds = load_result(out)
    for name in (
        "body_position",
        "body_depth",
        "body_euler",
        "tension_tow_point",
        "tension_body",
        "element_tension",
        "node_position",
        "tow_point_position",
    ):
        assert name in ds and "units" in ds[name].attrs
    assert ds["body_euler"].attrs["units"] == "deg" and ds["time"].attrs["units"] == "s"
    assert ds.sizes["time"] == 31 and ds.sizes["node"] == 13
    assert ds.attrs["complete"] == 1 and "U-turn" in ds.attrs["scenario"]
    np.testing.assert_allclose(ds["body_depth"].values, res.body_depth)
    np.testing.assert_allclose(ds["tow_point_position"].values[-1, 0], 30 * 15 * 0.514444)
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]


def test_uturn_long_cable_dives_and_runs_inside_the_ship_circle():
    system = build_system(load_scenario(UTURN))
    res = simulate(system, duration=420.0, backend="vm")  # turn starts at 200 s
    assert res.complete
    d0 = res.body_depth[0]
    mid = np.argmin(np.abs(res.time - 410.0))
    assert res.body_depth[mid] > d0 + 1.0  # deeper mid-turn
    centre = np.array([200 * 15 * 0.514444, 1000.0])
    assert np.hypot(*(res.body_position[mid, :2] - centre)) < 1000.0  # inside the circle
    # taut through the turn: every element beyond the slack blend, on the linear branch
    # (the simulator itself refuses non-finite states, so no finiteness check here)
    sections = system.scenario.cable.sections
    ea = np.repeat([s.axial_stiffness for s in sections], system.layout.section_elements)
    assert np.all(res.element_tension > ea * system.scenario.cable.slack_blend)


def test_compiled_backend_matches_the_virtual_machine():
    # a consistency check, not a validation: the same equations through two evaluators and
    # two Newton solvers (exact Newton with CasADi's LU; modified Newton with a banded LU in
    # C; the outputs by CasADi's VM and by their C compiled with the step). Each step stops
    # within the Newton tolerance tol [N] of R = 0, the modified one just under it, the
    # exact one far below: the forces differ by about tol, the bounds leave 10x for what
    # carries over from step to step.
    system = build_system(load_scenario(UTURN))
    vm = simulate(system, duration=300.0, backend="vm")
    c = simulate(system, duration=300.0, backend="compiled")
    assert c.attrs["backend"] == "compiled"
    tol = c.attrs["newton_tolerance"]
    assert tol == vm.attrs["newton_tolerance"]
    np.testing.assert_allclose(c.body_depth, vm.body_depth, rtol=1e-9)
    np.testing.assert_allclose(c.element_tension, vm.element_tension, rtol=0, atol=10 * tol)
    np.testing.assert_allclose(c.tow_point_force, vm.tow_point_force, rtol=0, atol=10 * tol)


def test_generalized_alpha_runs_the_same_manoeuvre_closely():
    # Both are second order: each differs from the exact motion by about 4/3 of its change
    # when dt is halved (Richardson), so they differ from each other by at most the sum.
    system = build_system(load_scenario(UTURN))
    errors, depths = [], []
    for integrator in (Newmark(), GeneralizedAlpha(0.8)):
        coarse, fine = (
            simulate(
                system, duration=300.0, dt=dt, output_every=k, integrator=integrator, backend="vm"
            )
            for dt, k in ((0.1, 10), (0.05, 20))
        )
        errors.append(4 / 3 * np.abs(fine.body_depth - coarse.body_depth).max())
        depths.append(coarse.body_depth)
    assert np.abs(depths[1] - depths[0]).max() < sum(errors), errors


def test_a_run_that_cannot_converge_stops_with_the_time_and_residual_and_an_incomplete_file(
    tmp_path,
):
    sc = make(tow={"type": "turn", "speed_knots": 15.0, "radius": 10.0, "angle_deg": 720.0})
    out = tmp_path / "bad.nc"
    with pytest.raises(SimulationError) as err:
        # a 10 m turning circle at 15 kn, 100 s steps: no retry (4 halvings) can save it
        simulate(
            build_system(sc), duration=600.0, dt=100.0, backend="vm", max_halvings=4, output=out
        )
    text = str(err.value)
    assert "stopped at t =" in text and "residual" in text
    partial = err.value.result
    assert not partial.complete and partial.time[-1] < 600.0
    ds = load_result(out)
    assert ds.attrs["complete"] == 0 and "stopped at t" in ds.attrs["message"]
    assert np.all(np.isfinite(ds["body_depth"].values))


def test_failed_steps_are_retried_with_halved_steps():
    # 20 s steps fail where the turn starts (t = 200 s) without retries, pass with them
    system = build_system(load_scenario(UTURN))
    with pytest.raises(SimulationError, match="stopped at t = 200"):
        simulate(system, duration=800.0, dt=20.0, backend="vm", max_halvings=0)
    res = simulate(system, duration=800.0, dt=20.0, backend="vm", max_halvings=3)
    assert res.complete and res.attrs["halvings"] > 0


def test_body_near_the_pitch_singularity_stops_cleanly():
    system = build_system(load_scenario(UTURN))
    sim = Simulator(
        system, build_tow_path(system.scenario.tow), integrator=Newmark(), output_every=10
    )
    q, v, _ = sim.initial_state()
    q, v = q.copy(), v.copy()
    q[-2], v[-2] = math.radians(84.0), 3.0  # pitching up at 3 rad/s
    with pytest.raises(SimulationError, match="pitch reached") as err:
        sim.run(1.0, 0.01, initial=(q, v))
    assert not err.value.result.complete


def test_large_models_compile_from_the_map_graph_and_match_the_virtual_machine():
    # consistency of two evaluators, as above
    from towopt.compile import SX_CODEGEN_ELEMENTS

    sc = load_scenario(UTURN)
    sections = [s.model_copy(update={"elements": s.elements * 6}) for s in sc.cable.sections]
    sc = sc.model_copy(update={"cable": sc.cable.model_copy(update={"sections": sections})})
    system = build_system(sc)
    assert system.layout.n_elements > SX_CODEGEN_ELEMENTS  # generated from the MX map graph
    vm = simulate(system, duration=20.0, backend="vm")
    c = simulate(system, duration=20.0, backend="compiled")
    np.testing.assert_allclose(c.body_depth, vm.body_depth, rtol=1e-9)
    np.testing.assert_allclose(c.element_tension, vm.element_tension, rtol=1e-7, atol=1e-3)
