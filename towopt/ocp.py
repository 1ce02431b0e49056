"""Ship-manoeuvre optimal control on the full cable-body dynamics, solved with IPOPT.

Transcription: Newmark-consistent (average acceleration, the integrator the simulator uses)
on N intervals of length h = T/N, T free or fixed. Unknowns at every node k: the
generalized coordinates q_k, rates v_k, accelerations a_k, the ship's position X_k, Y_k and
heading psi_k, and the controls: ship speed U_k [m/s] and heading rate r_k [rad/s]. Equality
constraints: the equations of motion R(q_k, v_k, a_k, tow_k) = 0 at every node, the Newmark
relations between nodes, and the ship's kinematics (trapezoidal); the tow point moves at
U (cos psi, sin psi, 0) and accelerates at U r (-sin psi, cos psi, 0) + dU/dt (cos psi,
sin psi, 0), dU/dt by differences of U. Bounds on U and r, rate limits on both, and the
problem's own constraints (body depth band, final heading, final depth). Exact derivatives
and Hessian from CasADi; warm start from a simulation of a feasible manoeuvre.
"""

import math
import time
from dataclasses import dataclass, field
from typing import Annotated, Literal

import casadi as ca
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .frames import KNOT
from .integrators import Newmark
from .simulate import PITCH_LIMIT, Simulator
from .steady import solve_steady
from .system import System
from .towpath import Leg, legs_path, sampled_path


@dataclass(frozen=True)
class ShipLimits:
    speed_min: float = 2.0 * KNOT  # [m/s]
    speed_max: float = 15.0 * KNOT  # [m/s]
    turn_rate_max: float = math.radians(1.0)  # [rad/s]
    acceleration_max: float = 0.05  # |dU/dt| [m/s^2]
    turn_acceleration_max: float = math.radians(0.05)  # |dr/dt| [rad/s^2]


@dataclass
class Problem:
    """What to optimize. kind "uturn": the fastest heading change of `heading_change` [rad]
    with the body depth within +- depth_band [m] of its initial value; kind "depth": the
    fastest change of the body depth by `depth_change` [m] by speed alone (r = 0)."""

    kind: str = "uturn"
    heading_change: float = math.pi
    depth_band: float = 5.0
    depth_change: float = 20.0
    intervals: int = 100
    limits: ShipLimits = field(default_factory=ShipLimits)
    # kind "replay": no freedom; the controls (speed, turn rate at the N+1 nodes) and the
    # duration are given: the transcription must then reproduce a simulation
    controls: np.ndarray | None = None  # [N+1, 2]
    duration: float | None = None  # [s] (replay, winch)
    # kind "winch": the top section's length is a state, its payout rate the control; follow
    # the seabed at `altitude` [m] above it, never closer than `clearance` [m], for
    # `duration` s at fixed speed (or with the speed free too, `optimize_speed`)
    seabed_depth: float = 350.0  # [m] far from the hills
    hills: tuple[tuple[float, float, float], ...] = ((1500.0, 80.0, 300.0),)  # x [m], height, width
    altitude: float = 30.0  # [m]
    clearance: float = 15.0  # [m]
    payout_max: float = 1.0  # [m/s]
    length_bounds: tuple[float, float] = (50.0, 1000.0)  # [m], top section
    optimize_speed: bool = False
    # kind "corridor": the fastest U-turn whose body track stays inside a corridor: the body
    # may not pass beyond X = corridor_x [m] (the end of the survey area; the ship starts at
    # X = 0 heading +X), and keeps the depth band
    corridor_x: float = 1000.0

    def seabed(self, x):
        """Seabed depth [m] under global X = x [m] (numbers or symbols)."""
        z = self.seabed_depth
        for xc, height, width in self.hills:
            z = (
                z - height * np.exp(-(((x - xc) / width) ** 2))
                if isinstance(x, float)
                else (z - height * ca.exp(-(((x - xc) / width) ** 2)))
            )
        return z


