"""What the user asked for is what runs: no silent overrides, fallbacks or extrapolations.

Each test fails on the behaviour before the fix: a sweep case ran with default simulation
settings, a round-off Newton step counted as converged silently, steps accepted above the
tolerance went uncounted, a run on an accelerating path started with zero acceleration, a
recorded track was extrapolated, and the numerical defaults were not in the result file.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from towopt import (
    InputError,
    Newmark,
    Simulator,
    build_system,
    build_tow_path,
    load_result,
    load_scenario,
    load_sweep,
    run_sweep,
    simulate,
    solve_steady,
)

from .conftest import make, run_cli

UTURN = Path("scenarios/paper/cable460_uturn_10kn.toml").resolve()


def test_a_sweep_simulation_case_runs_exactly_as_the_scenario_alone(tmp_path):
    text = UTURN.read_text()
    text = re.sub(r"\[simulation\].*", "", text, flags=re.S)  # our own settings below
    text = text.replace("turn_start = 200.0", "turn_start = 0.0")  # turning from the start
    text += (
        '\n[simulation]\nduration = 60.0\ndt = 0.5\noutput_every = 4\nintegrator = "generalized-alpha"'
        "\nrho_inf = 0.6\nmax_halvings = 2\n"
    )
    scenario = tmp_path / "case.toml"
    scenario.write_text(text)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        f'scenario = "{scenario}"\ncompute = "simulation"\n[parameters]\n'
        '"tow.speed_knots" = [10.0]\n[simulation]\noutputs = ["final:body_depth", '
        '"max:tension_body"]\n'
    )
    ds = run_sweep(load_sweep(sweep), tmp_path / "out.nc")
    alone = simulate(build_system(load_scenario(scenario)), backend="vm")
    assert alone.attrs["integrator"] == "GeneralizedAlpha" and alone.attrs["output_every"] == 4
    assert float(ds["final:body_depth"].values[0]) == pytest.approx(alone.body_depth[-1], rel=1e-9)
    assert float(ds["max:tension_body"].values[0]) == pytest.approx(
        alone.tension_body.max(), rel=1e-9
    )
    # the test can tell: the defaults the sweep used to take give another answer
    system = build_system(load_scenario(scenario))
    default = simulate(system, backend="vm", integrator=Newmark(), output_every=10)
    assert abs(default.body_depth[-1] - alone.body_depth[-1]) > 1e-6


def test_a_round_off_newton_step_above_tolerance_is_flagged(monkeypatch, tmp_path):
    """With a tolerance below the residual floor of double precision Newton can only stop on
    a negligible step: the result says so, with its residual, and --strict fails."""
    import towopt.steady

    monkeypatch.setattr(towopt.steady, "TOLERANCE", 1e-30)
    system = build_system(load_scenario("scenarios/paper/cable460_straight.toml"))
    res = solve_steady(system, throw=False)
    assert res.ok and res.residual > res.tolerance
    assert (
        res.warnings and "round-off" in res.warnings[0] and f"{res.residual:.3e}" in res.warnings[0]
    )
    out = run_cli("steady", "scenarios/paper/cable460_straight.toml", "--strict")
    assert out.returncode == 4 and "warning: converged by a round-off" in out.stderr


def test_steps_accepted_above_the_tolerance_are_counted_and_the_rule_is_a_setting(monkeypatch):
    """A step tolerance 1e-13 of the force scale lies below the residual floor (~1e-12 of
    it): every step then ends on Newton's round-off step, within the default 100x window.
    (A run never sets its tolerance below its round-off floor, `integrators.ROUNDOFF`;
    here that floor is switched off to provoke it.)"""
    import towopt.integrators
    import towopt.simulation

    monkeypatch.setattr(towopt.simulation, "STEP_TOLERANCE", 1e-13)
    monkeypatch.setattr(towopt.integrators, "STEP_TOLERANCE", 1e-13)
    monkeypatch.setattr(towopt.integrators, "ROUNDOFF", 0.0)
    system = build_system(load_scenario(UTURN))
    run = simulate(system, duration=10.0, dt=0.5, backend="vm")
    steps = run.attrs["steps"]
    assert run.attrs["accept_factor"] == 100.0
    assert 0 < run.attrs["steps_above_tolerance"] <= steps
    assert run.attrs["max_step_residual"] > run.attrs["newton_tolerance"]
    assert run.attrs["warnings"] and "above the tolerance" in run.attrs["warnings"][0]
    strict = make(**{"simulation__accept_factor": 1.0, "tow__type": "uturn"})
    failed = simulate(build_system(strict), duration=10.0, dt=0.5, backend="vm", throw=False)
    assert not failed.ok and "Newton did not converge" in failed.message


def test_a_run_on_a_path_that_accelerates_at_once_starts_consistent():
    """A turn from t = 0: the tow point accelerates at U^2/R at once, so the start must solve
    R(q0, v0, a0, tow(0)) = 0 for a0 (zero acceleration leaves a residual of mass x U^2/R)."""
    sc = make(
        **{
            "tow": {"type": "uturn", "speed_knots": 10.0, "radius": 500.0, "turn_start": 0.0},
        }
    )
    system = build_system(sc)
    path = build_tow_path(sc.tow)
    sim = Simulator(system, path)
    q, v, a = sim.initial_state()
    tow = np.concatenate(path.state(0.0))
    residual = np.abs(np.array(system.residual(q, v, a, tow, system.parameters))).max()
    zero = np.abs(np.array(system.residual(q, v, 0 * a, tow, system.parameters))).max()
    assert residual < 1e-6 * zero and zero > 1.0  # [N]: the fix matters by orders of magnitude
    assert np.abs(a).max() > 0


def test_a_run_longer_than_its_recorded_track_is_refused_before_it_starts(tmp_path):
    track = tmp_path / "track.csv"
    t = np.linspace(0.0, 100.0, 51)
    np.savetxt(track, np.column_stack([t, 5.0 * t, 0 * t]), delimiter=",", header="t,x,y")
    sc = tmp_path / "track.toml"
    text = Path("scenarios/paper/cable460_straight.toml").read_text()
    text = re.sub(
        r"\[tow\].*?(?=\n\[|\Z)", '[tow]\ntype = "track"\nfile = "track.csv"\n', text, flags=re.S
    )
    sc.write_text(text)
    system = build_system(load_scenario(sc))
    with pytest.raises(InputError, match="ends at t = 100 s"):
        simulate(system, duration=150.0, dt=1.0)
    out = run_cli("run", str(sc), "--duration", "150", "-q", "-o", str(tmp_path / "x.nc"))
    assert out.returncode == 2 and "extrapolate" in out.stderr and not (tmp_path / "x.nc").exists()
    assert simulate(system, duration=100.0, dt=1.0).ok  # up to its end is fine


def test_every_numerical_default_is_recorded_in_the_result_and_documented(tmp_path):
    doc = Path("docs/model.md").read_text()
    section = doc[doc.index("## 14.") :]
    documented = set(re.findall(r"^\| `(\w+)` \|", section, flags=re.M))
    out = tmp_path / "run.nc"
    system = build_system(load_scenario(UTURN))
    simulate(system, duration=2.0, dt=1.0, backend="vm", output=out)
    recorded = json.loads(load_result(out).attrs["model_settings"])
    assert set(recorded) == documented
    steady = json.loads(run_cli("steady", str(UTURN), "--json").stdout)
    assert steady["model_settings"] == recorded


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"duration": 0.0}, "duration = 0.0: must be a number > 0"),
        ({"duration": -5.0}, "duration = -5.0: must be a number > 0"),
        ({"dt": 0.0}, "dt = 0.0: must be a number > 0"),
        ({"duration": 0.5, "dt": 0.2}, "not a whole number of steps"),
        ({"output_every": 0}, "output_every = 0"),
    ],
)
def test_run_settings_are_never_replaced_or_rounded_silently(kwargs, message):
    """0 is not 'missing' (it used to become the scenario's 600 s / 0.1 s), and a duration
    that is not a whole number of steps used to be rounded without notice."""
    system = build_system(make())
    for backend in ("vm", "auto"):  # refused before a backend is chosen or anything built
        with pytest.raises(InputError, match=re.escape(message)):
            simulate(system, **({"duration": 1.0, "dt": 0.5} | kwargs), backend=backend)


def test_inputs_that_would_be_ignored_are_refused(tmp_path):
    from towopt import ScenarioError, design

    sweep = tmp_path / "dt.toml"
    scenario = Path("scenarios/paper/cable460_straight.toml").resolve()
    sweep.write_text(
        f'scenario = "{scenario}"\ncompute = "simulation"\n[parameters]\n'
        '"simulation.dt" = [0.1, 0.2]\n[simulation]\ndt = 0.5\n'
    )
    with pytest.raises(ScenarioError, match="also set in the sweep's"):
        load_sweep(sweep)  # the swept dt used to be overridden by the sweep's own
    system = build_system(load_scenario(scenario))
    with pytest.raises(InputError, match="solving for the speed"):
        design(system, 250.0, solve_for="speed", speed=4.0)  # the speed was silently unused
