"""Energy and stability when the ship's tow point moves in waves (docs/model.md §5.5, §7, §8.3).

**Which dt for waves, and why.** The tow point's motion spans the encounter band of the sea
state, and what a run is read for, the tow-point tension, answers to it through the system's
own dynamics (inertia, the stiff axial spring, drag). So the step is set by the band that
carries the *tension*, not the motion's displacement: its top omega_T, the encounter
frequency below which 99 % of the tension variance lies, follows from the linear response
about the steady tow (docs/model.md §10.2, `linear.frequency_response`, the screening estimate
`towopt steady` prints for a sea state) before any run, and the step resolves omega_T's period
with at least STEPS_PER_PERIOD = 10 steps:

  dt <= 2 pi / (10 omega_T).

Average-acceleration Newmark answers a harmonic at omega as if at (2 / dt) tan(omega dt / 2),
(omega dt)^2 / 12 too high relatively: 3.3 % at omega_T at 10 steps a period, where only 1 %
of the variance lies, 0.5 % averaged over the tension spectrum. For the paper's 460 m tow of
scenarios/examples/sea_state.toml (10 kn into Hs 4 m, Tp 10 s, its ship's RAOs) omega_T =
5.3 rad/s and dt <= 0.119 s: its own 0.1 s. (The displacement's band, 1.75 rad/s at 99 %,
would allow 0.36 s; the acceleration's, 11.6 rad/s, would demand 0.054 s.) A fixed ship in
the JONSWAP Hs 2 m, Tp 8 s sea of the first test meets the waves' own frequencies, all below
4.98 rad/s: 0.1 s resolves them with 12.6 steps.

Tests:
1. the energy balance of a dissipation-free cable heaved, pitched and rolled by an irregular
   sea: the change of its mechanical energy equals the work the ship does on it through the
   tow point, exactly up to Newmark's O(dt^3) per step terms (an identity, checked to the
   Newton tolerance), hence to O(dt^2) over the run, and small at the wave dt;
2. the paper tow at the wave dt: bounded over 600 s, and its tension statistics agree with
   dt / 4 by the amount the integrator's second-order error predicts.
"""

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from towopt import Newmark, build_system, load_scenario, parse_scenario, simulate, solve_steady
from towopt.compile import find_compiler
from towopt.towpath import scenario_tow_path

from .test_waves import rao_csv

STEPS_PER_PERIOD = 10
WAVE_DT = 0.1  # [s], both tests (module docstring)
EXAMPLE = Path(__file__).parents[1] / "scenarios" / "examples" / "sea_state.toml"

# --- 1. energy balance -------------------------------------------------------------------

RHO, G = 1025.0, 9.81
LENGTH, ELEMENTS, DIAMETER, MU, EA = 200.0, 10, 0.0411, 5.20, 2.625e7  # the paper's bare cable
L0 = LENGTH / ELEMENTS
MASS, ADDED_MASS, VOLUME = 1000.0, 300.0, 0.2  # point body [kg], [kg], [m^3]
BLEND = 1e-5  # the default slack_blend (docs/model.md §2.1)
WET = (MU - RHO * np.pi * DIAMETER**2 / 4) * G  # [N/m]
# consistent mass of all nodes 0..N (node 0 the tow point) plus the body at node N (§2.2, §3.6)
MASS_MATRIX = sum(
    np.pad(MU * L0 / 6 * np.array([[2.0, 1.0], [1.0, 2.0]]), ((e, ELEMENTS - 1 - e),) * 2)
    for e in range(ELEMENTS)
) + np.diag([0.0] * ELEMENTS + [MASS + ADDED_MASS])
NODE_WEIGHT = np.r_[0.0, np.full(ELEMENTS, WET * L0)] + np.r_[np.full(ELEMENTS, WET * L0), 0.0]
NODE_WEIGHT = NODE_WEIGHT / 2 + np.r_[np.zeros(ELEMENTS), (MASS - RHO * VOLUME) * G]


