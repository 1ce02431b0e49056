"""The winch in runs (docs/model.md §7.5): payout and haul-in under a length schedule, the
cable's mass through payout, a constant-tension winch, bad winch input.

Independent references: the steady tow of the final cable length (a separate solve of a
separately built model), the cable's inertia summed from the assembled equations against
its mass per length times its length, and the tension band the control law states.
"""

import math

import numpy as np
import pytest

from towopt import build_system, parse_scenario, simulate, solve_steady
from towopt.errors import ScenarioError, Status, SteadyError
from towopt.winch import LengthSchedule

from .conftest import BARE, FAIRING

KNOTS = 5.0
RHO, G = 1025.0, 9.81


def paper(bare_length, **extra):
    """The paper's cable (bare section `bare_length` [m], 9 elements, over the 125 m faired
    section) and body, towed straight at 5 kn."""
    data = {
        "cable": {"sections": [{**BARE, "length": bare_length}, FAIRING]},
        "body": {"type": "rigid", "preset": "paper"},
        "tow": {"type": "straight", "speed_knots": KNOTS},
        "simulation": {"dt": 0.2, "output_every": 5},
        **extra,
    }
    return parse_scenario(data, "winch.toml")


def steady_of(total_length):
    return solve_steady(build_system(paper(total_length - 125.0)))


@pytest.mark.parametrize(
    "commands, final",
    [([[10.0, 460.0]], 460.0), ([[10.0, 460.0], [300.0, 200.0]], 200.0)],
    ids=["payout", "payout then haul-in"],
)
def test_paying_out_and_hauling_in_end_in_the_steady_tow_of_the_final_length(commands, final):
    # from the steady tow of 200 m of cable, the winch pays out to 460 m at 1 m/s (and
    # hauls back in); after settling the run is the steady tow of the final length: depth
    # within 0.5 m, tension within 0.5 % (the bounds; the settling transient
    # decays with the tow's slowest time constant, ~60 s, well inside the 900 s run)
    winch = {"mode": "length", "commands": commands, "max_rate": 1.0, "max_acceleration": 0.5}
    run = simulate(build_system(paper(75.0, winch=winch)), duration=900.0)
    assert run.ok, run.message
    assert run.cable_length[0] == 200.0 and run.cable_length[-1] == pytest.approx(final)
    assert np.max(run.cable_length) == pytest.approx(460.0)
    ref = steady_of(final)
    assert run.body_depth[-1] == pytest.approx(ref.depth, abs=0.5)
    assert run.tension_tow_point[-1] == pytest.approx(ref.tension_tow_point, rel=5e-3)
    assert abs(ref.depth - steady_of(200.0 if final == 460.0 else 460.0).depth) > 50


def test_the_cable_mass_in_the_water_and_on_the_drum_is_conserved_through_payout():
    # the cable's inertia, summed from the assembled equations under a uniform unit
    # acceleration along X (no added mass: Cm = 0; at rest, so no drag; elastic forces are
    # internal and cancel), is its mass in the water; with the drum's (mu x the cable not
    # paid out) the total stays the same to round-off at every sample of a payout
    bare, fairing = (
        {**BARE, "added_mass_coefficient": 0.0},
        {**FAIRING, "added_mass_coefficient": 0.0},
    )
    data = {
        "cable": {"sections": [{**bare, "length": 75.0}, fairing]},
        "body": {"type": "point", "mass": 1000.0, "volume": 0.3, "drag_area": 1.0},
        "tow": {"type": "straight", "speed_knots": KNOTS},
        "winch": {"mode": "length", "commands": [[5.0, 300.0]], "max_rate": 2.0},
    }
    system = build_system(parse_scenario(data))
    run = simulate(system, duration=160.0, dt=0.2, output_every=25)
    i_len = system.parameter_index("cable.sections.0.length")
    drum = 400.0  # [m] of bare cable on the drum at the start, beyond the 75 m paid out
    totals = []
    for k in range(len(run.time)):
        p = system.parameters.copy()
        p[i_len] = run.cable_length[k] - 125.0
        e_x = system.translation_velocity([1.0, 0.0, 0.0])
        tow = np.concatenate([run.tow_point[k], np.zeros(3), [1.0, 0.0, 0.0]])
        rows = np.array(system.residual(run.q[k], 0 * e_x, e_x, tow, p)).ravel()
        obs = system.observe(q=run.q[k], v=0 * e_x, a=e_x, tow=tow, p=p)
        inertia = rows[0::3].sum() - float(obs["tow_point_force"][0]) - 1000.0
        on_drum = BARE["mass_per_length"] * (drum - (run.cable_length[k] - 200.0))
        totals.append(inertia + on_drum)
        in_water = BARE["mass_per_length"] * (run.cable_length[k] - 125.0) + 8.32 * 125.0
        assert inertia == pytest.approx(in_water, rel=1e-9)
    assert np.ptp(run.cable_length) > 50.0  # it did pay out
    np.testing.assert_allclose(totals, totals[0], rtol=1e-12)


