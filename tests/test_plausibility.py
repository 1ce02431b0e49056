"""Plausibility flags (docs/model.md §8.5): a converged state outside what the model means is
reported in every result, and `--strict` turns the report into exit status 4."""

import json

import numpy as np
import pytest

from towopt import KNOT, build_system, simulate, solve_steady, solve_steady_turn

from .conftest import BARE, make, run_cli


def _has(warnings, text):
    return any(text in w for w in warnings)


def test_a_plain_paper_tow_carries_no_warning():
    assert solve_steady(build_system(make())).warnings == []


def test_a_turn_too_tight_for_the_body_is_flagged_not_hidden():
    # R = 20 m at 10 kn: Newton converges to the body on its back at -90 deg pitch, the state
    # a run stops at; the steady solve returns it, flagged
    res = solve_steady_turn(build_system(make()), 20.0)
    assert res.ok and abs(np.degrees(res.body_euler[1])) >= 85.0
    assert _has(res.warnings, "body |pitch| reaches")


def test_an_absurd_speed_is_flagged_with_what_it_does():
    res = solve_steady(build_system(make()), [1000 * KNOT, 0, 0])
    assert res.ok
    for text in ("tow speed 1000.0 kn", "above the sea surface", "strain", "further than"):
        assert _has(res.warnings, text), (text, res.warnings)


def test_a_floating_body_above_the_surface_is_flagged():
    # a buoyant float on 50 m of cable at 5 kn streams up past the tow point's level
    buoy = {"type": "point", "mass": 100.0, "volume": 0.3, "drag_area": 0.5}
    short = BARE | {"length": 50.0, "elements": 5}
    tow = {"type": "straight", "speed_knots": 5.0}
    res = solve_steady(build_system(make(body=buoy, cable={"sections": [short]}, tow=tow)))
    assert res.ok and res.depth < 0  # the model keeps it "in water" above the surface
    assert _has(res.warnings, "the body is above the sea surface")
    assert _has(res.warnings, "cable node(s) above the sea surface")


def test_strain_is_judged_against_the_breaking_load_when_one_is_given():
    soft = BARE | {"axial_stiffness": 2.0e6}  # 1 % strain at 20 kN
    res = solve_steady(build_system(make(cable={"sections": [soft]})))
    assert _has(res.warnings, "above 1.000% (the default limit")
    rated = soft | {"breaking_load": 1.0e6}  # its strain at MBL: 50 %
    assert not _has(
        solve_steady(build_system(make(cable={"sections": [rated]}))).warnings, "strain"
    )
    weak = soft | {"breaking_load": 10.0e3}
    assert _has(solve_steady(build_system(make(cable={"sections": [weak]}))).warnings, "would part")


def test_a_run_flags_the_first_time_a_limit_is_passed(tmp_path):
    weak = BARE | {"breaking_load": 30.0e3}
    sc = make(cable={"sections": [weak]}, tow={"type": "straight", "speed_knots": 12.0})
    run = simulate(build_system(sc), duration=2.0, dt=0.5, backend="vm", output=tmp_path / "r.nc")
    assert _has(run.attrs["warnings"], "would part") and _has(run.attrs["warnings"], "t = 0.0 s")


def test_strict_turns_warnings_into_exit_status_4():
    scenario = "scenarios/paper/cable460_straight.toml"
    plain = run_cli("steady", scenario, "--speed-knots", "1000", "--json")
    assert plain.returncode == 0 and "warning: tow speed" in plain.stderr
    assert _has(json.loads(plain.stdout)["warnings"], "tow speed")
    strict = run_cli("steady", scenario, "--speed-knots", "1000", "--strict")
    assert strict.returncode == 4


@pytest.mark.parametrize("knots", [5.0, 15.0])
def test_paper_speeds_are_inside_the_sane_range(knots):
    res = solve_steady(build_system(make(tow={"type": "straight", "speed_knots": knots})))
    assert not _has(res.warnings, "tow speed")