def heaved_cable(tmp_path):
    """A taut 200 m cable below a stationary ship with a point body: no drag, no structural
    damping, no added mass on the cable (its force M_a(t) A, with the normal projector of the
    element's direction t, is not conservative: 1/2 V^T M_a V changes by 1/2 V^T (dM_a/dt) V
    besides the work, nonzero when an element turns while its nodes move along it), a
    constant added mass on the body (conservative). Buoyancy only lightens the weight. The
    ship heaves, pitches and rolls (1 m/m, 1 deg/m lagging 90 deg, 1 deg/m lagging 30 deg)
    about an origin 40 m forward of and 6 m below the tow point in a JONSWAP bow-quartering
    sea: the tow point moves in all three directions."""
    section = {
        "length": LENGTH,
        "elements": ELEMENTS,
        "diameter": DIAMETER,
        "mass_per_length": MU,
        "axial_stiffness": EA,
        "added_mass_coefficient": 0.0,
        "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0},
    }
    raos = rao_csv(
        tmp_path / "raos.csv",
        periods=(1, 2, 5, 10, 20, 40),  # the whole wave band inside the table
        heave=(1.0, 0.0),
        pitch=(1.0, 90.0),
        roll=(1.0, 30.0),
    )
    waves = {"spectrum": "jonswap", "hs": 2.0, "tp": 8.0, "gamma": 3.3}
    data = {
        "name": "cable heaved by an irregular sea, no dissipation",
        "environment": {
            "water_density": RHO,
            "gravity": G,
            "waves": {**waves, "direction_deg": 150.0, "seed": 3},
        },
        "cable": {"sections": [section]},
        "body": {
            "type": "point",
            "mass": MASS,
            "volume": VOLUME,
            "drag_area": 0.0,
            "added_mass": ADDED_MASS,
        },
        "tow": {"type": "fixed", "position": [0.0, 0.0, 0.0]},
        "ship": {"raos": raos, "tow_point": [-40.0, 0.0, 6.0], "ramp_time": 20.0},
    }
    return parse_scenario(data, "heaved.toml", str(tmp_path))


def energy_terms(system, path, dt, duration=120.0):
    """The run and, per sample, its mechanical energy E, the per-step trapezoidal work W_n
    of the ship on the cable, and the four O(dt^3) per-step terms of the discrete balance."""
    res = simulate(
        system,
        path,
        duration=duration,
        dt=dt,
        output_every=1,
        integrator=Newmark(),
        backend="vm",
    )
    n = len(res.time)
    x, v0, force = res.nodes, res.tow_point_velocity, res.tow_point_force
    a0 = np.array(path.function.map(n)(res.time.reshape(1, -1))[2]).T
    v = np.concatenate([v0[:, None], res.v.reshape(n, ELEMENTS, 3)], axis=1)
    a = np.concatenate([a0[:, None], res.a.reshape(n, ELEMENTS, 3)], axis=1)
    d = np.diff(x, axis=1)
    length = np.linalg.norm(d, axis=2)
    strain = length / L0 - 1
    assert np.min(strain) > BLEND  # taut throughout: Hooke's branch of the law (§2.1)
    potential = EA * L0 * (strain**2 / 2 + BLEND**2 / 6).sum(axis=1) - x[:, :, 2] @ NODE_WEIGHT
    pull = (EA * strain / length)[..., None] * d
    grad = np.zeros_like(x)  # gradient of the potential, all nodes
    grad[:, :-1] -= pull
    grad[:, 1:] += pull
    grad[:, :, 2] -= NODE_WEIGHT
    momentum = np.einsum("ij,tja->tia", MASS_MATRIX, v)
    energy = 0.5 * np.einsum("tia,tia->t", v, momentum) + potential
    power = -np.einsum("ta,ta->t", force, v0)  # the ship's on the cable
    work = dt * (power[1:] + power[:-1]) / 2
    # The free nodes follow the trapezoidal rule exactly, dq = dt/2 (v + v'), dv = dt/2 (a + a');
    # the tow point follows its path: e_x, e_v are its misfits to that rule, O(dt^3). With
    # M a + grad = (-F, residual of the free nodes) at every sample (F = the cable's pull on
    # the tow point, §8.3), the kinetic energy 1/2 v.Mv changes by 1/2 (v + v').M dv and so
    # dE - W_n = dt/4 dF.dv0 + 1/2 e_x.(grad_0 + grad_0') + 1/2 e_v.(Mv_0 + Mv_0')
    #            + [dU - 1/2 dX.(grad + grad')] + 1/2 dq.(r + r'),
    # the last a Newton residual r, the one before the trapezoidal error of the potential.
    dx, dv0 = np.diff(x, axis=0), np.diff(v0, axis=0)
    e_x = np.diff(res.tow_point, axis=0) - dt / 2 * (v0[1:] + v0[:-1])
    e_v = dv0 - dt / 2 * (a0[1:] + a0[:-1])
    terms = {
        "force rate": dt / 4 * np.einsum("ta,ta->t", np.diff(force, axis=0), dv0),
        "path position": 0.5 * np.einsum("ta,ta->t", e_x, grad[1:, 0] + grad[:-1, 0]),
        "path velocity": 0.5 * np.einsum("ta,ta->t", e_v, momentum[1:, 0] + momentum[:-1, 0]),
        "potential": np.diff(potential) - 0.5 * np.einsum("tia,tia->t", dx, grad[1:] + grad[:-1]),
    }
    residual = np.einsum("ij,tja->tia", MASS_MATRIX, a) + grad
    return res, energy, work, terms, residual, np.abs(dx[:, 1:]).sum(axis=(1, 2))