def speeding_up():
    """A drag-dominated tow (a light point body with a large drag area) speeding up from 4
    to 6 kn at 30 s, on the paper's 460 m cable, and a tension 5 % above its steady pull."""
    body = {"type": "point", "mass": 500.0, "volume": 0.3, "drag_area": 4.0}
    speed_up = {
        "type": "legs",
        "speed_knots": 4.0,
        "legs": [{"type": "straight", "length": 100.0}],
        "speed_changes": [{"time": 30.0, "speed_knots": 6.0}],
    }
    fixed = {"cable": {"sections": [BARE, FAIRING]}, "body": body, "tow": speed_up}
    return fixed, 1.05 * solve_steady(build_system(parse_scenario(fixed))).tension_tow_point


def test_a_constant_tension_winch_holds_its_band_while_the_ship_speeds_up():
    # at a fixed length the pull rises ~40 %. The tension winch's law pays out at
    # max_rate tanh(e / (band T*)), e = T - T*: while it needs less than tanh(1) = 76 % of
    # its rate, the error stays below band x T* (10 %); its steady state is the target.
    fixed, target = speeding_up()
    winch = {"mode": "tension", "target_tension": target, "max_rate": 2.0, "band": 0.1}
    tension = build_system(parse_scenario({**fixed, "winch": winch}))
    steady = solve_steady(tension)
    assert steady.tension_tow_point == pytest.approx(target, rel=1e-9)
    assert steady.q[tension.layout.winch_index] > 460.0  # more cable for a 5 % higher pull
    run = simulate(tension, duration=240.0, dt=0.2, output_every=5)
    rate = np.gradient(run.cable_length, run.time)
    assert np.max(np.abs(rate)) < 2.0 * math.tanh(1.0)
    assert np.max(np.abs(run.tension_tow_point / target - 1)) < 0.1
    held = simulate(build_system(parse_scenario(fixed)), duration=240.0, dt=0.2, output_every=5)
    assert np.max(held.tension_tow_point) > 1.3 * target  # without the winch: far outside
    assert run.cable_length[-1] > run.cable_length[0] + 50.0  # it rendered cable


def test_a_tension_winch_stops_at_its_drum_limit_and_says_so():
    # the same speed-up with only 20 m more cable on the drum than the steady tow uses:
    # the command tapers to zero over the last 4 max_rate tau = 32 m (tau = 4 s), so the
    # drive (tau l'' + l' = max_rate (L_max - l) / 32 m, critically damped) comes to rest
    # on the limit without passing it; the pull then rises out of the band, and the run
    # says why.
    fixed, target = speeding_up()
    winch = {"mode": "tension", "target_tension": target, "max_rate": 2.0, "band": 0.1}
    free = build_system(parse_scenario({**fixed, "winch": winch}))
    length = solve_steady(free).q[free.layout.winch_index]
    limit = length + 20.0
    system = build_system(parse_scenario({**fixed, "winch": {**winch, "max_length": limit}}))
    w = system.layout.winch_index
    assert solve_steady(system).q[w] == pytest.approx(length, rel=1e-9)
    run = simulate(system, duration=240.0, dt=0.2, output_every=5)
    assert np.max(run.cable_length) <= limit
    assert run.cable_length[-1] == pytest.approx(limit, abs=1.0)
    assert np.max(run.tension_tow_point) > 1.15 * target
    assert any("ran into its max_length" in w for w in run.attrs["warnings"])
    # half as much pull again would need more cable than the drum holds: no steady tow
    p = system.with_parameters({"winch.target_tension": 1.5 * target})
    with pytest.raises(SteadyError, match="no steady tow at the tension winch's target"):
        solve_steady(system, p=p)
    res = solve_steady(system, p=p, throw=False)  # followed to the drum: infeasible
    assert res.status is Status.UNREACHABLE and "the drum's limit stops the winch" in res.message
    # and it is: the tow held at the drum's whole length pulls less than that target
    at_limit = system.with_parameters({"winch.active": 0.0, "winch.hold_length": limit}, p=p)
    assert solve_steady(system, p=at_limit).tension_tow_point < 1.5 * target


