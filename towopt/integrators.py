"""Implicit time integrators on R(q, v, a, tow(t), p) = 0 (docs/model.md §7), as CasADi Functions.

Generalized-alpha (Chung & Hulbert 1993) in the form
  q1 = q0 + dt v0 + dt^2 ((1/2 - beta) a0 + beta a1),  v1 = v0 + dt ((1 - gamma) a0 + gamma a1),
  R((1 - af) q1 + af q0, (1 - af) v1 + af v0, (1 - am) a1 + am a0, tow(t0 + (1 - af) dt)) = 0,
solved for a1 by Newton with the exact sparse Jacobian (M + gamma dt C + beta dt^2 K appears
by differentiation). Newmark is the case am = af = 0.
"""

from dataclasses import dataclass
from typing import TypeAlias

import casadi as ca
import numpy as np

from .frames import Symbolic
from .scenario import Simulation
from .system import System

STEP_TOLERANCE = 1e-9
"""A step's Newton converges when |R|_inf <= STEP_TOLERANCE x the system's force scale
(`System.force_scale`: its wet weight plus 1e-6 EA per section) [N]."""
ROUNDOFF = 32.0
"""The residual's round-off floor, in eps x (distance from the origin) x (stiffest EA / L0):
an element's length is the norm of a difference of positions of that size, good to ~2 eps x
|x|, so its tension to ~2 eps |x| EA / L0 and a node's sum of two to ~4 eps |x| EA / L0; 32
leaves a factor 8 over that for the rest of the sum. A run's Newton tolerance is never below
this floor at the farthest position the run reaches (`step_tolerance`)."""
NEGLIGIBLE_STEP = 1e-14
"""A step's Newton also stops when its update is below this (|da|_inf, m/s^2): round-off."""
NEWTON_ITERATIONS = 25
"""At most this many Newton iterations per step before the step counts as failed."""
ACCEPT = 100.0
"""Default acceptance: a step is accepted when its residual is within ACCEPT x the Newton
tolerance ([simulation] accept_factor). Newton also stops on a step below 1e-14 (round-off),
where double precision can leave the residual a little above the tolerance; every step
accepted above the tolerance is counted in the result (docs/model.md §7.3)."""


def step_tolerance(system: System, p: np.ndarray | None, extent: float) -> float:
    """A step's Newton tolerance [N] in a run whose positions stay within `extent` [m] of
    the origin: STEP_TOLERANCE x the force scale, or the residual's round-off floor there
    (ROUNDOFF) when that is larger (long runs of fine meshes, docs/model.md §7.3)."""
    floor = ROUNDOFF * np.finfo(float).eps * extent * system.element_stiffness(p)
    return max(STEP_TOLERANCE * system.force_scale(p), floor)