@dataclass
class OCPResult:
    time: np.ndarray  # [N+1] s
    q: np.ndarray  # [N+1, nq]
    v: np.ndarray
    a: np.ndarray
    ship: np.ndarray  # [N+1, 3] X, Y [m], heading [rad]
    speed: np.ndarray  # [N+1] m/s
    turn_rate: np.ndarray  # [N+1] rad/s
    tow_acceleration: np.ndarray  # [N+1, 2] m/s^2, horizontal
    cable_length: np.ndarray  # [N+1] m, the top section (constant unless winch)
    payout_rate: np.ndarray  # [N+1] m/s
    body_depth: np.ndarray  # [N+1] m
    final_time: float
    status: str
    iterations: int
    wall_time: float
    n_variables: int
    n_constraints: int
    success: bool


class ProblemFile(BaseModel):
    """An optimal control problem file (TOML): the scenario, the problem and the limits."""

    model_config = ConfigDict(extra="forbid", strict=True)
    scenario: str  # relative to the problem file
    kind: Literal["uturn", "corridor", "depth", "winch"] = "uturn"
    intervals: Annotated[int, Field(ge=2, le=2000)] = 100
    heading_change_deg: Annotated[float, Field(gt=0, le=720)] = 180.0
    depth_band: Annotated[float, Field(gt=0)] = 2.0  # [m]
    depth_change: float = 20.0  # [m], + deeper
    speed_min_knots: Annotated[float, Field(gt=0)] = 2.0
    speed_max_knots: Annotated[float, Field(gt=0)] = 15.0
    turn_rate_max_deg_s: Annotated[float, Field(gt=0)] = 1.0
    acceleration_max: Annotated[float, Field(gt=0)] = 0.05  # [m/s^2]
    turn_acceleration_max_deg_s2: Annotated[float, Field(gt=0)] = 0.05
    # winch (terrain following); hills: [x (m), height (m), width (m)] Gaussian bumps
    duration: Annotated[float, Field(gt=0)] = 600.0  # [s]
    seabed_depth: Annotated[float, Field(gt=0)] = 350.0  # [m]
    hills: list[Annotated[list[float], Field(min_length=3, max_length=3)]] = [[1500.0, 80.0, 300.0]]
    altitude: Annotated[float, Field(gt=0)] = 30.0  # [m] target height above the seabed
    clearance: Annotated[float, Field(gt=0)] = 15.0  # [m] minimum
    payout_max: Annotated[float, Field(gt=0)] = 1.0  # [m/s]
    length_min: Annotated[float, Field(gt=0)] = 50.0  # [m], top section
    length_max: Annotated[float, Field(gt=0)] = 1000.0
    optimize_speed: bool = False
    corridor_x: float = 1000.0  # [m] (corridor): the body X stays below this


def load_problem(path) -> tuple[ProblemFile, Problem]:
    """Read a problem file; ScenarioError names the field on bad input."""
    from .scenario import read_toml, validated

    spec = validated(ProblemFile, read_toml(path, "scenario and kind"), str(path))
    limits = ShipLimits(
        spec.speed_min_knots * KNOT,
        spec.speed_max_knots * KNOT,
        math.radians(spec.turn_rate_max_deg_s),
        spec.acceleration_max,
        math.radians(spec.turn_acceleration_max_deg_s2),
    )
    problem = Problem(
        spec.kind,
        math.radians(spec.heading_change_deg),
        spec.depth_band,
        spec.depth_change,
        spec.intervals,
        limits,
        duration=spec.duration,
        seabed_depth=spec.seabed_depth,
        hills=tuple(tuple(h) for h in spec.hills),
        altitude=spec.altitude,
        clearance=spec.clearance,
        payout_max=spec.payout_max,
        length_bounds=(spec.length_min, spec.length_max),
        optimize_speed=spec.optimize_speed,
        corridor_x=spec.corridor_x,
    )
    return spec, problem


