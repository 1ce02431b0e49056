"""Optimal control bounded by the cable's pull on the tow point (docs/model.md §8.3, §10)."""

import numpy as np
import pytest

from towopt import build_system, load_scenario, solve_steady
from towopt.errors import InputError
from towopt.ocp import DepthChange, UTurn, Winch, optimize, resimulate, steady_tows

SHORT = "scenarios/paper/cable125_straight.toml"


@pytest.fixture(scope="module")
def system():
    return build_system(load_scenario(SHORT))


def test_a_tension_bound_slows_the_fastest_rise_and_holds(system):
    # rising 5 m by speed alone loads the cable; bounding the tow point's pull below the
    # free optimum's peak makes the manoeuvre slower and puts the pull on the bound. The
    # bound stays above the pull of the steady tow it must end in (higher, the problem has
    # no solution): halfway between the two
    free = optimize(system, DepthChange(depth_change=-5.0, intervals=24))
    limit = (free.tension_tow_point.max() + free.tension_tow_point[-1]) / 2
    bounded = optimize(system, DepthChange(depth_change=-5.0, intervals=24, max_tension=limit))
    assert bounded.objective > free.objective  # (T and the rate penalty, §10.4)
    # IPOPT's constraint tolerance (1e-8, on the squared force) is far below 1e-6 of it
    assert bounded.tension_tow_point.max() <= limit * (1 + 1e-6)
    assert bounded.tension_tow_point.max() >= limit * (1 - 1e-6)  # active
    # the reported pull is the simulator's end force on the same states: the replay agrees
    # to its positions' 1e-6 m times the top element's stiffness EA / L0 (~6e5 N/m) = 1 N
    sim = resimulate(system, bounded)
    np.testing.assert_allclose(sim.tension_tow_point, bounded.tension_tow_point, atol=1.0)


def test_a_depth_change_whose_steady_end_breaks_the_bound_is_refused_before_solving(system):
    # the new steady tow's own pull is a floor for any plan that ends in it: a bound below
    # it is refused at once, naming the pull (IPOPT would run its iterations out)
    free = optimize(system, DepthChange(depth_change=-5.0, intervals=24))
    below = free.tension_tow_point[-1] - 500.0
    with pytest.raises(InputError, match="the steady tow at the new depth pulls"):
        optimize(system, DepthChange(depth_change=-5.0, intervals=24, max_tension=below))
    with pytest.raises(InputError, match="reaches only"):  # beyond the speed limits
        optimize(system, DepthChange(depth_change=-500.0, intervals=24))


def test_a_winch_replay_reports_the_loads_of_the_cable_length_at_each_sample(system):
    # the outputs of a run under a length schedule use each sample's length, as the steps do:
    # end forces agree with the optimizer's to positions' 1e-6 m x EA / L0 (~1 N, above)
    problem = Winch(intervals=60, duration=240.0, seabed_depth=200.0, altitude=40.0,
                    clearance=25.0, payout_max=0.8, length_bounds=(30.0, 400.0),
                    hills=((700.0, 60.0, 250.0),))  # fmt: skip
    res = optimize(system, problem)
    assert np.ptp(res.cable_length) > 2.0  # the length does change
    sim = resimulate(system, res)
    assert sim.attrs["halvings"] == 0  # the same steps as the transcription's
    np.testing.assert_allclose(sim.tension_tow_point, res.tension_tow_point, atol=1.0)


def test_a_uturn_whose_every_steady_end_breaks_the_bound_is_refused_before_solving(system):
    # a U-turn ends in a steady tow with its body in the depth band: by a scan of steady tows
    # (independent of the check's root finding), the least pull among those is a floor
    problem = UTurn(intervals=24, depth_band=2.0)
    U0 = solve_steady(system).speed
    z0 = solve_steady(system).depth
    speeds = np.linspace(problem.limits.speed_min, problem.limits.speed_max, 200)
    tows = [solve_steady(system, [U, 0.0, 0.0]) for U in speeds]
    floor = min(t.tension_tow_point for t in tows if abs(t.depth - z0) <= problem.depth_band)
    step = np.max(np.diff([t.tension_tow_point for t in tows]))  # the scan's resolution
    with pytest.raises(InputError, match="every steady tow with the body in the depth band"):
        optimize(system, UTurn(intervals=24, depth_band=2.0, max_tension=floor - 2 * step))

    bounded = UTurn(intervals=24, depth_band=2.0, max_tension=floor + step)
    steady_at = steady_tows(system, system.parameters)
    assert bounded.warm_start(U0, steady_at)[0] > 0  # above the floor: on to IPOPT