def test_tow_point_work_balances_the_energy_of_a_cable_moved_by_an_irregular_sea(tmp_path):
    """E = 1/2 V^T M V + strain + gravity over all nodes (node 0 the tow point, M the consistent
    mass plus the body's), computed here from the states; the observed `energy` (§8.3,
    `System.observe`) is the strain energy alone, checked against it. W(t) = int -F_tow . v_tow
    dt by the trapezoidal rule on every step.

    Balance: B(t) = E(t) - E(0) - W(t) is the sum of the per-step O(dt^3) terms of
    `energy_terms` (exactly, to the Newton tolerance), so O(dt^2): the fitted order between dt
    = 0.1, 0.05, 0.025 s within the suite's 0.2 of 2. Bound at the wave dt: the largest term
    is the path's misfit, e_x = -dt^3/12 x0''' + ..., against grad_0 ~ -F ~ the static pull F_s:
    summed, (dt^2 / 12) F_s . (x0''(t) - x0''(0)), while the work is W ~ -F_s . x0(t) (x0(0) =
    0 before the build-up). A motion band-limited to omega_top has |x0''| <= omega_top^2
    max|x0| (Bernstein's inequality), so |B| <= (omega_top dt)^2 / 12 max|W|: the trapezoidal
    rule's relative error at the top of the band, 2.1 % of the energy exchanged at 0.1 s
    (omega_top = 4.98 rad/s, the top component). Measured: 0.26 %, of which the force-rate term
    (dt^2/4) int F' . a0, left out of the estimate, is 40 %.
    """
    system = build_system(heaved_cable(tmp_path))
    path = scenario_tow_path(system.scenario)
    omega_top = float(np.max(path.ship_motion.components.omega))  # fixed ship: no encounter
    assert 2 * np.pi / (omega_top * WAVE_DT) >= STEPS_PER_PERIOD

    errors = {}
    for dt in (WAVE_DT, WAVE_DT / 2, WAVE_DT / 4):
        res, energy, work, terms, residual, travel = energy_terms(system, path, dt)
        assert res.complete and res.attrs["halvings"] == 0
        # the model's equations are the ones written here, and F_tow is its node-0 row
        tolerance = res.attrs["max_step_residual"]
        slack = tolerance + 64 * np.finfo(float).eps * np.max(np.abs(res.tow_point_force))
        assert np.max(np.abs(residual[:, 1:])) <= slack
        np.testing.assert_allclose(-res.tow_point_force, residual[:, 0], rtol=0, atol=slack)
        # the discrete balance, step by step, to the Newton residual's work (and the round-off
        # of E, ~2e6 J of gravity potential)
        defect = np.diff(energy) - work - sum(terms.values())
        rounding = 64 * np.finfo(float).eps * np.max(np.abs(energy))
        assert np.all(np.abs(defect) <= tolerance * travel + rounding), np.max(np.abs(defect))
        balance = energy - energy[0] - np.concatenate([[0.0], np.cumsum(work)])
        errors[dt] = np.max(np.abs(balance))
        if dt == WAVE_DT:
            exchanged = np.max(np.abs(np.cumsum(work)))
            assert exchanged > 1e4  # J: the ship lifts and drops ~1.8 t by ~1 m
            bound = (omega_top * dt) ** 2 / 12 * exchanged
            assert errors[dt] <= bound, (errors[dt], bound, exchanged)
            # the observed `energy` is the strain energy, sum L0 W(eps) (§2.1), here at the end
            tow = np.concatenate(path.state(res.time[-1]))
            obs = system.observe(
                q=res.q[-1], v=res.v[-1], a=res.a[-1], tow=tow, p=system.parameters
            )
            strain = np.linalg.norm(np.diff(res.nodes[-1], axis=0), axis=1) / L0 - 1
            strain_energy = EA * L0 * np.sum(strain**2 / 2 + BLEND**2 / 6)
            assert float(obs["energy"]) == pytest.approx(strain_energy, rel=1e-10)

    dts = sorted(errors, reverse=True)
    orders = [np.log2(errors[a] / errors[b]) for a, b in zip(dts, dts[1:], strict=False)]
    assert all(abs(order - 2) < 0.2 for order in orders), (errors, orders)


