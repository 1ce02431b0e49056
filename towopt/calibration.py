"""Calibration of body parameters to observed steady tows, by least squares with IPOPT.

All observed configurations enter one NLP: the unknowns are the body parameters theta and
every configuration's generalized coordinates q_j; the constraints are the steady equations
R_j(q_j; theta) = 0 of the same symbolic model; the objective is the weighted sum of squared
misfits in body depth and body tension. Derivatives are exact (CasADi), the Hessian too.
Cable parameters are never fitted.
"""

from dataclasses import dataclass, field
from typing import ClassVar

import casadi as ca
import numpy as np

from .errors import CalibrationError, Solved, Status
from .steady import SteadySolver, solve_steady
from .system import System


@dataclass(frozen=True)
class Observation:
    """A steady straight tow: `case` indexes the systems list; speed [m/s] along X."""

    case: int
    speed: float
    depth: float  # body depth [m]
    tension: float  # tension at the body [N]
    label: str = ""


@dataclass
class CalibrationResult(Solved):
    """The fitted parameters, their uncertainty and the model at the fit (docs/model.md §9)."""

    error: ClassVar[type[CalibrationError]] = CalibrationError
    status: Status
    message: str
    parameters: dict[str, float]  # fitted values
    standard_errors: dict[str, float]  # from the Gauss-Newton covariance at the optimum
    correlation: np.ndarray  # parameter correlation matrix
    sensitivity: np.ndarray  # d(depth, tension)/d(theta) per observation [2n x k]
    depth: np.ndarray  # model body depth per observation [m]
    tension: np.ndarray  # model body tension per observation [N]
    observations: list[Observation] = field(default_factory=list)
    iterations: int = 0
    ipopt_status: str = ""
    objective: float = 0.0
    warnings: list[str] = field(default_factory=list)  # e.g. a parameter on its bound
    on_bound: list[str] = field(default_factory=list)  # the fitted parameters at a bound

    @property
    def depth_residual(self) -> np.ndarray:
        return self.depth - np.array([o.depth for o in self.observations])

    @property
    def tension_residual(self) -> np.ndarray:
        return self.tension - np.array([o.tension for o in self.observations])