def test_a_tension_winch_finds_the_length_of_a_target_far_from_the_scenario_length():
    # the target is the pull of the 250 m tow: the winch must haul in from 460 m to exactly
    # 250 m (the pull grows with the length, so that is the one steady tow at the target);
    # a Newton solve straight from the 460 m tow does not get there, the continuation in
    # the target does (docs/model.md §6.4)
    target = steady_of(250.0).tension_tow_point
    winch = {"mode": "tension", "target_tension": target}
    system = build_system(paper(335.0, winch=winch))
    res = solve_steady(system)
    assert res.q[system.layout.winch_index] == pytest.approx(250.0, rel=1e-6)
    assert res.tension_tow_point == pytest.approx(target, rel=1e-6)


def test_a_move_follows_its_rate_and_acceleration_limits():
    law = LengthSchedule([(10.0, 300.0)], 200.0, max_rate=1.0, max_acceleration=0.5)
    t = np.linspace(0, 200, 20001)
    length, rate = np.array([law(x) for x in t]).T
    assert length[0] == 200.0 and length[-1] == pytest.approx(300.0, abs=1e-12)
    assert np.max(rate) == pytest.approx(1.0) and np.all(
        np.abs(np.diff(rate)) <= 0.5 * 0.01 + 1e-12
    )
    # the rate is the length's derivative: a central difference across a jump of the
    # acceleration a errs by at most a h / 4 (h = 0.01 s)
    np.testing.assert_allclose(np.gradient(length, t), rate, atol=0.5 * 0.01 / 4 + 1e-9)
    assert law(10.0 + 100 / 1.0 + 1.0 / 0.5)[0] == pytest.approx(300.0)  # D/v + v/a


def test_a_short_move_is_a_triangle_that_never_reaches_the_full_rate():
    # a move of D = 1 m at a = 0.5 m/s^2 cannot reach 1 m/s (that takes v^2 / a = 2 m):
    # it accelerates for sqrt(D / a), peaks at sqrt(D a) and stops after 2 sqrt(D / a);
    # hauling in is the same move with the sign changed
    for target, sign in [(201.0, 1.0), (199.0, -1.0)]:
        law = LengthSchedule([(10.0, target)], 200.0, max_rate=1.0, max_acceleration=0.5)
        t = np.linspace(10.0, 14.0, 4001)
        length, rate = np.array([law(x) for x in t]).T
        assert law(10.0 + math.sqrt(2.0))[1] == pytest.approx(sign * math.sqrt(0.5), rel=1e-12)
        assert np.max(sign * rate) <= math.sqrt(0.5) + 1e-12
        assert law(10.0 + 2 * math.sqrt(2.0)) == pytest.approx((target, 0.0), abs=1e-12)
        assert np.all(np.abs(np.diff(rate)) <= 0.5 * 1e-3 + 1e-12)


