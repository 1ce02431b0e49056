"""Time-domain simulation driver: steady start, fixed steps, checked Newton, outputs
(docs/model.md §7).

The run starts from the steady straight tow at the tow path's initial velocity and advances
with fixed steps dt, `output_every` steps per call of a compiled chunk Function. Every step's
Newton residual is checked; a chunk with a failed step is replayed step by step, a failed
step retried with up to `max_halvings` halvings of dt; if that fails too the run stops with a
result whose status and message name the time and residual (raised as SimulationError with
throw=True), and the samples so far are kept (and written, when an output file is given)
marked incomplete. The same happens on Ctrl-C.
"""

import contextlib
import dataclasses
import functools
import io
import math
import signal
import threading
import time as wallclock
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from .body import PITCH_LIMIT
from .cable import FLOW_REGULARIZATION
from .compile import SX_CODEGEN_ELEMENTS, compiled, expand_for, find_compiler
from .errors import InputError, OutputError, SimulationError, Status
from .evaluation import evaluate_samples
from .integrators import (
    ACCEPT,
    NEGLIGIBLE_STEP,
    NEWTON_ITERATIONS,
    ROUNDOFF,
    STEP_TOLERANCE,
    GeneralizedAlpha,
    Newmark,
    chunk_function,
    integrator_from,
    step_function,
    step_tolerance,
)
from .loads import (
    SLACK_FRACTION,
    SNAP_FACTOR,
    judged,
    sample_checks,
    section_loads_of,
    tension_statistics,
)
from .results import STREAMED, RunFile, SimulationResult, mapped, observe_samples
from .scenario import Scenario, winch_limits
from .sea import SEABED_BLEND
from .steady import MAX_ITERATIONS as STEADY_MAX_ITERATIONS
from .steady import TOLERANCE as STEADY_TOLERANCE
from .steady import YAW_ANCHOR, SteadySolver, solve_steady
from .stepper import THETA, CompiledStepper, is_cached
from .system import RIGID_LINK_STIFFNESS, SX_SOLVER_ELEMENTS, System
from .towpath import TowPath, scenario_tow_path
from .waves import VARIANCE_KEPT
from .winch import parameter_path

LONG_TOW_PATH = 2000
"""The compiled backend compiles a tow path of more SX instructions than this (a sea state's
ship motion), and evaluates shorter ones in CasADi's VM."""
BLOCK_STEPS = 500
"""The compiled backend advances up to this many steps (whole chunks) per call from Python,
storing every chunk's end state."""
AUTO_COMPILE_WORK = 60_000
AUTO_COMPILE_ELEMENTS = 2000
"""backend="auto" compiles runs of at least AUTO_COMPILE_WORK element-steps (steps x
elements: 5000 steps at 12 elements, 1000 at 60) of models up to AUTO_COMPILE_ELEMENTS
elements. A step in the VM costs 20-40 us per element (studies/benchmarks, simulate.md),
a compile 2-14 s, growing slowly with the size (the MX map graph above
SX_CODEGEN_ELEMENTS), and a compiled step 8-50x less than the VM's: the two break even near
50k-500k element-steps (docs/model.md §7.4).
Shorter runs take the compiled stepper too when it is in the cache already
(`auto_backend`)."""


class _StepFailure(Exception):
    def __init__(self, t, residual, reason, status=Status.STEP_FAILED):
        super().__init__(reason)
        self.t, self.residual, self.reason, self.status = t, residual, reason, status


@dataclass
class _Samples:
    """Output samples (time [s]; q, v, a; a schedule's parameters p) in arrays of `capacity`
    samples, filled as they come: no per-sample copies, and the pages of samples a run
    stops short of are never touched."""

    def __init__(self, capacity: int):
        self.capacity, self.count = capacity, 0
        self.time = np.empty(capacity)
        self.states: tuple[np.ndarray, ...] = ()
        self.p: list = []

    @property
    def full(self) -> bool:
        return self.count == self.capacity

    def append(self, t: float, x, p=None):
        if not self.states:
            self.states = tuple(np.empty((self.capacity, np.size(w))) for w in x)
        self.time[self.count] = t
        for store, w in zip(self.states, x, strict=True):
            store[self.count] = w
        if p is not None:
            self.p.append(p)
        self.count += 1

    @property
    def last_time(self) -> float:
        return float(self.time[self.count - 1])

    def arrays(self, p):
        """(time [n], (q, v, a) [n, nq], p: the given [n_p], or the schedule's [n_p, n])."""
        n = self.count
        p = np.column_stack(self.p) if self.p else p
        return self.time[:n], tuple(w[:n] for w in self.states), p

    def clear(self):
        self.count, self.p = 0, []