def calibrate(
    systems: list[System],
    observations: list[Observation],
    parameters: dict[str, tuple[float, float, float]],
    sigma_depth: float = 1.0,
    sigma_tension: float = 100.0,
    *,
    print_level: int = 0,
    throw: bool = True,
) -> CalibrationResult:
    """Fit `parameters` {name: (initial, lower, upper)} to the observations.

    sigma_depth [m], sigma_tension [N]: the misfit scales of the objective
    sum ((depth - d_obs)/sigma_depth)^2 + ((tension - T_obs)/sigma_tension)^2.
    """
    names = list(parameters)
    theta = ca.MX.sym("theta", len(names))
    solvers = [SteadySolver(s) for s in systems]
    x_parts, x0_parts, g_parts, terms, outputs = [theta], [], [], [], []
    theta0 = np.array([parameters[n][0] for n in names])
    for obs in observations:
        system, solver = systems[obs.case], solvers[obs.case]
        p = system.with_parameters({n: theta[i] for i, n in enumerate(names)})
        U = np.array([obs.speed, 0.0, 0.0])
        p_start = system.with_parameters(dict(zip(names, theta0, strict=True)))
        start = solve_steady(system, U, p=p_start, solver=solver, throw=False)
        if not start.ok:
            why = f"calibration start: {obs.label or obs}: {start.message}"
            raise CalibrationError(why, start)
        q = ca.MX.sym(f"q{len(x_parts)}", system.nq)
        x_parts.append(q)
        x0_parts.append(start.q)
        # the steady equations in units of the system's weight: O(1), like the misfits
        scale = system.force_scale(p_start)
        g_parts.append(solver.residual(q, np.zeros(3), U, p, [0.0, 0.0], 0.0) / scale)
        depth, tension = _outputs(system, q, U, p)
        outputs.append(ca.vertcat(depth, tension))
        terms.append(((depth - obs.depth) / sigma_depth) ** 2)
        terms.append(((tension - obs.tension) / sigma_tension) ** 2)
    x = ca.vertcat(*x_parts)
    nlp = {"x": x, "f": ca.sum(ca.vertcat(*terms)), "g": ca.vertcat(*g_parts)}
    options = {
        "ipopt.print_level": print_level,
        "print_time": False,
        "expand": True,  # one SX graph: exact Hessians several times cheaper to evaluate
        "ipopt.mumps_permuting_scaling": 0,
        "ipopt.mumps_scaling": 0,
        "ipopt.tol": 1e-8,  # IPOPT's default: its dual infeasibility floors near 2e-9 here
        "ipopt.max_iter": 300,
    }
    nlp_solver = ca.nlpsol("calibration", "ipopt", nlp, options)
    lower = np.concatenate(
        [[parameters[n][1] for n in names]] + [np.full(v.size, -np.inf) for v in x0_parts]
    )
    upper = np.concatenate(
        [[parameters[n][2] for n in names]] + [np.full(v.size, np.inf) for v in x0_parts]
    )
    sol = nlp_solver(x0=np.concatenate([theta0, *x0_parts]), lbx=lower, ubx=upper, lbg=0, ubg=0)
    stats = nlp_solver.stats()
    xs = np.array(sol["x"]).ravel()
    fitted = xs[: len(names)]
    y = np.array(ca.Function("y", [x], [ca.vertcat(*outputs)])(xs)).reshape(-1, 2)

    # sensitivity of every output to theta along the steady manifold (implicit function)
    rows = []
    for g_j, out_j, q_j in zip(g_parts, outputs, x_parts[1:], strict=True):
        blocks = [ca.jacobian(g_j, q_j), ca.jacobian(g_j, theta)]
        blocks += [ca.jacobian(out_j, q_j), ca.jacobian(out_j, theta)]
        Rq, Rt, Yq, Yt = (np.array(m) for m in ca.Function("sens", [x], blocks)(xs))
        rows.append(Yt - Yq @ np.linalg.solve(Rq, Rt))
    S = np.vstack(rows)  # [2 n_obs, k]: depth, tension alternating
    W = np.tile([1 / sigma_depth, 1 / sigma_tension], len(observations))[:, None]
    r = (y.ravel() - np.ravel([[o.depth, o.tension] for o in observations])) * W.ravel()
    dof = max(len(r) - len(names), 1)
    s2 = float(r @ r) / dof
    cov = s2 * np.linalg.pinv((S * W).T @ (S * W))
    se = np.sqrt(np.maximum(np.diag(cov), 0))
    corr = cov / np.outer(se, se) if np.all(se > 0) else np.full_like(cov, np.nan)
    ok = bool(stats.get("success"))
    ipopt = str(stats.get("return_status", ""))
    warnings, on_bound = [], []
    for name, value in zip(names, fitted, strict=True):
        low, high = parameters[name][1:]
        for side, bound in (("lower", low), ("upper", high)):
            if abs(value - bound) <= 1e-6 * max(high - low, abs(bound), 1e-12):
                on_bound.append(name)
                warnings.append(
                    f"{name} = {value:.6g} is on its {side} bound {bound:g}: the data pull it "
                    "beyond what the bounds allow, and its standard error (which assumes an "
                    "interior optimum) means little"
                )
    result = CalibrationResult(
        status=Status.SUCCESS if ok else Status.NOT_SOLVED,
        message="" if ok else f"IPOPT: {ipopt} after {stats.get('iter_count', 0)} iterations",
        parameters=dict(zip(names, fitted.tolist(), strict=True)),
        standard_errors=dict(zip(names, se.tolist(), strict=True)),
        correlation=corr,
        sensitivity=S,
        depth=y[:, 0],
        tension=y[:, 1],
        observations=list(observations),
        iterations=int(stats.get("iter_count", 0)),
        ipopt_status=ipopt,
        objective=float(sol["f"]),
        warnings=warnings,
        on_bound=on_bound,
    )
    return result.returned(throw)


def _outputs(system: System, q, U, p):
    """Body depth [m] and tension at the body [N] in steady straight tow, symbolically: the
    magnitude of the cable's end force on the body (docs/model.md §8.3), which is what the
    paper's coupling force F_c is (§9)."""
    v = system.translation_velocity(U)
    tow = np.concatenate([np.zeros(3), U, np.zeros(3)])
    obs = system.observe(q=q, v=v, a=np.zeros(system.nq), tow=tow, p=p)
    return obs["body_position"][2], ca.norm_2(obs["body_force"])
