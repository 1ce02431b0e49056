"""Feedback control of a tow on the full cable model (docs/model.md §10.7).

A `Plant` is the simulator stepped under commands (ship speed, turn rate, winch rate) that
arrive while it runs, with a `disturbance` the controllers do not know (e.g. a
`current_change`). Two controllers command it: `DepthKeeper`, an LQR with integral action
designed on `linearize` (the baseline), and `ModelPredictiveController`, which re-solves a
short-horizon tracking OCP (`ocp.Winch`) from the plant's state every few seconds with warm
starts. `closed_loop` runs one against the other.
"""

import dataclasses
import math
import time as wallclock
from dataclasses import dataclass

import numpy as np

from .body import PITCH_LIMIT
from .errors import InputError, SimulationError, Status
from .integrators import ACCEPT, Integrator, Newmark, step_function, step_tolerance
from .linear import LinearModel
from .ocp import (
    OCPResult,
    ShipLimits,
    Winch,
    fix_start,
    ipopt_solver,
    kkt_runtime,
    transcribe,
)
from .results import SimulationResult, observe_samples
from .steady import solve_steady
from .system import System
from .towpath import sampled_path, ship_heading, start_velocity

SOFT_CLEARANCE = 1.0e3
"""[m] the exact-penalty weight of the clearance in a receding horizon (`ocp.Winch`'s
`clearance_penalty`). The penalty is exact when w h exceeds the constraint's multiplier,
about the objective's slope there, 2 h x the depth miss: w > 2 x the miss, so 1000 m
covers misses up to 500 m."""
INTEGRAL_BAND = 2.0
"""[m] a receding horizon's integral action runs only while the depth error is within
this: a larger error is a transient's, which the horizon handles (anti-windup)."""
REACH = 2.0e4
"""[m] how far from the origin a plant's run may go, for its Newton tolerance's round-off
floor (`integrators.step_tolerance`)."""


@dataclass
class Command:
    """What a controller commands from `time[0]` [s] on: ship speed [m/s], turn rate [rad/s,
    + starboard] and winch payout rate [m/s, + out], linear between the samples and held
    after the last."""

    time: np.ndarray
    speed: np.ndarray
    turn_rate: np.ndarray
    payout_rate: np.ndarray

    def __post_init__(self):
        for name in ("time", "speed", "turn_rate", "payout_rate"):
            setattr(self, name, np.atleast_1d(np.asarray(getattr(self, name), float)))

    def at(self, t: float) -> np.ndarray:
        """[U, r, payout rate] at time t [s]."""
        return np.array(
            [np.interp(t, self.time, w) for w in (self.speed, self.turn_rate, self.payout_rate)]
        )

    @classmethod
    def from_plan(cls, plan: OCPResult, start: float = 0.0) -> "Command":
        """An optimal plan's controls from `start` [s] on (open-loop control)."""
        return cls(start + plan.time, plan.speed, plan.turn_rate, plan.payout_rate)


def current_change(system: System, current, start: float, ramp: float = 30.0):
    """A disturbance (t, p) -> p: the uniform current [m/s, global] goes from the scenario's
    to `current` over `ramp` [s] from `start` [s] (a smoothstep)."""
    rows = system.parameter_slice("environment.current")
    new = np.asarray(current, float)

    def disturbance(t: float, p: np.ndarray) -> np.ndarray:
        x = min(max((t - start) / ramp, 0.0), 1.0)
        s = x * x * (3 - 2 * x)
        out = p.copy()
        out[rows] = (1 - s) * p[rows] + s * new
        return out

    return disturbance