# --- 2. the paper tow at the wave dt -------------------------------------------------------


def tension_transfer(system):
    """H(omega, dt) [N/m, 3]: the tow-point tension's answer to a unit harmonic tow-point
    displacement along X, Y, Z about the steady tow, linearized as in `linear.
    frequency_response` (docs/model.md §10.2), as average-acceleration Newmark computes it:
    the tow point follows its path exactly, at omega, while the cable and body answer as if at
    (2 / dt) tan(omega dt / 2) (q, v, a of a harmonic satisfying the trapezoidal rule; dt = 0:
    the exact response). Returns it with the steady state."""
    steady = solve_steady(system)
    n = system.nq
    q, v, a = (ca.MX.sym(s, n) for s in "qva")
    tow = ca.MX.sym("tow", 9)
    residual = system.residual(q, v, a, tow, system.parameters)
    obs = system.observe(q=q, v=v, a=a, tow=tow, p=system.parameters)
    tension = ca.norm_2(obs["tow_point_force"])
    parts = ca.Function(
        "parts",
        [q, v, a, tow],
        [ca.jacobian(e, x) for e in (residual, tension) for x in (q, v, a, tow)],
    )
    tow_s = np.concatenate([steady.tow_point, steady.velocity, np.zeros(3)])
    v_s = system.translation_velocity(steady.velocity)
    Rq, Rv, Ra, Rt, Tq, Tv, Ta, Tt = (np.array(m) for m in parts(steady.q, v_s, np.zeros(n), tow_s))

    def H(omega, dt=0.0):
        w = 2 / dt * np.tan(omega * dt / 2) if dt else omega
        exact = (1.0, 1j * omega, -(omega**2))
        free = (1.0, 1j * w, -(w**2))
        forcing = sum(s * Rt[:, 3 * i : 3 * i + 3] for i, s in enumerate(exact))
        Q = -np.linalg.solve(free[0] * Rq + free[1] * Rv + free[2] * Ra, forcing)
        direct = sum(s * Tt[:, 3 * i : 3 * i + 3] for i, s in enumerate(exact))
        return ((free[0] * Tq + free[1] * Tv + free[2] * Ta) @ Q + direct)[0]

    return H, steady