def test_a_tension_winch_drive_reaches_its_rate_with_its_time_constant():
    # a body hanging from a fixed tow point; at t = 0 the target drops to a fifth of the
    # pull, so tanh((T - T*) / (band T*)) = 1 to round-off and the drive equation is
    # tau dr/dt + r = max_rate from rest: r = max_rate (1 - exp(-t / tau)), tau =
    # max_rate / max_acceleration = 5 s. Newmark is the trapezoidal rule on this equation;
    # its error in r is at most max_rate (dt / tau)^2 / (12 e) (a 1e-5 of max_rate here)
    line = {
        **BARE,
        "length": 100.0,
        "elements": 5,
        "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.01},
    }
    data = {
        "cable": {"sections": [line]},
        "body": {"type": "point", "mass": 500.0, "drag_area": 0.1},
        "tow": {"type": "fixed"},
    }
    pull = solve_steady(build_system(parse_scenario(data))).tension_tow_point
    winch = {"mode": "tension", "target_tension": pull, "max_rate": 1.0, "max_acceleration": 0.2}
    system = build_system(parse_scenario({**data, "winch": winch}))
    steady = solve_steady(system)
    assert steady.q[system.layout.winch_index] == pytest.approx(100.0, rel=1e-9)
    p = system.parameters.copy()
    p[system.parameter_index("winch.target_tension")] = pull / 5
    v0 = np.zeros_like(steady.q)
    run = simulate(system, duration=30.0, dt=0.1, output_every=1, p=p, initial=(steady.q, v0))
    t, tau = run.time, 5.0
    assert np.min(run.tension_tow_point) > 0.5 * pull  # saturated all the way
    rate = np.array(run.v)[:, system.layout.winch_index]
    np.testing.assert_allclose(rate, 1.0 - np.exp(-t / tau), rtol=0, atol=(0.1 / tau) ** 2 / 12)
    paid = t - tau * (1 - np.exp(-t / tau))  # the length: the rate integrated
    np.testing.assert_allclose(run.cable_length - 100.0, paid, rtol=0, atol=(0.1 / tau) ** 2)


LOWERED = {"ct": 0.5, "D": 0.03, "mu": 2.0, "M": 500.0}
"""The lowering rig: tangential drag coefficient, diameter [m], mass per length [kg/m] of a
stiff 50 m line, the dragless body's mass [kg]."""


def lowering(command, rate, acceleration):
    """A 500 kg dragless body hanging on a stiff 50 m line (10 elements, no added mass) from
    a fixed tow point in still water, lowered by the winch to `command` [time, length]."""
    line = {
        "length": 50.0,
        "elements": 10,
        "diameter": LOWERED["D"],
        "mass_per_length": LOWERED["mu"],
        "axial_stiffness": 1e8,
        "added_mass_coefficient": 0.0,
        "drag": {"law": "crossflow", "normal": 1.2, "tangential": LOWERED["ct"]},
    }
    winch = {"mode": "length", "commands": [command], "max_rate": rate}
    return parse_scenario(
        {
            "cable": {"sections": [line]},
            "body": {"type": "point", "mass": LOWERED["M"]},
            "tow": {"type": "fixed"},
            "winch": {**winch, "max_acceleration": acceleration},
        }
    )


def test_a_payout_starts_and_stops_without_a_transient_of_its_own():
    # lowering a 500 kg dragless body on a stiff 50 -> 150 m line from a fixed tow point in
    # still water. Taken as rigid, the line's pull is its wet weight, less the tangential
    # drag of material moving at the rate r, less the inertia of body and line accelerating
    # at the winch's a (all its material moves at r along it). An elastic line adds what
    # any elastic line adds: each jump of the acceleration by a rings the line's axial mode
    # with an amplitude (M + mu l) a (a step load on a spring-mass; 10 % margin for the
    # line's distributed mass and higher modes). Anything the payout mechanism injected
    # would come on top. Before the move the run is at rest.
    r, acc = 0.5, 0.05
    ct, D, mu, M = (LOWERED[k] for k in ("ct", "D", "mu", "M"))
    commands = [[5.0, 150.0]]
    run = simulate(
        build_system(lowering(commands[0], r, acc)), duration=240.0, dt=0.1, output_every=1
    )
    t = run.time
    length, rate = np.array([LengthSchedule(commands, 50.0, r, acc)(x) for x in t]).T
    ramp = r / acc  # 10 s; full rate from 15 s, braking from 205 s, stopped at 215 s
    accel = acc * (((t > 5) & (t < 5 + ramp)) * 1.0 - ((t > 205) & (t < 205 + ramp)))
    w = (mu - RHO * np.pi * D**2 / 4) * G
    rigid = w * length + M * G - 0.5 * RHO * D * ct * rate**2 * length - (M + mu * length) * accel
    deviation = run.tow_point_force[:, 2] - rigid  # the cable pulls the tow point down (+Z)
    assert np.max(np.abs(deviation[t < 5])) < 1e-6
    jumps = [5, 15, 205, 215]  # [s]: the acceleration steps by a at each
    rings = 1.1 * np.cumsum([(M + mu * np.interp(j + 10, t, length)) * acc for j in jumps])
    for start, end, bound in zip(jumps, jumps[1:] + [240], rings, strict=True):
        window = (t >= start) & (t < end)
        assert np.max(np.abs(deviation[window])) < bound
    # the ringing averages out at full rate (~1000 axial periods), leaving no bias: less
    # than the 0.5 N momentum flux mu r^2 the model leaves out (docs/model.md §7.5)
    assert abs(np.mean(deviation[(t > 20) & (t < 200)])) < mu * r**2