class Plant:
    """The simulator as a plant (docs/model.md §10.7): from the scenario's steady tow, steps
    of `dt` [s] with the tow point's state computed from the commanded ship speed and turn
    rate (heading and position by the trapezoid rule, exact for the heading of linear
    commands) and the top section's length from the commanded payout rate; the parameters
    of each step are `disturbance(t, p)` (default none). A step that fails is halved up to
    `max_halvings` times, then raises SimulationError with the run so far."""

    def __init__(
        self,
        system: System,
        *,
        dt: float = 0.5,
        p: np.ndarray | None = None,
        disturbance=None,
        integrator: Integrator = Newmark(),  # noqa: B008 (frozen)
        max_halvings: int = 4,
    ):
        self.system, self.dt, self.max_halvings = system, dt, max_halvings
        self.integrator = integrator
        self.p = system.parameters if p is None else np.asarray(p, float)
        self.disturbance = disturbance or (lambda t, p: p)
        self.tolerance = step_tolerance(system, self.p, REACH + system.cable_length(self.p))
        self.accept = ACCEPT * self.tolerance
        self.step = step_function(system, None, integrator, self.tolerance)
        am, af, _, _ = integrator.coefficients
        self._weight = np.array([af] * 6 + [am] * 3)  # the tow state at the collocation
        self._af = af
        self.i_length = system.parameter_index("cable.sections.0.length")
        self.i_rate = system.parameter_index("cable.payout_rate")
        steady = solve_steady(system, p=self.p)
        U = float(np.linalg.norm(start_velocity(system.scenario)))
        self.time = 0.0
        self.q, self.v = steady.q, system.translation_velocity(steady.velocity)
        self.a = np.zeros(system.nq)
        self.ship = np.array([*steady.tow_point[:2], ship_heading(system.scenario)])
        self.tow_height = float(steady.tow_point[2])  # [m] global Z of the tow point, fixed
        self.controls = np.array([U, 0.0, 0.0])  # U, r, payout rate
        self.tow_acceleration = np.zeros(2)
        self.cable_length = float(self.p[self.i_length])  # the top section's [m]
        self._log: dict[str, list] = {k: [] for k in ("time", "q", "v", "a", "tow", "p")}
        self._record(self._params(0.0, self.cable_length, 0.0))

    @property
    def tow(self) -> np.ndarray:
        """The tow point's state now: x [3], v [3], a [3], global."""
        return self._tow_state(self.ship, self.controls[0], self.tow_acceleration)

    def _tow_state(self, ship, speed, acceleration) -> np.ndarray:
        """x [3], v [3], a [3] of the tow point: the ship's X, Y, heading [m, m, rad], its
        speed [m/s] and horizontal acceleration [m/s^2]."""
        c, s = math.cos(ship[2]), math.sin(ship[2])
        x, a = (*ship[:2], self.tow_height), (*acceleration, 0)
        return np.array([*x, speed * c, speed * s, 0, *a])

    @property
    def body_position(self) -> np.ndarray:
        i = self.system.layout.body_position_index
        assert i is not None, "a tow with a body"
        return self.q[i : i + 3]

    def _params(self, t, length, rate):
        p = np.array(self.disturbance(t, self.p), float)  # a copy: the log keeps each
        p[self.i_length], p[self.i_rate] = length, rate
        return p

    def _record(self, p):
        values = (self.time, self.q, self.v, self.a, self.tow, p)
        for key, value in zip(self._log, values, strict=True):
            self._log[key].append(value)

    def advance(self, command: Command, until: float):
        """Step under `command` to time `until` [s] (the last step shortened to land on it)."""
        while self.time < until - 1e-9 * self.dt:
            self._step(command, min(self.dt, until - self.time), self.max_halvings)
            self._record(self._last_p)

    def _step(self, command, dt, halvings):
        t0, t1 = self.time, self.time + dt
        (U0, r0, l0), (U1, r1, l1) = self.controls, command.at(t1)
        psi0 = self.ship[2]
        psi1 = psi0 + dt / 2 * (r0 + r1)
        c0, s0, c1, s1 = math.cos(psi0), math.sin(psi0), math.cos(psi1), math.sin(psi1)
        ship = np.array(
            [
                self.ship[0] + dt / 2 * (U0 * c0 + U1 * c1),
                self.ship[1] + dt / 2 * (U0 * s0 + U1 * s1),
                psi1,
            ]
        )
        dU = (U1 - U0) / dt  # the tow point's acceleration: along the course, and turning
        acc = np.array([dU * c1 - U1 * r1 * s1, dU * s1 + U1 * r1 * c1])
        tow = (1 - self._weight) * self._tow_state(ship, U1, acc) + self._weight * self.tow
        length = self.cable_length + dt / 2 * (l0 + l1)
        p = p1 = self._params(t1, length, l1)
        if self._af != 0:  # generalized-alpha: averaged as the nodes' positions
            p = (1 - self._af) * p1 + self._af * self._params(t0, self.cable_length, l0)
        q1, v1, a1, r = (np.array(w).ravel() for w in self.step(self.q, self.v, self.a, tow, dt, p))
        if not (np.all(np.isfinite(q1)) and r[0] <= self.accept):
            if halvings <= 0:
                self._fail(t0, float(r[0]), dt)
            self._step(command, dt / 2, halvings - 1)
            self._step(command, dt / 2, halvings - 1)
            return  # (the samples stay at dt: the halves' end is the step's)
        self.time, self.q, self.v, self.a = t1, q1, v1, a1
        self.ship, self.controls, self.tow_acceleration = ship, np.array([U1, r1, l1]), acc
        self.cable_length = length
        self._last_p = p1
        pitch = self.system.layout.pitch_index
        if pitch is not None and abs(q1[pitch]) >= PITCH_LIMIT:
            self._record(p1)
            message = (
                f"plant stopped: body pitch reached {math.degrees(q1[pitch]):.1f} deg at t = "
                f"{t1:.3f} s (the Euler-angle body is singular at 90 deg)"
            )
            raise SimulationError(message, self.result(Status.PITCH_LIMIT, message))

    def _fail(self, t, residual, dt):
        message = (
            f"plant stopped at t = {t:.3f} s: Newton did not converge, |residual| = "
            f"{residual:.3e} N (tolerance {self.tolerance:.1e} N) at dt = {dt:g} s after "
            f"{self.max_halvings} halvings"
        )
        raise SimulationError(message, self.result(Status.STEP_FAILED, message))

    def result(self, status: Status = Status.SUCCESS, message: str = "") -> SimulationResult:
        """The run so far, in a simulation's layout (derived outputs, NetCDF, figures)."""
        log = {k: np.array(w) for k, w in self._log.items()}
        times = log["time"]
        # the tow point between samples, for the outputs (two samples at least: a path)
        path = sampled_path(
            np.append(times, times[-1] + 1.0), np.vstack([log["tow"], log["tow"][-1:]])
        )
        derived = observe_samples(
            self.system, times, log["q"], log["v"], log["a"], path.function, log["p"].T
        )
        attrs = {"dt": self.dt, "tow_path": "closed loop (towopt.control.Plant)"}
        return SimulationResult(
            time=times,
            q=log["q"],
            v=log["v"],
            a=log["a"],
            status=status,
            message=message,
            attrs=attrs,
            **derived,
        )