def _body_depth_index(system: System) -> int:
    lay = system.layout
    return lay.body_slice.start + 2 if lay.is_rigid else 3 * lay.n_free_nodes - 1


def optimize(
    system: System,
    problem: Problem,
    p: np.ndarray | None = None,
    print_level: int = 0,
    max_iter: int = 300,
) -> OCPResult:
    """Solve the problem from the steady straight tow at the scenario's initial speed."""
    p = system.parameters if p is None else np.asarray(p, float)
    N, n, lim = problem.intervals, system.nq, problem.limits
    U0 = float(np.linalg.norm(system.scenario.initial_tow_velocity))
    steady = solve_steady(system, [U0, 0.0, 0.0], p=p, raise_on_failure=True)
    iz = _body_depth_index(system)
    z0 = steady.q[iz]

    # --- warm start: simulate a feasible manoeuvre on the same grid ----------------------
    guess_T, ship_guess, U_guess, r_guess, accel_guess, sim = _warm_start(
        system, problem, steady, U0, p
    )

    # --- NLP ---------------------------------------------------------------------------
    T = ca.MX.sym("T")
    Q, V, A = (ca.MX.sym(s, n, N + 1) for s in "QVA")
    S = ca.MX.sym("ship", 3, N + 1)  # X, Y, psi
    C = ca.MX.sym("controls", 2, N + 1)  # U, r
    W = ca.MX.sym("tow_acceleration", 2, N + 1)  # horizontal, Newmark-consistent
    Lw = ca.MX.sym("winch", 2, N + 1)  # top-section length [m], payout rate [m/s]
    h = T / N
    U, r, psi = C[0, :], C[1, :], S[2, :]
    c, s = ca.cos(psi), ca.sin(psi)
    zero = ca.MX.zeros(1, N + 1)
    tow = ca.vertcat(S[0, :], S[1, :], zero, U * c, U * s, zero, W[0, :], W[1, :], zero)
    F = system.residual_sx.map(N + 1)
    i_len = system.parameter_index("cable.sections.0.length")
    P = ca.vertcat(
        ca.repmat(ca.DM(p[:i_len]), 1, N + 1), Lw[0, :], ca.repmat(ca.DM(p[i_len + 1 :]), 1, N + 1)
    )
    R = F(Q, V, A, tow, P)
    g = [ca.vec(R[:, 1:])]  # node 0 is the steady state, consistent by construction
    g.append(ca.vec(Q[:, 1:] - Q[:, :-1] - h * V[:, :-1] - h**2 / 4 * (A[:, :-1] + A[:, 1:])))
    g.append(ca.vec(V[:, 1:] - V[:, :-1] - h / 2 * (A[:, :-1] + A[:, 1:])))
    g.append(ca.vec(S[0, 1:] - S[0, :-1] - h / 2 * (U[:-1] * c[:-1] + U[1:] * c[1:])))
    g.append(ca.vec(S[1, 1:] - S[1, :-1] - h / 2 * (U[:-1] * s[:-1] + U[1:] * s[1:])))
    g.append(ca.vec(S[2, 1:] - S[2, :-1] - h / 2 * (r[:-1] + r[1:])))
    for vel, acc in ((U * c, W[0, :]), (U * s, W[1, :])):  # tow point: Newmark, like the cable
        g.append(ca.vec(vel[1:] - vel[:-1] - h / 2 * (acc[:-1] + acc[1:])))
    g.append(ca.vec(Lw[0, 1:] - Lw[0, :-1] - h / 2 * (Lw[1, :-1] + Lw[1, 1:])))
    lbg = [0.0] * sum(e.numel() for e in g)
    ubg = list(lbg)
    rate = [ca.vec(C[0, 1:] - C[0, :-1]) / h, ca.vec(C[1, 1:] - C[1, :-1]) / h]
    g += rate
    lbg += [-lim.acceleration_max] * N + [-lim.turn_acceleration_max] * N
    ubg += [lim.acceleration_max] * N + [lim.turn_acceleration_max] * N
    depth = Q[iz, :]
    objective = T
    if problem.kind == "winch":
        seabed = problem.seabed(Q[iz - 2, :])  # under the body
        miss = depth - (seabed - problem.altitude)
        objective = h * ca.sumsqr(miss) + 10.0 * h * ca.sumsqr(Lw[1, :])
        g += [ca.vec(seabed - depth)]
        lbg += [problem.clearance] * (N + 1)
        ubg += [np.inf] * (N + 1)
    elif problem.kind in ("uturn", "corridor"):
        g += [ca.vec(depth - z0), S[2, -1] - problem.heading_change]
        lbg += [-problem.depth_band] * (N + 1) + [0.0]
        ubg += [problem.depth_band] * (N + 1) + [0.0]
        if problem.kind == "corridor":
            g += [ca.vec(Q[iz - 2, :])]  # body X
            lbg += [-np.inf] * (N + 1)
            ubg += [problem.corridor_x] * (N + 1)
    elif problem.kind == "depth":
        g += [depth[-1] - z0 - problem.depth_change]
        lbg += [0.0]
        ubg += [0.0]
    elif problem.kind != "replay":
        raise ValueError(
            f"problem kind must be uturn, depth, winch or replay, not {problem.kind!r}"
        )
    x = ca.vertcat(T, ca.vec(Q), ca.vec(V), ca.vec(A), ca.vec(S), ca.vec(C), ca.vec(W), ca.vec(Lw))
    nx = x.numel()
    lbx, ubx = np.full(nx, -np.inf), np.full(nx, np.inf)

    def fix(block_start, values):  # the first column (node 0) of a block
        lbx[block_start : block_start + len(values)] = values
        ubx[block_start : block_start + len(values)] = values

    sizes = {"T": 1, "Q": n, "V": n, "A": n, "S": 3, "C": 2, "W": 2, "L": 2}  # rows per node
    starts = np.cumsum([0] + [1] + [r * (N + 1) for r in list(sizes.values())[1:]])
    offs = dict(zip(sizes, starts[:-1].tolist(), strict=True))  # where each block starts in x
    lbx[0], ubx[0] = 10.0, 20000.0
    fix(offs["Q"], steady.q)
    if system.layout.is_rigid:  # keep the Euler-angle body away from its singularity
        for row, limit in ((n - 3, PITCH_LIMIT), (n - 2, PITCH_LIMIT)):  # roll, pitch
            idx = offs["Q"] + n * np.arange(1, N + 1) + row
            lbx[idx], ubx[idx] = -limit, limit
    fix(offs["V"], system.translation_velocity([U0, 0, 0]))
    fix(offs["A"], np.zeros(n))
    fix(offs["S"], [0.0, 0.0, 0.0])
    fix(offs["W"], [0.0, 0.0])
    c0 = offs["C"]
    lbx[c0 : c0 + 2 * (N + 1) : 2] = lim.speed_min
    ubx[c0 : c0 + 2 * (N + 1) : 2] = lim.speed_max
    lbx[c0 + 1 : c0 + 2 * (N + 1) : 2] = -lim.turn_rate_max
    ubx[c0 + 1 : c0 + 2 * (N + 1) : 2] = lim.turn_rate_max
    lbx[c0], ubx[c0] = U0, U0  # the run starts at the steady tow
    lbx[c0 + 1], ubx[c0 + 1] = 0.0, 0.0
    if problem.kind == "depth":  # by speed alone
        lbx[c0 + 1 : c0 + 2 * (N + 1) : 2] = 0.0
        ubx[c0 + 1 : c0 + 2 * (N + 1) : 2] = 0.0
    if problem.kind == "replay":
        lbx[0] = ubx[0] = problem.duration
        lbx[c0 : c0 + 2 * (N + 1)] = ubx[c0 : c0 + 2 * (N + 1)] = np.ravel(problem.controls)
    w0, length0 = offs["L"], p[i_len]
    if problem.kind == "winch":
        lbx[0] = ubx[0] = problem.duration
        lbx[c0 + 1 : c0 + 2 * (N + 1) : 2] = ubx[c0 + 1 : c0 + 2 * (N + 1) : 2] = 0.0
        if not problem.optimize_speed:
            lbx[c0 : c0 + 2 * (N + 1) : 2] = ubx[c0 : c0 + 2 * (N + 1) : 2] = U0
        lbx[w0 : w0 + 2 * (N + 1) : 2], ubx[w0 : w0 + 2 * (N + 1) : 2] = problem.length_bounds
        lbx[w0 + 1 : w0 + 2 * (N + 1) : 2] = -problem.payout_max
        ubx[w0 + 1 : w0 + 2 * (N + 1) : 2] = problem.payout_max
    else:
        lbx[w0 : w0 + 2 * (N + 1) : 2] = ubx[w0 : w0 + 2 * (N + 1) : 2] = length0
        lbx[w0 + 1 : w0 + 2 * (N + 1) : 2] = ubx[w0 + 1 : w0 + 2 * (N + 1) : 2] = 0.0
    lbx[w0], ubx[w0] = length0, length0  # the run starts at the steady tow
    lbx[w0 + 1], ubx[w0 + 1] = 0.0, 0.0
    winch0 = np.column_stack([np.full(N + 1, length0), np.zeros(N + 1)]).ravel()
    x0 = np.concatenate(
        [
            [guess_T],
            sim.q.T.ravel(order="F"),
            sim.v.T.ravel(order="F"),
            sim.a.T.ravel(order="F"),
            ship_guess.T.ravel(order="F"),
            np.vstack([U_guess, r_guess]).ravel(order="F"),
            accel_guess.T.ravel(order="F"),
            winch0,
        ]
    )
    options = {
        "ipopt.print_level": print_level,
        "print_time": False,
        "ipopt.mumps_permuting_scaling": 0,
        "ipopt.mumps_scaling": 0,
        "ipopt.max_iter": max_iter,
        "ipopt.tol": 1e-8,
    }
    solver = ca.nlpsol("ship_ocp", "ipopt", {"x": x, "f": objective, "g": ca.vertcat(*g)}, options)
    t0 = time.perf_counter()
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=np.array(lbg), ubg=np.array(ubg))
    wall = time.perf_counter() - t0
    stats = solver.stats()
    xs = np.array(sol["x"]).ravel()

    def block(name, rows):
        start = offs[name]
        return xs[start : start + rows * (N + 1)].reshape(N + 1, rows)

    Tf = float(xs[0])
    q = block("Q", n)
    controls = block("C", 2)
    return OCPResult(
        time=np.linspace(0.0, Tf, N + 1),
        q=q,
        v=block("V", n),
        a=block("A", n),
        ship=block("S", 3),
        speed=controls[:, 0],
        turn_rate=controls[:, 1],
        tow_acceleration=block("W", 2),
        cable_length=block("L", 2)[:, 0],
        payout_rate=block("L", 2)[:, 1],
        body_depth=q[:, iz],
        final_time=Tf,
        status=str(stats.get("return_status")),
        iterations=int(stats.get("iter_count", 0)),
        wall_time=wall,
        n_variables=nx,
        n_constraints=len(lbg),
        success=bool(stats.get("success")),
    )