@dataclass(frozen=True)
class Newmark:
    """Newmark-beta; beta = 1/4, gamma = 1/2 is average acceleration (second order,
    unconditionally stable and non-dissipative for linear systems)."""

    beta: float = 0.25
    gamma: float = 0.5

    @property
    def coefficients(self) -> tuple[float, float, float, float]:
        """(alpha_m, alpha_f, beta, gamma)."""
        return 0.0, 0.0, self.beta, self.gamma


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Chung-Hulbert generalized-alpha with spectral radius rho_inf at infinite frequency
    (1: no dissipation; 0: asymptotic annihilation). Second order for any rho_inf."""

    rho_inf: float = 0.8

    @property
    def coefficients(self) -> tuple[float, float, float, float]:
        r = self.rho_inf
        am, af = (2 * r - 1) / (r + 1), r / (r + 1)
        return am, af, 0.25 * (1 - am + af) ** 2, 0.5 - am + af


Integrator: TypeAlias = Newmark | GeneralizedAlpha


def stiff_ratio(integrator: Integrator) -> float:
    """rho_inf of the integrator: each step multiplies an infinitely stiff mode's (q, v, a)
    by a matrix whose dominant eigenvalue is -rho_inf (1 for average acceleration, the
    generalized-alpha's own rho_inf, 0 where such modes are annihilated): the first weight
    of the compiled stepper's Newton predictor (docs/model.md §7.4). From the scalar
    a + omega^2 q = 0 as omega dt -> inf (dt = 1), where the step's residual leaves
    (1 - af) q1 + af q0 = 0."""
    _, af, beta, gamma = integrator.coefficients
    columns = []
    for q0, v0, a0 in np.eye(3):
        a1 = -((1 - af) * (q0 + v0 + (0.5 - beta) * a0) + af * q0) / ((1 - af) * beta)
        columns.append([*newmark_update(q0, v0, a0, a1, 1.0, beta, gamma), a1])
    eigenvalues = np.linalg.eigvals(np.array(columns).T)
    dominant = eigenvalues[np.argmax(np.abs(eigenvalues))]
    return float(np.clip(-dominant.real, 0.0, 1.0))


def integrator_from(settings: Simulation) -> Integrator:
    """The integrator a scenario's [simulation] table asks for."""
    if settings.integrator == "generalized-alpha":
        return GeneralizedAlpha(settings.rho_inf)
    return Newmark(settings.beta, settings.gamma)


def newmark_update(
    q0: Symbolic,
    v0: Symbolic,
    a0: Symbolic,
    a1: Symbolic,
    dt: Symbolic,
    beta: float,
    gamma: float,
) -> tuple[Symbolic, Symbolic]:
    """(q1, v1) from the Newmark relations, for symbols or numbers."""
    q1 = q0 + dt * v0 + dt**2 * ((0.5 - beta) * a0 + beta * a1)
    v1 = v0 + dt * ((1 - gamma) * a0 + gamma * a1)
    return q1, v1


def step_residual(
    system: System,
    tow_path: ca.Function | None,
    integrator: Integrator,
    sx: bool = True,
    parameter_path: ca.Function | None = None,
) -> ca.Function:
    """The equation one step solves: g(a1, params) = R at the step's collocation point, a
    function of the unknown end acceleration a1 (SX). params = [q0; v0; a0; t0; dt; p] with
    the tow point from `tow_path(t)`, or, with tow_path None, [q0; v0; a0; tow; dt; p] with
    the tow point state tow = (x, v, a) [9] given by the caller (with a parameter_path,
    [q0; v0; a0; tow; t0; dt; p]: the path needs the time). The tow point is averaged
    as the nodes are (docs/model.md §7.1): its position and velocity with alpha_f, its
    acceleration with alpha_m, between the step's ends (at the time t0 + (1 - alpha_f) dt
    instead, the cable would sit alpha_f (1 - alpha_f) dt^2 / 2 x the tow point's
    acceleration off its end, a spurious strain in the stiff top element).
    sx False keeps the MX map graph: slower in the VM, but compact C for large models.
    parameter_path: (t, p) -> p, parameters prescribed in time (a winch's length), averaged
    between the step's ends with alpha_f like the positions (at the end instead, the top
    section's rest length would lead its alpha-averaged nodes by alpha_f dl/dt dt, a
    spurious strain)."""
    am, af, beta, gamma = integrator.coefficients
    F, S = system.symbolic_residual(sx=sx)
    n, n_p = system.nq, system.parameters.size
    q0, v0, a0, a1 = (S.sym(s, n) for s in ("q0", "v0", "a0", "a1"))
    dt, p = S.sym("dt"), S.sym("p", n_p)
    t0 = S.sym("t0")
    if tow_path is None:
        tow = S.sym("tow", 9)
        when = tow if parameter_path is None else ca.vertcat(tow, t0)
    else:
        when = t0
        start, end = ca.vertcat(*tow_path(t0)), ca.vertcat(*tow_path(t0 + dt))
        weight = ca.DM([af] * 6 + [am] * 3)  # position, velocity: alpha_f; acceleration
        tow = (1 - weight) * end + weight * start
    p_step = p
    if parameter_path is not None:  # averaged with alpha_f, as the nodes' positions
        p_step = (1 - af) * parameter_path(t0 + dt, p) + af * parameter_path(t0, p)
    q1, v1 = newmark_update(q0, v0, a0, a1, dt, beta, gamma)
    R = F((1 - af) * q1 + af * q0, (1 - af) * v1 + af * v0, (1 - am) * a1 + am * a0, tow, p_step)
    return ca.Function("step_residual", [a1, ca.vertcat(q0, v0, a0, when, dt, p)], [R])


def newton_solver(
    g: ca.Function, tolerance: float, max_iter: int = NEWTON_ITERATIONS
) -> ca.Function:
    """Rootfinder on g (a1, params): CasADi's Newton with a sparse LU (csparse) and its line
    search, in CasADi's virtual machine (compiled runs use towopt.stepper instead)."""
    options: dict[str, float | str | bool] = {
        "abstol": tolerance,
        "abstolStep": NEGLIGIBLE_STEP,
        "max_iter": max_iter,
        "linear_solver": "csparse",
        "error_on_fail": False,
        "show_eval_warnings": False,
    }
    return ca.rootfinder("newton_step", "newton", g, options)


def step_function(
    system: System,
    tow_path: ca.Function | None,
    integrator: Integrator,
    tolerance: float,
    max_iter: int = NEWTON_ITERATIONS,
    name: str = "step",
    sx: bool = True,
    parameter_path: ca.Function | None = None,
) -> ca.Function:
    """One step: (q0, v0, a0, t0, dt, p) -> (q1, v1, a1, residual), residual = |R|_inf [N] at
    the returned state; with tow_path None the fourth input is the tow state [9] instead of
    t0 (followed by t0 with a parameter_path: p prescribed in time, see step_residual).
    Newton failures are not raised: the caller checks the residual."""
    am, af, beta, gamma = integrator.coefficients
    g = step_residual(system, tow_path, integrator, sx, parameter_path)
    newton = newton_solver(g, tolerance, max_iter)
    n, n_p = system.nq, system.parameters.size
    M = [ca.MX.sym(s, n) for s in ("q0", "v0", "a0")]
    host = 9 if parameter_path is None else 10  # the tow state [9] (and t0) from the host
    when = ca.MX.sym("t0") if tow_path is not None else ca.MX.sym("tow", host)
    DT, P = ca.MX.sym("dt"), ca.MX.sym("p", n_p)
    params = ca.vertcat(*M, when, DT, P)
    A1 = newton(M[2], params)
    Q1, V1 = newmark_update(M[0], M[1], M[2], A1, DT, beta, gamma)
    res = ca.norm_inf(g(A1, params))
    return ca.Function(
        name,
        [*M, when, DT, P],
        [Q1, V1, A1, res],
        ["q0", "v0", "a0", "t0" if tow_path is not None else "tow", "dt", "p"],
        ["q1", "v1", "a1", "residual"],
    )


def chunk_function(step: ca.Function, steps: int, pitch_index: int | None) -> ca.Function:
    """`steps` fixed steps in one call (less Python overhead): (q, v, a, t0, dt, p) ->
    (q, v, a, residual [steps, N], pitch [steps, rad]: the body pitch after each step, or 0).
    Checks (residual, finiteness, pitch) are left to the caller, on these outputs."""
    n = step.size1_in(0)
    q, v, a = (ca.MX.sym(s, n) for s in "qva")
    t0, dt, p = ca.MX.sym("t0"), ca.MX.sym("dt"), ca.MX.sym("p", step.size1_in(5))
    residuals, pitch = [], []
    x = [q, v, a]
    for i in range(steps):
        *x, r = step(*x, t0 + i * dt, dt, p)
        residuals.append(r)
        pitch.append(x[0][pitch_index] if pitch_index is not None else ca.MX(0))
    return ca.Function(
        f"chunk{steps}",
        [q, v, a, t0, dt, p],
        [*x, ca.vertcat(*residuals), ca.vertcat(*pitch)],
        ["q", "v", "a", "t0", "dt", "p"],
        ["q1", "v1", "a1", "residual", "pitch"],
    )