@pytest.mark.parametrize(
    "winch, message",
    [
        ({"mode": "length", "commands": [[10.0, 300.0], [5.0, 400.0]]}, "must increase strictly"),
        (
            {"mode": "length", "commands": [[0.0, 900.0]], "max_length": 800.0},
            "beyond the cable on the drum",
        ),
        ({"mode": "length", "commands": [[0.0, 100.0]]}, "too short"),
        ({"mode": "length", "commands": [[0.0, -5.0]]}, "winch.commands.0.1"),
        ({"mode": "tension"}, "takes target_tension"),
        ({"mode": "length", "commands": [[0.0, 300.0]], "max_rate": -1.0}, "winch.max_rate"),
    ],
)
def test_bad_winch_input_names_the_field_and_the_rule(winch, message):
    with pytest.raises(ScenarioError, match=message):
        paper(335.0, winch=winch)


def test_a_schedule_faster_than_the_winch_is_refused_before_the_run():
    winch = {"mode": "length", "commands": [[0.0, 300.0], [20.0, 460.0]], "max_rate": 1.0}
    with pytest.raises(ScenarioError, match="takes 102.0 s .* past the next command at 20 s"):
        simulate(build_system(paper(75.0, winch=winch)), duration=60.0)


def test_generalized_alpha_takes_the_winch_length_where_it_takes_the_nodes():
    # the top section's rest length is averaged between the step's ends like the nodes; taken
    # at the step's end instead it would lead them by alpha_f dl/dt dt, a strain error of
    # EA alpha_f dl/dt dt / l_top (~11 kN here at 1 m/s). The two second-order integrators
    # then agree to O((dt / tau)^2) of the tension, tau = max_rate / max_acceleration = 5 s
    # the shortest time scale the winch imposes: (0.2 / 5)^2 x 47 kN = 75 N
    from towopt import GeneralizedAlpha, Newmark, load_scenario

    system = build_system(load_scenario("scenarios/examples/payout.toml"))
    runs = [
        simulate(system, duration=300.0, integrator=i, backend="vm")
        for i in (Newmark(), GeneralizedAlpha(0.8))
    ]
    paying = (runs[0].time > 20) & (runs[0].time < 290)
    difference = runs[1].tension_tow_point - runs[0].tension_tow_point
    assert np.max(np.abs(difference[paying])) < (0.2 / 5) ** 2 * 47e3


def test_paid_out_cable_meets_the_water_at_the_payout_rate():
    # lowering a dragless body on a vertical line from a fixed tow point in still water at a
    # constant rate r: every bit of the line's material moves down at r (the nodes, at fixed
    # fractions of the line, move slower near the top; the feed makes up the difference), so
    # the tangential drag is uniform, 1/2 rho D Ct r^2 per metre, and the tow point holds
    # the wet weight less that drag on the whole line (at the cruise rate, no acceleration).
    # Without the feed the drag would fall linearly to zero at the top: half of it.
    r = 1.0
    ct, D, mu = (LOWERED[k] for k in ("ct", "D", "mu"))
    system = build_system(lowering([1.0, 150.0], r, 0.5))
    run = simulate(system, duration=80.0, dt=0.1, output_every=10, backend="vm")
    w = (mu - 1025.0 * np.pi * D**2 / 4) * 9.81
    cruise = (run.time > 30.0) & (run.time < 80.0)  # at the full rate, past the start
    length = run.cable_length[cruise]
    drag = 0.5 * 1025.0 * D * ct * r**2 * length
    expected = w * length + 500 * 9.81 - drag
    pull = run.tow_point_force[cruise, 2]  # the cable pulls the tow point down (+Z)
    # the start of the payout leaves the line's axial mode ringing by a few newtons: the
    # mean over the window removes it; the feed's drag is told apart by its 5 % margin from
    # the no-feed half-drag (50 % away)
    assert abs(np.mean(pull - expected)) < 0.05 * np.mean(drag)
    assert abs(np.mean(pull - (expected + drag / 2))) > 0.4 * np.mean(drag)