def _warm_start(system, problem, steady, U0, p):
    """A simulation of a feasible manoeuvre on the transcription's grid: a gentle turn at
    the initial speed (uturn), or a speed change (depth)."""
    N, lim = problem.intervals, problem.limits
    if problem.kind == "replay":
        T = problem.duration
        path = _controls_path(problem.controls, T)
    elif problem.kind == "winch":  # straight on at constant length
        T = problem.duration
        path = legs_path([Leg(1e6)], U0, 0.0, 30.0)
    elif problem.kind in ("uturn", "corridor"):
        rate = 0.5 * lim.turn_rate_max
        T = problem.heading_change / rate + 60.0
        radius = U0 / rate
        path = legs_path(
            [Leg(U0 * 30.0), Leg(radius * problem.heading_change, radius, 1)], U0, 0.0, 30.0
        )
    else:
        target = lim.speed_min if problem.depth_change > 0 else lim.speed_max
        T = abs(target - U0) / (0.5 * lim.acceleration_max) + 120.0
        path = legs_path(
            [Leg(1e6)],
            U0,
            0.0,
            abs(target - U0) / (0.5 * lim.acceleration_max),
            speed_changes=((0.0, target),),
        )
    sim = Simulator(system, path, Newmark(), 1, p=p)
    initial = (steady.q, system.translation_velocity([U0, 0, 0]), np.zeros(system.nq))
    run = sim.run(T, T / N, initial=initial)
    states = np.array([np.concatenate(path.state(t)) for t in run.time])
    heading = np.unwrap(np.arctan2(states[:, 4], states[:, 3]))
    speed = np.linalg.norm(states[:, 3:5], axis=1)
    turn = np.gradient(heading, run.time)
    ship = np.column_stack([states[:, 0], states[:, 1], heading])
    return T, ship, speed, turn, states[:, 6:8], run