class DepthKeeper:
    """The LQR baseline (docs/model.md §10.7): body depth held by the ship's speed, with
    integral action, designed on the linear model about a steady straight tow
    (`linear.linearize`). State: the model's z without the heading (which the speed does
    not reach), plus the integral of the depth error; Bryson's weights: a depth error of
    `depth_error` [m], an integrated error of depth_error x `integral_time` [m s] and a speed
    change of `speed_change` [m/s] cost alike. Every `update` [s] the speed command is set
    from the plant's state, ramped within the ship's acceleration and speed limits (the
    integral stops while they bind: anti-windup)."""

    def __init__(
        self,
        system: System,
        model: LinearModel,
        *,
        depth_target: float | None = None,
        update: float = 1.0,
        depth_error: float = 1.0,
        integral_time: float = 100.0,
        speed_change: float = 0.5,
        limits: ShipLimits = ShipLimits(),  # noqa: B008 (frozen)
    ):
        from scipy.linalg import solve_continuous_are  # here: scipy is slow to import

        n, lay = system.nq, system.layout
        self.system, self.model, self.limits, self.update_interval = system, model, limits, update
        self.depth_index = lay.body_depth_index
        self.depth_target = model.steady.depth if depth_target is None else depth_target  # [m]
        A, B = model.A[: 2 * n, : 2 * n], model.B[: 2 * n, :1]
        C = np.zeros((1, 2 * n))
        C[0, self.depth_index] = 1.0  # the depth below the tow point: the body's, offset
        Aa = np.block([[A, np.zeros((2 * n, 1))], [C, np.zeros((1, 1))]])
        Ba = np.vstack([B, [[0.0]]])
        Q = np.zeros((2 * n + 1, 2 * n + 1))
        Q[: 2 * n, : 2 * n] = C.T @ C / depth_error**2
        Q[-1, -1] = 1.0 / (depth_error * integral_time) ** 2
        R = np.array([[1.0 / speed_change**2]])
        P = solve_continuous_are(Aa, Ba, Q, R)
        self.gain = np.linalg.solve(R, Ba.T @ P)  # [1, 2n + 1]
        self.closed_loop_eigenvalues = np.linalg.eigvals(Aa - Ba @ self.gain)
        self.integral = 0.0
        self.log: dict[str, list] = {"time": [], "speed": [], "integral": []}

    def update(self, plant: Plant) -> Command:
        """The speed command until the next update, from the plant's state now."""
        lay, n = self.system.layout, self.system.nq
        z = np.concatenate(
            [plant.q - lay.translated(plant.tow[:3]), plant.v - lay.translated(plant.tow[3:6])]
        )
        dz = z - self.model.equilibrium[: 2 * n]
        U_eq = self.model.inputs[0]
        U = U_eq - (self.gain @ np.append(dz, self.integral)).item()
        lim, dt, U_now = self.limits, self.update_interval, plant.controls[0]
        reach = lim.acceleration_max * dt
        low, high = max(lim.speed_min, U_now - reach), min(lim.speed_max, U_now + reach)
        U_cmd = float(np.clip(U, low, high))
        if U_cmd == U:  # anti-windup: integrate only while the command is free
            self.integral += dt * float(plant.q[self.depth_index] - self.depth_target)
        _append(self.log, (plant.time, U_cmd, self.integral))
        t = plant.time
        return Command(np.array([t, t + dt]), np.array([U_now, U_cmd]), np.zeros(2), np.zeros(2))