def test_the_paper_tow_in_waves_is_bounded_and_converged_at_the_wave_dt():
    """sea_state.toml (the paper's 460 m system, 10 kn into Hs 4 m, Tp 10 s) with Newmark.

    dt: the linear tension spectrum, var_i = |H(omega_e,i) . D_i|^2 / 2 over the wave
    components at their encounter frequencies, holds 99 % of its variance below omega_T; the
    wave dt must resolve that period with STEPS_PER_PERIOD steps (module docstring).

    Bounded: 600 s at the wave dt complete with no step retried or halved, taut throughout
    (least element tension above 20 % of the mean), the tension's standard deviation in the
    last 200 s that after the build-up within a factor 4/3 (an unstable step grows without
    bound; the std of a 200 s window of this stationary record scatters by its sampling error,
    sqrt(2 pi int S^2 / T) / (2 m0) = 5.6 % from the linear spectrum, so the ratio of two by
    ~8 %: 4/3 is 3.5 of those), and no excursion beyond 6 standard deviations.

    Converged: the tension's standard deviation over [40, 240] s against dt / 4 on the same
    samples (the same sea: the difference is the integrator's error alone). Newmark's error is
    its frequency error (omega dt)^2 / 12 at each encounter frequency times the sensitivity of
    the tension to frequency there: exactly what `tension_transfer` computes, so the linear
    prediction of sigma(dt) / sigma(dt / 4) - 1 (0.94 %) is the tolerance's centre. It leaves
    out the nonlinearity (drag, geometry, slack blend), whose relative size nu is the gap
    between the simulated and the linear sigma itself (3.3 %): the measured change (0.91 %)
    must match the prediction within MARGIN nu of it, MARGIN = 3 (+-0.09 %). It is also below
    the a priori estimate of the module docstring, (omega_T dt)^2 / 12 = 2.3 %.

    Newmark, not the example's generalized-alpha: that scheme solves at t0 + (1 - alpha_f) dt
    with the path's exact tow point but the alpha-average of the step's end coordinates
    (§7.1), which misplaces the cable against the tow point by alpha_f (1 - alpha_f) dt^2 / 2
    times its acceleration; through the top element's stiffness EA / L0 this puts ~10 % on the
    tension's standard deviation here at 0.1 s (the same linear analysis: 10.4 %; simulated
    10.5 %), which a 10-steps-per-period rule does not see.
    """
    margin, start, window = 3.0, 40.0, 200.0  # [-], [s] after the 30 s build-up, [s]
    system = build_system(load_scenario(EXAMPLE))
    path = scenario_tow_path(system.scenario)
    H, steady = tension_transfer(system)
    omega, displacement = path.ship_motion.harmonics(steady.velocity)

    def variances(dt=0.0):
        """Each component's share of the linear tension variance [N^2], |H . D|^2 / 2."""
        pairs = zip(omega, displacement, strict=True)
        return np.array([abs(H(w, dt) @ d) ** 2 / 2 for w, d in pairs])

    var = variances()
    order = np.argsort(omega)
    omega_t = omega[order][np.searchsorted(np.cumsum(var[order]) / var.sum(), 0.99)]
    assert WAVE_DT <= 2 * np.pi / (STEPS_PER_PERIOD * omega_t), omega_t
    predicted = np.sqrt(variances(WAVE_DT).sum() / variances(WAVE_DT / 4).sum()) - 1
    a_priori = (omega_t * WAVE_DT) ** 2 / 12

    backend = "compiled" if find_compiler() else "vm"
    runs = {}
    for dt, duration in ((WAVE_DT, 600.0), (WAVE_DT / 4, start + window)):
        runs[dt] = simulate(
            system,
            path,
            duration=duration,
            dt=dt,
            output_every=1,  # one compiled chunk serves both runs
            integrator=Newmark(),
            backend=backend,
        )
        assert runs[dt].complete
        assert runs[dt].attrs["replayed_chunks"] == 0 and runs[dt].attrs["halvings"] == 0
        assert np.min(runs[dt].element_tension) > 0.2 * np.mean(runs[dt].element_tension)

    coarse, fine = runs[WAVE_DT], runs[WAVE_DT / 4]
    t, tension = coarse.time, coarse.tension_tow_point
    np.testing.assert_allclose(fine.time[::4], t[: len(fine.time[::4])], atol=1e-9)
    after = (t >= start) & (t <= start + window)
    late = t >= t[-1] - window
    spread, spread_late = np.std(tension[after]), np.std(tension[late])
    assert 0.75 < spread_late / spread < 1.33, (spread, spread_late)
    assert np.max(np.abs(tension[t >= start] - np.mean(tension[after]))) < 6 * spread

    reference = np.std(fine.tension_tow_point[::4][after[: len(fine.time[::4])]])
    measured = spread / reference - 1
    nu = abs(reference / np.sqrt(var.sum()) - 1)
    assert abs(measured - predicted) <= margin * nu * abs(predicted), (measured, predicted, nu)
    assert abs(measured) <= a_priori, (measured, a_priori)