def _controls_path(controls, T):
    """The ship path of piecewise-linear speed and turn-rate controls on a uniform grid,
    integrated finely (for warm starts and replays)."""
    from .towpath import track_path

    n = len(controls) - 1
    fine = np.linspace(0.0, T, 20 * n + 1)
    grid = np.linspace(0.0, T, n + 1)
    U, r = np.interp(fine, grid, controls[:, 0]), np.interp(fine, grid, controls[:, 1])
    dt = fine[1] - fine[0]
    psi = np.concatenate([[0.0], np.cumsum((r[1:] + r[:-1]) / 2 * dt)])
    X = np.concatenate(
        [[0.0], np.cumsum((U[1:] * np.cos(psi[1:]) + U[:-1] * np.cos(psi[:-1])) / 2 * dt)]
    )
    Y = np.concatenate(
        [[0.0], np.cumsum((U[1:] * np.sin(psi[1:]) + U[:-1] * np.sin(psi[:-1])) / 2 * dt)]
    )
    return track_path(np.column_stack([fine, X, Y, np.zeros_like(fine)]))


def tow_states(result: OCPResult) -> np.ndarray:
    """The optimizer's tow point state (x, v, a) [N+1, 9] at its nodes."""
    U, psi = result.speed, result.ship[:, 2]
    zero = np.zeros_like(U)
    return np.column_stack(
        [
            result.ship[:, 0],
            result.ship[:, 1],
            zero,
            U * np.cos(psi),
            U * np.sin(psi),
            zero,
            result.tow_acceleration,
            zero,
        ]
    )


def resimulate(system: System, result: OCPResult, p: np.ndarray | None = None):
    """Run the time integrator with the optimized tow point (its nodal states, interpolated
    linearly in between) from the same steady start, on the optimizer's grid; with the
    Newmark-consistent transcription the two agree to the solvers' tolerances."""
    path = sampled_path(result.time, tow_states(result))
    sim = Simulator(system, path, Newmark(), 1, p=p)
    initial = (result.q[0], result.v[0], result.a[0])
    schedule = None
    if np.ptp(result.cable_length) > 0:  # the winch: the top section's length in time
        i_len = system.parameter_index("cable.sections.0.length")

        def schedule(t):
            pt = sim.p.copy()
            pt[i_len] = np.interp(t, result.time, result.cable_length)
            return pt

    dt = result.final_time / (len(result.time) - 1)
    return sim.run(result.final_time, dt, initial=initial, schedule=schedule)