class ModelPredictiveController:
    """Receding-horizon control on the full cable model (docs/model.md §10.7): every
    `update` [s] the tracking problem `problem` (an `ocp.Winch`: the body at `altitude` above
    the seabed, by winch and/or speed, over the horizon `problem.duration` [s] in
    `problem.intervals` intervals) is solved by IPOPT from the plant's state (node 0 fixed to
    it), warm-started from the previous solution shifted by the update, and its controls up
    to the next update are the command. Integral action: the target depth is trimmed by
    -1/`integral_time` x the integrated depth error (None: no trim; then a model error, e.g.
    an unknown current, leaves an offset). A solve IPOPT does not report as successful
    falls back on the previous plan, shifted (counted in `log`). The NLP is built once;
    `build_time` [s] says how long that took."""

    def __init__(
        self,
        system: System,
        problem: Winch,
        *,
        update: float,
        p: np.ndarray | None = None,
        integral_time: float | None = 100.0,
        max_iter: int = 100,
        tol: float = 1e-6,
    ):
        start = wallclock.perf_counter()
        if problem.clearance_penalty is None:  # soft: a model error must not make it infeasible
            problem = dataclasses.replace(problem, clearance_penalty=SOFT_CLEARANCE)
        self.system, self.problem = system, problem
        h = problem.duration / problem.intervals
        self.shift = round(update / h)
        if self.shift < 1 or abs(self.shift * h - update) > 1e-9 * update:
            raise InputError(
                f"update = {update:g} s: must be a whole number of the horizon's intervals "
                f"({h:g} s)"
            )
        self.update_interval, self.h = update, h
        self.integral_time = integral_time
        self.p = system.parameters if p is None else np.asarray(p, float)
        self.nlp = transcribe(system, problem, self.p)
        self.solvers = tuple(
            ipopt_solver(self.nlp, max_iter=max_iter, tol=tol, expand=True, warm=warm)
            for warm in (False, True)
        )
        self._multipliers: dict = {}
        self.trim = 0.0
        self.previous: np.ndarray | None = None
        self.build_time = wallclock.perf_counter() - start
        # per update; "predicted": the body depth [m] the solution has at the next update
        keys = "time solve_time iterations success status trim objective predicted".split()
        self.log: dict[str, list] = {k: [] for k in keys}

    def target_depth(self, x: float) -> float:
        """The depth [m] the problem asks for under global X = x [m] (no trim)."""
        bed = self.system.seabed_depth([x], self.p)  # the scenario's seabed, if it has one
        depth = float(bed[0]) if bed is not None else self.problem.seabed(x)
        return depth - self.problem.altitude

    def update(self, plant: Plant) -> Command:
        """The command until the next update, from the plant's state now (its log grows by
        one row)."""
        if not isinstance(plant.integrator, Newmark) or plant.tow_height != 0.0:
            raise InputError(
                "the receding horizon's transcription is Newmark's with the tow point at "
                "Z = 0 (docs/model.md §10.3): the plant must be too"
            )
        nlp, x = self.nlp, self.nlp.x
        body = plant.body_position
        error = body[2] - self.target_depth(float(body[0]))
        if (
            self.integral_time is not None
            and self.previous is not None
            and abs(error) < INTEGRAL_BAND
        ):
            self.trim -= error * self.update_interval / self.integral_time
        if self.previous is not None:
            x.guess_shifted(self.previous, self.shift)
        x.fix("depth_trim", self.trim)
        fix_start(
            nlp,
            q=plant.q,
            v=plant.v,
            a=plant.a,
            ship=plant.ship,
            controls=plant.controls[:2],
            tow_acceleration=plant.tow_acceleration,
            winch=[plant.cable_length, plant.controls[2]],
        )
        t0 = wallclock.perf_counter()
        solver = self.solvers[bool(self._multipliers)]  # warm once there is a solution
        with kkt_runtime():
            sol = solver(x0=x.x0, **nlp.bounds, **self._multipliers)
        wall = wallclock.perf_counter() - t0
        stats = solver.stats()
        success = bool(stats.get("success"))
        times = plant.time + self.h * np.arange(self.shift + 1)
        if not success and self.previous is None:  # no plan yet: hold the controls
            self._record(plant.time, wall, stats, success, np.nan, np.nan)
            U, r, rate = plant.controls
            n = times.size
            return Command(times, np.full(n, U), np.full(n, r), np.full(n, rate))
        solution = np.array(sol["x"]).ravel() if success else x.x0
        self.previous = solution
        if success:
            self._multipliers = {"lam_x0": sol["lam_x"], "lam_g0": sol["lam_g"]}
        s = x.unpack(solution)
        k = slice(0, self.shift + 1)
        objective = float(sol["f"]) if success else np.nan
        self._record(
            plant.time, wall, stats, success, objective, s["q"][self.shift, nlp.depth_index]
        )
        return Command(times, s["controls"][k, 0], s["controls"][k, 1], s["winch"][k, 1])

    def _record(self, t, wall, stats, success, objective, predicted):
        values = (t, wall, int(stats.get("iter_count", 0)), success)
        values += (str(stats.get("return_status")), self.trim, objective, float(predicted))
        _append(self.log, values)


def _append(log: dict[str, list], values):
    """One row more in a controller's log (its keys in order)."""
    for key, value in zip(log, values, strict=True):
        log[key].append(value)


def closed_loop(plant: Plant, controller, duration: float) -> SimulationResult:
    """`duration` [s] of the plant under the controller (`DepthKeeper`,
    `ModelPredictiveController`), which commands it every `controller.update_interval` [s]
    from the plant's state; the run, its `attrs["controller"]` the controller's log."""
    end = plant.time + duration
    while plant.time < end - 1e-9:
        command = controller.update(plant)
        plant.advance(command, min(plant.time + controller.update_interval, end))
    result = plant.result()
    result.attrs["controller"] = {k: np.asarray(w).tolist() for k, w in controller.log.items()}
    return result