class _Stats:
    steps: int = 0
    replayed_chunks: int = 0
    halvings: int = 0
    above_tolerance: int = 0  # steps accepted with tolerance < |residual| <= accept x tolerance
    max_residual: float = 0.0  # [N], over accepted steps

    def accepted(self, residuals, tolerance):
        residuals = np.asarray(residuals, float)
        # the tolerance is 1e-9 of the force scale (STEP_TOLERANCE), so the round-off of the
        # residual's sums of forces alone is ~1e-7 of it: a step counts as above it beyond
        # 1e-6 (the compiled step's own stopping test and this residual differ by that)
        self.above_tolerance += int(np.sum(residuals > tolerance * (1 + 1e-6)))
        self.max_residual = max(self.max_residual, float(np.max(residuals, initial=0.0)))


class Simulator:
    """A system, a tow path and an integrator compiled into step Functions (build once).

    backend "vm": steps evaluated in CasADi's virtual machine; "compiled": the chunk of
    `output_every` steps generated as C, compiled (cached on disk) and loaded. Failed steps
    are always replayed with the virtual-machine Newton (sparse LU), a different solver.
    newton_iterations: at most this many per step before the step counts as failed (and is
    halved).
    """

    def __init__(
        self,
        system: System,
        tow_path: TowPath,
        *,
        integrator: Newmark | GeneralizedAlpha = Newmark(),  # noqa: B008 (frozen)
        output_every: int = 10,
        p: np.ndarray | None = None,
        backend: str = "vm",
        accept_factor: float = ACCEPT,
        parameter_path: ca.Function | None = None,
        newton_iterations: int = NEWTON_ITERATIONS,
    ):
        if not (isinstance(output_every, int) and output_every >= 1):
            raise InputError(f"output_every = {output_every!r}: must be a whole number >= 1")
        if backend not in ("vm", "compiled"):
            raise InputError(f"backend must be 'vm' or 'compiled', not {backend!r}")
        self.system, self.tow_path, self.integrator = system, tow_path, integrator
        self.backend = backend
        self._steady: SteadySolver | None = None
        self.p = system.parameters if p is None else np.asarray(p, float)
        # the Newton tolerance [N]: STEP_TOLERANCE x the force scale; a run raises it to the
        # round-off floor where it reaches far from the origin (`step_tolerance`)
        self.tolerance = STEP_TOLERANCE * system.force_scale(self.p)
        self.accept_factor = accept_factor
        self.accept = accept_factor * self.tolerance  # [N], see integrators.ACCEPT
        self.output_every = output_every
        self.parameter_path = parameter_path  # (t, p) -> p: a winch's length in time
        self._newton = (self.tolerance, newton_iterations)  # the VM step's, fixed here
        self.pitch_index = system.layout.pitch_index
        self.stepper: CompiledStepper | None = None
        self.tow_function = tow_path.function
        if backend == "compiled":
            # the tow path compiled too when it is long (waves): the stepper's inputs
            # evaluate it at every step, the outputs at every sample
            if compiles_tow_path(tow_path):
                built = compiled([tow_path.function], "towopt_tow")
                self.tow_function = built[tow_path.function.name()]
            self.stepper = CompiledStepper(
                system,
                self.tow_function,
                integrator,
                self.tolerance,
                self.accept,
                output_every,
                sx=expand_for(system),
                parameter_path=parameter_path,
                max_iter=newton_iterations,
            )
        else:
            self.chunk = chunk_function(self.step, output_every, self.pitch_index)

    @functools.cached_property
    def step(self) -> ca.Function:
        """One step in CasADi's VM (`integrators.step_function`): the VM backend's chunks,
        a schedule's steps and the replay of failed steps on both backends; built on first
        use (a compiled run that fails no step never needs it), with the Newton tolerance
        and iterations the simulator was made with."""
        tolerance, iterations = self._newton
        return step_function(
            self.system,
            self.tow_path.function,
            self.integrator,
            tolerance,
            iterations,
            parameter_path=self.parameter_path,
        )

    def initial_state(self, steady_solver: SteadySolver | None = None):
        """(q, v, a) of the steady straight tow at the path's t = 0 state (`steady_start`)."""
        if steady_solver is None:  # built once per simulator, on first use
            self._steady = self._steady or SteadySolver(self.system)
            steady_solver = self._steady
        return steady_start(self.system, self.tow_path, p=self.p, solver=steady_solver)

    def consistent_acceleration(self, q, v, t: float = 0.0) -> np.ndarray:
        """The acceleration a with R(q, v, a, tow(t)) = 0."""
        return consistent_acceleration(self.system, self.tow_path, q, v, t, self.p)

    def _accepted(self, residuals, pitch, q) -> int:
        """How many chunks of a block ([chunks, ...] each) pass before the first that does
        not: its residuals finite and within `accept`, its state finite, its pitch inside
        the limit."""
        good = (
            np.isfinite(residuals).all(axis=1)
            & (residuals <= self.accept).all(axis=1)
            & np.isfinite(q).all(axis=1)
            & (np.abs(pitch) < PITCH_LIMIT).all(axis=1)
        )
        return int(np.argmin(good)) if not good.all() else len(good)

    def _check_pitch(self, t, q):
        if self.pitch_index is not None and abs(q[self.pitch_index]) >= PITCH_LIMIT:
            deg = math.degrees(q[self.pitch_index])
            raise _StepFailure(
                t,
                0.0,
                f"stopped: body pitch reached {deg:.1f} deg at t = {t:.3f} s: the "
                "Euler-angle body is singular at 90 deg (such states are "
                "outside the model)",
                Status.PITCH_LIMIT,
            )

    def _robust_step(self, x, t, dt, halvings, stats, schedule=None):
        p = self.p if schedule is None else schedule(t + dt)
        q1, v1, a1, r = _evaluate(self.step, *x, t, dt, p)
        if np.all(np.isfinite(q1)) and np.isfinite(r[0]) and r[0] <= self.accept:
            self._check_pitch(t + dt, q1)
            stats.accepted(r[:1], self.tolerance)
            if schedule is not None:
                self.last_p = p  # the parameters of the last accepted step, for its sample
            return q1, v1, a1
        if halvings <= 0:
            reason = (
                "non-finite state" if not np.all(np.isfinite(q1)) else "Newton did not converge"
            )
            raise _StepFailure(t, float(r[0]), reason)
        stats.halvings += 1
        x = self._robust_step(x, t, dt / 2, halvings - 1, stats, schedule)
        return self._robust_step(x, t + dt / 2, dt / 2, halvings - 1, stats, schedule)

    def run(
        self,
        duration: float,
        dt: float,
        *,
        initial=None,
        max_halvings: int = 4,
        progress: bool = False,
        output: str | Path | None = None,
        t0: float = 0.0,
        attrs: dict | None = None,
        schedule=None,
        throw: bool = True,
    ) -> SimulationResult:
        """Simulate `duration` [s] from t0 with step dt [s]. initial: (q, v, a), or (q, v) with
        the consistent acceleration, default the steady straight tow.

        Returns the result; a run that stops early (status STEP_FAILED, PITCH_LIMIT or
        INTERRUPTED) raises SimulationError carrying the partial result, or with throw=False
        returns it. `output`: NetCDF path written (atomically) at the end, complete or not; a
        run whose samples would hold more than STREAM_BYTES writes them as it goes, and its
        result maps its per-sample fields from the file (docs/model.md §8.2).
        schedule: t -> p, parameters varying in time (a winch's cable length), each step
        taking them at its end time; steps then run one by one.
        """
        n_steps = check_run(self.tow_path, duration, dt, t0)
        if initial is None:
            x = self.initial_state()
        else:
            x = tuple(np.asarray(w, float) for w in initial)
            if len(x) == 2:
                x = (*x, self.consistent_acceleration(*x, t0))
        extent = self._extent(x[0], t0, duration)
        self.tolerance = step_tolerance(self.system, self.p, extent)
        self.accept = self.accept_factor * self.tolerance
        if self.stepper is not None:
            self.stepper.tolerance = (self.tolerance, self.accept)
        capacity = -(-n_steps // self.output_every) + 1  # the run's samples, at most
        out = _Output(self, capacity, t0, x, None if schedule is None else schedule(t0), output)
        stats, message, status = _Stats(), "", Status.SUCCESS
        start = wallclock.perf_counter()
        bar = _progress(duration, progress)
        step_i = 0
        interrupt = _Interrupt()
        try:
            while step_i < n_steps:
                if interrupt.requested:
                    raise KeyboardInterrupt
                t = t0 + step_i * dt
                chunk = self._samples(x, t, dt, n_steps - step_i, max_halvings, stats, schedule)
                for m, x in chunk:
                    step_i += m
                    stats.steps += m
                    out.append(t0 + step_i * dt, x, None if schedule is None else self.last_p)
                if bar is not None:
                    wall = max(wallclock.perf_counter() - start, 1e-9)
                    done = out.last_time - t0
                    bar.update(done - bar.n)
                    bar.set_postfix_str(
                        f"wall {wall:.1f} s, {done / wall:.0f}x real time", refresh=False
                    )
        except _StepFailure as fail:
            status = fail.status
            message = fail.reason
            if status is Status.STEP_FAILED:
                message = (
                    f"stopped at t = {fail.t:.4f} s: {fail.reason}; |residual| = "
                    f"{fail.residual:.3e} N (tolerance {self.tolerance:.1e} N) after "
                    f"{max_halvings} halvings of dt = {dt} s"
                )
        except KeyboardInterrupt:
            status, message = Status.INTERRUPTED, f"interrupted at t = {out.last_time:.4f} s"
        except BaseException:  # a defect: no half-written file is left behind
            out.discard()
            raise
        finally:
            interrupt.restore()
            if bar is not None:
                bar.close()
        wall = wallclock.perf_counter() - start
        try:
            result = out.result(status, message, dt, wall, stats, attrs)
        except BaseException:  # (an OutputError's rescued file is already moved)
            out.discard()
            raise
        return result.returned(throw)

    def _samples(self, x, t, dt, left, max_halvings, stats, schedule):
        """The next samples from x at t, (steps, (q, v, a)) pairs: one chunk of output_every
        steps (fewer at the run's end), or, compiled, a block of chunks in one call
        (BLOCK_STEPS steps); a chunk with a failed step is replayed, and ends the block."""
        k = self.output_every
        if left < k or schedule is not None:
            m = min(k, left)
            yield m, self._replay(x, t, dt, m, max_halvings, stats, schedule)
            return
        if self.stepper is not None:
            chunks = max(1, min(BLOCK_STEPS // k, left // k))
            block = self.stepper.block(*x, t, dt, self.p, chunks)
        else:
            block = [np.reshape(w, (1, -1)) for w in _evaluate(self.chunk, *x, t, dt, self.p)]
        Q, V, A, res, pitch = block
        n = self._accepted(res, pitch, Q)
        stats.accepted(res[:n], self.tolerance)
        for j in range(n):
            x = (Q[j], V[j], A[j])
            yield k, x
        if n < len(Q):  # the first chunk that failed, replayed step by step
            stats.replayed_chunks += 1
            yield k, self._replay(x, t + n * k * dt, dt, k, max_halvings, stats)

    def _extent(self, q, t0, duration) -> float:
        """How far from the origin [m] the run's positions can reach: the farthest of the
        start's and of the tow path's over the run (1000 samples), plus the cable."""
        times = np.linspace(t0, t0 + duration, 1000)
        tow = self.tow_path.sample(times)
        start = np.abs(q * self.system.layout.position_mask).max(initial=0.0)
        return max(start, np.abs(tow).max()) + self.system.cable_length(self.p)

    def _replay(self, x, t, dt, m, max_halvings, stats, schedule=None):
        for i in range(m):
            x = self._robust_step(x, t + i * dt, dt, max_halvings, stats, schedule)
        return x

    def _observed(self, times, states, p):
        """(derived outputs, `loads.sample_checks`) of samples: times [n] s, states (q, v,
        a) [n, nq], p [n_p] or [n_p, n] (a schedule's) before the prescribed parameters."""
        if self.parameter_path is not None:  # each sample's own prescribed parameters
            inputs = [times[:, None], np.transpose(p)]  # p: [n_p] or per sample [n, n_p]
            p = evaluate_samples(self.parameter_path, len(times), inputs)[0].T
        observe = None if self.stepper is None else self.stepper.observe  # compiled: its own
        derived = observe_samples(self.system, times, *states, self.tow_function, p, observe)
        checks = sample_checks(
            self.system.scenario,
            nodes=derived["nodes"],
            element_tension=derived["element_tension"],
            body_position=derived["body_position"],
            body_euler=derived["body_euler"],
            tow_point_velocity=derived["tow_point_velocity"],
            tension_tow_point=np.linalg.norm(derived["tow_point_force"], axis=-1),
            tension_body=np.linalg.norm(derived["body_force"], axis=-1),
        )
        checks["p_max"] = np.max(p, axis=-1) if np.ndim(p) == 2 else np.asarray(p)
        return derived, checks

    def _result(self, times, fields, checks, status, message, dt, wall, stats, attrs):
        """The result of the samples: times [n] s; fields: the result's per-sample arrays by
        name (q, v, a and the derived outputs); checks: their `loads.sample_checks`, and
        p_max, the parameters' largest values (a schedule's over the samples)."""
        warnings = []
        if stats.above_tolerance:
            warnings.append(
                f"{stats.above_tolerance} of {stats.steps} steps accepted with |residual| above "
                f"the tolerance {self.tolerance:.2e} N (at most {stats.max_residual:.2e} N, "
                f"the limit is accept_factor = {self.accept_factor:g} x the tolerance)"
            )
        sc = self.system.scenario
        loads = section_loads_of(sc, checks["peaks"])
        warnings += judged(sc, checks, self.system.view(checks["p_max"]), when=times)
        motion = self.tow_path.ship_motion
        if motion is not None:
            warnings += list(motion.warnings)
        if sc.winch is not None and sc.winch.mode == "tension":  # did it run into the drum?
            warnings += _drum_warnings(sc.winch, winch_limits(sc), fields["cable_length"])
        info = {
            "warnings": warnings,
            "sections": [load.to_dict() for load in loads],
            "integrator": type(self.integrator).__name__,
            "backend": self.backend,
            "integrator_coefficients": list(self.integrator.coefficients),
            "dt": dt,
            "output_every": self.output_every,
            "steps": stats.steps,
            "replayed_chunks": stats.replayed_chunks,
            "halvings": stats.halvings,
            "accept_factor": self.accept_factor,
            "steps_above_tolerance": stats.above_tolerance,
            "max_step_residual": stats.max_residual,
            "wall_time": wall,
            "tow_path": self.tow_path.description,
            "newton_tolerance": self.tolerance,
            **(attrs or {}),
        }
        result = SimulationResult(time=times, status=status, message=message, attrs=info, **fields)
        start = motion.ramp_time if motion is not None else float(times[0])
        if np.count_nonzero(times >= start) >= 2:
            info["statistics_start"] = start
            info["statistics"] = tension_statistics(
                times,
                result.tension_tow_point,
                checks["least_tension"][:, None],  # (the least over elements: already taken)
                result.body_depth,
                result.tow_point[:, 2],
                start=start,
                snap_threshold=sc.simulation.snap_threshold,
            )
        return result


_STREAMED_FIELDS = {field for field, _ in STREAMED.values()}
STREAM_BYTES = 256 * 2**20
"""A run with an output file streams its samples to it as it goes (`_Output`) when they would
hold more than this [bytes] in memory."""
STREAM_BLOCK = 1024
"""Samples a streamed run holds in memory between writes to its file."""


class _Output:
    """Where a run's samples go: into arrays sized for the run, observed once at its end, or,
    when they would hold more than STREAM_BYTES and the run has an output file, observed
    and written to the file STREAM_BLOCK samples at a time (`results.RunFile`), keeping only
    the small per-sample series and checks (docs/model.md §8.2): memory then does not grow
    with the run's per-sample fields."""

    def __init__(self, sim: Simulator, capacity: int, t0: float, x, p0, output):
        self.sim, self.output = sim, output
        lay = sim.system.layout
        per_sample = 8 * (3 * lay.nq + 3 * (lay.n_elements + 1) + lay.n_elements)
        stream = output is not None and capacity * per_sample > STREAM_BYTES
        self.file = RunFile(output, capacity, lay.n_elements, lay.nq) if stream else None
        self.samples = _Samples(min(capacity, STREAM_BLOCK) if stream else capacity)
        self.capacity, self.kept = capacity, 0
        self.series: dict[str, np.ndarray] = {}  # a streamed run's small series and checks,
        self.checks: dict[str, np.ndarray] = {}  # sized for the run: a few hundred bytes a sample
        self.p_max: np.ndarray | None = None
        self.append(t0, x, p0)

    @property
    def last_time(self) -> float:
        return self.samples.last_time

    def append(self, t: float, x, p):
        if self.samples.full:
            self._flush()
        self.samples.append(t, x, p)

    def _observed(self):
        """(times, the result's fields, checks) of the samples held."""
        times, states, p = self.samples.arrays(self.sim.p)
        derived, checks = self.sim._observed(times, states, p)
        return times, dict(zip("qva", states, strict=True)) | derived, checks

    def _flush(self):
        times, fields, checks = self._observed()
        assert self.file is not None
        self.file.append(fields)
        p_max = checks.pop("p_max")
        self.p_max = p_max if self.p_max is None else np.maximum(self.p_max, p_max)
        small = {k: w for k, w in fields.items() if k not in _STREAMED_FIELDS}
        rows = slice(self.kept, self.kept + len(times))
        for store, part in ((self.series, {"time": times} | small), (self.checks, checks)):
            for name, w in part.items():
                w = np.asarray(w)
                if name not in store:
                    store[name] = np.empty((self.capacity, *w.shape[1:]), w.dtype)
                store[name][rows] = w
        self.kept = rows.stop
        self.samples.clear()

    def result(self, status, message, dt, wall, stats, attrs) -> SimulationResult:
        """The run's result; its file written (a streamed run's: finished), rescued elsewhere
        if it cannot be (OutputError carrying the result)."""
        if self.file is None:
            times, fields, checks = self._observed()
            result = self.sim._result(
                times, fields, checks, status, message, dt, wall, stats, attrs
            )
            if self.output is not None:
                result.save(self.output)  # after the run: rescued if it cannot be written
            return result
        self._flush()
        small = {name: w[: self.kept] for name, w in self.series.items()}
        checks = {name: w[: self.kept] for name, w in self.checks.items()}
        times, checks["p_max"] = small.pop("time"), self.p_max
        sizes = self.file.sizes | {"time": len(times), "xyz": 3}
        unread = {  # what is in the file already: placeholders, never read nor touched
            key: np.empty([sizes[d] for d in dims]) for key, dims in STREAMED.values()
        }
        result = self.sim._result(
            times, small | unread, checks, status, message, dt, wall, stats, attrs
        )
        try:
            path = self.file.finish(result)
        except OSError as exc:
            path = self.file.rescue()
            result = dataclasses.replace(result, **mapped(path))
            raise OutputError(
                f"{self.output}: cannot write the results ({exc.strerror or exc}); they were "
                f"saved to {path}",
                result,
            ) from None
        return dataclasses.replace(result, **mapped(path))

    def discard(self):
        if self.file is not None:
            self.file.discard()


def resume(
    system: System,
    path: str | Path,
    *,
    duration: float | None = None,
    dt: float | None = None,
    output: str | Path | None = None,
    backend: str = "auto",
    progress: bool = False,
    throw: bool = True,
    tow_path: TowPath | None = None,
) -> SimulationResult:
    """Continue an interrupted run saved in `path` (marked incomplete) from its last sample
    to `duration` [s, default the scenario's], with the same step; writes `output` (default
    `path`) atomically with every sample, old and new. tow_path: default the scenario's."""
    import json

    from .results import load_result

    ds = load_result(path)
    saved = SimulationResult.from_dataset(ds)
    sc = system.scenario
    if saved.complete:
        raise InputError(f"{path}: the run is complete; nothing to resume")
    if json.loads(ds.attrs.get("scenario", "null")) != sc.model_dump(mode="json"):
        raise InputError(f"{path}: was run from a different scenario than {sc.name!r}")
    duration = duration or sc.simulation.duration
    if dt is not None and dt != float(saved.attrs["dt"]):
        raise InputError(
            f"{path}: was run with dt = {saved.attrs['dt']} s; it resumes with that step"
        )
    dt = float(saved.attrs["dt"])
    t_last = float(saved.time[-1])
    remaining = round((duration - t_last) / dt) * dt
    if remaining <= 0:
        raise InputError(f"{path}: already at t = {t_last} s >= duration {duration} s")
    initial = (saved.q[-1], saved.v[-1], saved.a[-1])
    later = simulate(
        system,
        tow_path,
        duration=remaining,
        dt=dt,
        backend=backend,
        initial=initial,
        t0=t_last,
        progress=progress,
        throw=False,
    )
    merged = saved.followed_by(later)
    merged.save(path if output is None else output)
    return merged.returned(throw)


def check_run(tow_path: TowPath, duration: float, dt: float, t0: float = 0.0) -> int:
    """The number of steps of a run, or an InputError before anything is built: duration
    and dt positive, a whole number of steps, and not beyond the end of a recorded path."""
    for name, value in (("duration", duration), ("dt", dt)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{name} = {value!r}: must be a number > 0 [s]")
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * max(duration, 1.0):
        raise InputError(
            f"duration = {duration:g} s is not a whole number of steps dt = {dt:g} s "
            f"({duration / dt:.4g}): choose a duration of n x dt"
        )
    end = tow_path.end_time
    if end is not None and t0 + duration > end * (1 + 1e-12) + 1e-9:
        raise InputError(
            f"the tow path ({tow_path.description}) ends at t = {end:g} s: a run to "
            f"t = {t0 + duration:g} s would extrapolate it; shorten the duration or extend "
            "the track"
        )
    return n_steps


def model_settings(scenario: Scenario) -> dict:
    """Every default and numerical setting that affects a number (docs/model.md §14), with
    the values a scenario's model and its solvers use: recorded in every result file."""
    cab = scenario.cable
    return {
        "drag_speed": cab.drag_speed,
        "compression": cab.compression,
        "slack_blend": cab.slack_blend,
        "quadrature": cab.quadrature,
        "damping_mass": cab.damping.mass,
        "damping_stiffness": cab.damping.stiffness,
        "flow_regularization": FLOW_REGULARIZATION,
        "seabed_blend": SEABED_BLEND,
        "rigid_link_stiffness_multiple": RIGID_LINK_STIFFNESS,
        "steady_tolerance": STEADY_TOLERANCE,
        "steady_max_iterations": STEADY_MAX_ITERATIONS,
        "yaw_anchor_stiffness": YAW_ANCHOR,
        "step_tolerance": STEP_TOLERANCE,
        "step_negligible": NEGLIGIBLE_STEP,
        "step_roundoff": ROUNDOFF,
        "stepper_refresh": THETA,
        "step_newton_iterations": NEWTON_ITERATIONS,
        "accept_factor": scenario.simulation.accept_factor,
        "pitch_limit_deg": math.degrees(PITCH_LIMIT),
        "sx_solver_elements": SX_SOLVER_ELEMENTS,
        "sx_codegen_elements": SX_CODEGEN_ELEMENTS,
        "auto_compile_work": AUTO_COMPILE_WORK,
        "auto_compile_elements": AUTO_COMPILE_ELEMENTS,
        "wave_variance_kept": VARIANCE_KEPT,
        "slack_fraction": SLACK_FRACTION,
        "snap_factor": SNAP_FACTOR,
    }


def steady_start(system: System, tow_path: TowPath, *, p=None, solver=None):
    """(q, v, a) a run starts from: the steady straight tow at the path's t = 0 position and
    velocity; when the path accelerates at t = 0 (a turn or a speed step right away), a is
    the consistent acceleration, not zero (docs/model.md §7.3)."""
    x0, v0, a0 = tow_path.state(0.0)
    res = solve_steady(system, v0, p=p, solver=solver, tow_point=x0, throw=False)
    if not res.ok:
        raise SimulationError(f"initial steady state: {res.message}", res)
    v = system.translation_velocity(v0)
    if np.any(a0 != 0):
        return res.q, v, consistent_acceleration(system, tow_path, res.q, v, 0.0, p)
    return res.q, v, np.zeros(system.nq)


def consistent_acceleration(system: System, tow_path: TowPath, q, v, t=0.0, p=None) -> np.ndarray:
    """The acceleration a with R(q, v, a, tow(t), p) = 0 (R is linear in a: one solve)."""
    tow = np.concatenate(tow_path.state(t))
    n = system.nq
    a = ca.MX.sym("a", n)
    R = system.residual(q, v, a, tow, system.parameters if p is None else p)
    f = ca.Function("accel", [a], [-ca.solve(ca.jacobian(R, a), R, "csparse")])
    try:
        return np.array(f(np.zeros(n))).ravel()
    except RuntimeError:  # a singular mass matrix: the body's Euler angles at pitch 90 deg
        lay, where = system.layout, ""
        if lay.is_rigid:  # the body's Euler angles: the last three of its coordinates
            roll, pitch = np.degrees(np.asarray(q)[lay.body_slice.stop - 3 :][:2])
            where = f" (body roll {roll:.1f}, pitch {pitch:.1f} deg)"
        raise SimulationError(
            f"t = {t:g} s: no consistent acceleration: the mass matrix is singular{where}"
        ) from None


class _Interrupt:
    """Ctrl-C (SIGINT) noted between chunks, so that the run stops cleanly at a sample
    (CasADi would otherwise swallow the signal inside its own calls)."""

    def __init__(self):
        self.requested = False
        self._previous = None
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._note)

    def _note(self, *_):
        self.requested = True

    def restore(self):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


def _evaluate(function, *args):
    """Outputs of a step or chunk Function as flat arrays; a linear solver that refuses a
    non-finite Jacobian (an exception inside CasADi) gives NaN outputs: a failed step."""
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # CasADi dumps the inputs there
            return [np.array(w).ravel() for w in function(*args)]
    except RuntimeError:
        return [np.full(function.size1_out(i), np.nan) for i in range(function.n_out())]


def compiles_tow_path(tow_path: TowPath) -> bool:
    """Whether the compiled backend compiles the tow path too (LONG_TOW_PATH)."""
    return _instructions(tow_path.function) > LONG_TOW_PATH


def _instructions(function: ca.Function) -> int:
    """A Function's SX instruction count (an MX one counts as long)."""
    try:
        return int(function.n_instructions()) if function.is_a("SXFunction") else 10**9
    except RuntimeError:
        return 10**9


def _progress(duration, enabled):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=duration, unit="s", desc="simulated", mininterval=1.0, leave=True)


def _drum_warnings(winch, limits: tuple[float, float], length: np.ndarray) -> list[str]:
    """A tension winch that came into the slow-down zone before a drum limit (docs/model.md
    §7.5) stopped holding its tension there: say so."""
    zone = 4 * winch.max_rate**2 / winch.max_acceleration
    out = []
    for name, limit, reached in zip(
        ("min_length", "max_length"), limits, (length.min(), length.max()), strict=True
    ):
        if abs(reached - limit) < zone:
            out.append(
                f"the tension winch ran into its {name} {limit:g} m (reached {reached:.1f} m, "
                f"inside its {zone:g} m slow-down zone): it stopped following the tension there"
            )
    return out


def auto_backend(
    system: System, tow_path: TowPath, integrator, n_steps: int, scheduled: bool = False
) -> str:
    """backend="auto"'s choice (docs/model.md §7.4): "vm" for a run with a schedule (its
    steps run one by one in the VM on either backend, `Simulator.run`); else "compiled" for
    models up to AUTO_COMPILE_ELEMENTS elements when a C compiler is found, and the run has
    at least AUTO_COMPILE_WORK element-steps or nothing to compile (its stepper in the
    cache, its tow path short enough for the VM); else "vm"."""
    if scheduled or system.layout.n_elements > AUTO_COMPILE_ELEMENTS or not find_compiler():
        return "vm"
    if n_steps * system.layout.n_elements >= AUTO_COMPILE_WORK:
        return "compiled"
    nothing_to_compile = not compiles_tow_path(tow_path) and is_cached(
        system, integrator, expand_for(system)
    )
    return "compiled" if nothing_to_compile else "vm"


def simulate(
    system: System,
    tow_path: TowPath | None = None,
    *,
    duration: float | None = None,
    dt: float | None = None,
    integrator: Newmark | GeneralizedAlpha | None = None,
    output_every: int | None = None,
    backend: str = "auto",
    p: np.ndarray | None = None,
    initial=None,
    max_halvings: int | None = None,
    accept_factor: float | None = None,
    progress: bool = False,
    output: str | Path | None = None,
    t0: float = 0.0,
    schedule=None,
    throw: bool = True,
) -> SimulationResult:
    """Simulate a built system; every setting left None comes from its scenario's
    [simulation] table (duration, dt [s], integrator, output_every [steps], max_halvings,
    accept_factor).

    tow_path: the ship's tow point (default: the scenario's [tow]); integrator:
    Newmark(beta, gamma) or GeneralizedAlpha(rho_inf); backend "vm", "compiled" (alias "c")
    or "auto" (`auto_backend`: compiled for long runs, or when nothing is left to compile,
    of models up to AUTO_COMPILE_ELEMENTS elements when a C compiler is found); p:
    parameters (default the scenario's); initial, output, t0, schedule, throw: see
    `Simulator.run`.
    """
    sc = system.scenario
    settings = sc.simulation
    duration = settings.duration if duration is None else duration
    dt = settings.dt if dt is None else dt
    tow_path = tow_path or scenario_tow_path(sc)
    n_steps = check_run(tow_path, duration, dt, t0)  # before anything is built or compiled
    backend = "compiled" if backend == "c" else backend
    integrator = integrator or integrator_from(settings)
    if backend == "auto":
        backend = auto_backend(system, tow_path, integrator, n_steps, schedule is not None)
    sim = Simulator(
        system,
        tow_path,
        integrator=integrator,
        output_every=settings.output_every if output_every is None else output_every,
        p=p,
        backend=backend,
        accept_factor=settings.accept_factor if accept_factor is None else accept_factor,
        parameter_path=None if schedule is not None else parameter_path(system, p),
    )
    attrs = {
        "scenario": sc.model_dump(mode="json"),
        "scenario_name": sc.name,
        "model_settings": model_settings(sc),
    }
    halvings = settings.max_halvings if max_halvings is None else max_halvings
    return sim.run(
        duration,
        dt,
        initial=initial,
        max_halvings=halvings,
        progress=progress,
        output=output,
        t0=t0,
        attrs=attrs,
        schedule=schedule,
        throw=throw,
    )
