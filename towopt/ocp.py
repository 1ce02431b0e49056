"""Ship-manoeuvre optimal control on the full cable-body dynamics, solved with IPOPT.

Declare, transcribe, solve (docs/model.md §10.3): a `DecisionVector` owns the NLP's unknowns
(named blocks, their bounds and initial guess), `transcribe` writes the dynamics on the N+1
nodes with the simulator's own Newmark update, the problem kind (a `Problem`: `UTurn`,
`Corridor`, `DepthChange`, `Winch`, `Replay`; docs/model.md §10.4) adds its bounds,
constraints and objective, and `optimize` hands the NLP to IPOPT (exact Hessian from CasADi,
warm start from a simulation of the kind's feasible manoeuvre).
"""

import contextlib
import ctypes
import dataclasses
import math
import os
import platform
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import reduce
from itertools import pairwise
from operator import mul
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import casadi as ca
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .body import PITCH_LIMIT
from .compile import (
    cached_library,
    find_compiler,
    generate_source,
    library_for,
    package_digest,
)
from .errors import InputError, OptimizationError, Solved, Status, SteadyError
from .frames import KNOT
from .integrators import Newmark, newmark_update
from .sea import ENVIRONMENT_PARAMETERS
from .simulation import Simulator, simulate
from .steady import SteadyResult, SteadySolver, solve_steady, solve_steady_turn
from .system import OBSERVED, System, seabed, structure_key
from .towpath import Leg, TowPath, legs_path, sampled_path, start_velocity


@dataclass(frozen=True)
class ShipLimits:
    speed_min: float = 2.0 * KNOT  # [m/s]
    speed_max: float = 15.0 * KNOT  # [m/s]
    turn_rate_max: float = math.radians(1.0)  # [rad/s]
    acceleration_max: float = 0.05  # |dU/dt| [m/s^2]
    turn_acceleration_max: float = math.radians(0.05)  # |dr/dt| [rad/s^2]


class DecisionVector:
    """The NLP's unknowns x: blocks in declaration order, each a CasADi MX of `rows` x
    `nodes` (or a 1 x 1 scalar) stored column-major (node by node) in x, with its lower and
    upper bounds (IPOPT's simple bounds lbx, ubx) and initial guess."""

    def __init__(self, nodes: int):
        self.nodes = nodes
        self.symbols: dict[str, ca.MX] = {}
        self._lower: dict[str, np.ndarray] = {}  # [rows, columns] per block
        self._upper: dict[str, np.ndarray] = {}
        self._guess: dict[str, np.ndarray] = {}
        self._scalars: set[str] = set()
        self._nodal: set[str] = set()

    def _declare(self, name: str, rows: int, columns: int) -> ca.MX:
        sym = ca.MX.sym(name, rows, columns)
        self.symbols[name] = sym
        self._lower[name] = np.full((rows, columns), -np.inf)
        self._upper[name] = np.full((rows, columns), np.inf)
        self._guess[name] = np.zeros((rows, columns))
        return sym

    def scalar(self, name: str, lower=-np.inf, upper=np.inf, guess=0.0) -> ca.MX:
        """A scalar unknown (e.g. the duration T)."""
        sym = self._declare(name, 1, 1)
        self._scalars.add(name)
        self.bound(name, lower, upper)
        self._guess[name][:] = guess
        return sym

    def column(self, name: str, rows: int, guess) -> ca.MX:
        """`rows` unknowns not tied to a node (e.g. a steady state), unbounded."""
        sym = self._declare(name, rows, 1)
        self._guess[name][:, 0] = guess
        return sym

    def nodal(self, name: str, rows: int) -> ca.MX:
        """`rows` unknowns at every node: a rows x nodes MX, unbounded, guess 0."""
        self._nodal.add(name)
        return self._declare(name, rows, self.nodes)

    def bound(self, name: str, lower=-np.inf, upper=np.inf, *, row=None, node=None):
        """Bound a whole block, one row (at every node, or at `node`: an index or slice),
        or one node's column. Values broadcast node-major, as `unpack` returns the block:
        one per row, or [nodes, rows]."""
        at = (slice(None) if node is None else node, slice(None) if row is None else row)
        self._lower[name].T[at] = lower
        self._upper[name].T[at] = upper

    def fix(self, name: str, value, *, row=None, node=None):
        """lower = upper = value, on what `bound` would bound."""
        self.bound(name, value, value, row=row, node=node)

    def is_fixed(self, name: str) -> bool:
        """Whether every unknown of a block is fixed (lower = upper)."""
        return bool(np.all(self._lower[name] == self._upper[name]))

    def guess(self, name: str, values):
        """The initial guess of a block, node-major: one per row, or [nodes, rows]."""
        self._guess[name].T[:] = values

    def guess_shifted(self, solution, nodes: int):
        """The guess from a solution vector `nodes` nodes on (a receding horizon's next
        start): every nodal block shifted, its last node repeated; the rest as solved."""
        for name, values in self.unpack(solution).items():
            if name in self._nodal:
                values = np.vstack([values[nodes:], np.repeat(values[-1:], nodes, axis=0)])
            self._guess[name].T[:] = values

    def _stack(self, parts: dict[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([parts[name].ravel(order="F") for name in self.symbols])

    @property
    def x(self) -> ca.MX:
        return ca.vertcat(*(ca.vec(s) for s in self.symbols.values()))

    @property
    def size(self) -> int:
        return sum(s.numel() for s in self.symbols.values())

    @property
    def lbx(self) -> np.ndarray:
        return self._stack(self._lower)

    @property
    def ubx(self) -> np.ndarray:
        return self._stack(self._upper)

    @property
    def x0(self) -> np.ndarray:
        return self._stack(self._guess)

    def unpack(self, x) -> dict[str, Any]:
        """A solution vector as named arrays: [nodes, rows] per nodal block, float scalars."""
        x, out, start = np.asarray(x, float).ravel(), {}, 0
        for name, sym in self.symbols.items():
            rows, columns = sym.shape
            part = x[start : start + rows * columns].reshape(columns, rows)
            out[name] = float(part[0, 0]) if name in self._scalars else part
            start += rows * columns
        return out


@dataclass
class Transcription:
    """The NLP being written (docs/model.md §10.3): the unknowns `x` and their blocks (`T`
    [s]; per node `q`, `v`, `a`; `ship` X, Y [m], heading [rad]; `controls` U [m/s],
    r [rad/s]; `tow_acceleration` horizontal [m/s^2]; `winch` top-section length [m], payout
    rate [m/s]), the constraints g so far, the objective f, and the start: the steady tow at
    speed `U0` [m/s], body depth `z0` [m], top-section length `length0` [m]."""

    x: DecisionVector
    T: ca.MX
    q: ca.MX
    v: ca.MX
    a: ca.MX
    ship: ca.MX
    controls: ca.MX
    tow_acceleration: ca.MX
    winch: ca.MX
    U0: float
    z0: float
    length0: float
    x_index: int  # the rows of q of the body's (CG or end node) global X [m]
    depth_index: int  # and depth Z [m], + down
    tow_point_force: ca.MX = field(default_factory=ca.MX)  # [3 x N+1] N, on the tow point
    residual: ca.Function | None = None  # the model's R(q, v, a, tow, p) (System.residual_sx)
    translation: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # E [nq, 3]
    p_end: ca.MX = field(default_factory=ca.MX)  # the parameters at the last node
    bed: Callable[[Any], Any] | None = None  # the scenario's seabed depth [m] at global X
    nodal: tuple[int, ca.Function, ca.MX, np.ndarray] | None = None  # R = 0 at nodes 1..N:
    # its index in g, the node's Function, each node's unknowns it takes [nz, N], and the
    # parameters p (`_node_residual`)
    structure: str = ""  # the model's structure (`system.structure_key`): compile cache key
    g: list = field(default_factory=list)
    lbg: list = field(default_factory=list)
    ubg: list = field(default_factory=list)
    f: ca.MX | None = None
    _expanded: dict | None = None
    _structured: dict = field(default_factory=dict)

    @property
    def h(self) -> ca.MX:
        return self.T / (self.x.nodes - 1)  # [s]

    @property
    def steady_end(self) -> ca.MX:
        """The steady straight tow at the final speed and course (`Manoeuvre`): q [nq]."""
        return self.x.symbols["steady_end"]

    @property
    def depth(self) -> ca.MX:
        return self.q[self.depth_index, :]  # body depth [m], + down

    @property
    def body_x(self) -> ca.MX:
        return self.q[self.x_index, :]  # body (CG or end node) global X [m]

    def functions(self, expand: bool = False) -> dict[str, Any]:
        """The NLP as nlpsol takes it: x, f, g, in MX or (expand) SX, expanded once."""
        if not expand:
            return {"x": self.x.x, "f": self.f, "g": ca.vertcat(*self.g)}
        if self._expanded is None:
            x = self.x.x
            outputs: list[Any] = [self.f, ca.vertcat(*self.g)]
            f = ca.Function("nlp", [x], outputs).expand()
            xs = ca.SX.sym("x", x.numel())
            self._expanded = dict(zip("xfg", (xs, *f(xs)), strict=True))
        return self._expanded

    def derivatives(self, compiled: bool = False) -> dict[str, ca.Function]:
        """`structured_derivatives` of the NLP, built once for each `compiled` (solvers
        built again, e.g. for a second barrier strategy, reuse them)."""
        if compiled not in self._structured:
            self._structured[compiled] = structured_derivatives(self, compiled)
        return self._structured[compiled]

    @property
    def bounds(self) -> dict[str, np.ndarray]:
        """IPOPT's lbx, ubx, lbg, ubg as they stand."""
        x = self.x
        return {"lbx": x.lbx, "ubx": x.ubx, "lbg": np.array(self.lbg), "ubg": np.array(self.ubg)}

    def subject_to(self, expr, lower=0.0, upper=0.0):
        """lower <= expr <= upper, elementwise (bounds broadcast over the elements)."""
        expr = ca.vec(expr)
        self.g.append(expr)
        self.lbg += np.broadcast_to(lower, expr.numel()).tolist()
        self.ubg += np.broadcast_to(upper, expr.numel()).tolist()


RATE_WEIGHT = 1e-3
"""The default weight [-] (`Problem.rate_weight`, a problem file's `rate_weight`) of the
squared control rates (dU/dt / acceleration_max, dr/dt / turn_acceleration_max) integrated
over the manoeuvre, added to T in the fastest kinds: it keeps the speed from switching
between its acceleration limits at every node (a gain of the grid, not of the ship), at a
cost in T of at most 2 RATE_WEIGHT T (docs/model.md §10.4)."""


@dataclass(kw_only=True)
class Problem:
    """What to optimize (docs/model.md §10.4): a kind's settings, its warm-start manoeuvre,
    bounds, constraints and objective (default: the fastest, min T + the rate penalty,
    `rate_weight`). `intervals` N."""

    kind: ClassVar[str]
    intervals: int = 100
    limits: ShipLimits = field(default_factory=ShipLimits)
    max_tension: float | None = None  # [N] bound on the cable's pull at the tow point
    rate_weight: float = RATE_WEIGHT  # [-] of the rate penalty in the fastest kinds' objective

    def warm_start(
        self, U0: float, steady_at: Callable[..., SteadyResult]
    ) -> tuple[float, TowPath]:
        """A feasible manoeuvre from the straight tow at U0 [m/s]: (duration [s], path);
        steady_at(U, rate=0): the steady tow at speed U [m/s], straight or turning at
        `rate` [rad/s] (+ starboard)."""
        raise NotImplementedError

    def bound(self, nlp: Transcription):
        """Bounds beyond the ship limits (node 0 is fixed to the start afterwards)."""

    def constrain(self, nlp: Transcription):
        """The kind's own constraints, by nlp.subject_to."""

    def objective(self, nlp: Transcription) -> ca.MX:
        """T plus `rate_weight` x the squared control rates, each over its limit, integrated
        (docs/model.md §10.4)."""
        lim = self.limits
        scale = ca.DM([lim.acceleration_max, lim.turn_acceleration_max])
        rates = ca.diff(nlp.controls, 1, 1) / nlp.h / scale
        return nlp.T + self.rate_weight * nlp.h * ca.sumsqr(rates)


@dataclass(kw_only=True)
class Manoeuvre(Problem):
    """A manoeuvre that ends in a new steady straight tow (docs/model.md §10.4): at the last
    node no turn and no tow-point acceleration, and every node of the cable and the body within
    `settle_distance` [m] of its place in the steady tow at the final speed and course,
    moving within `settle_rate` [m/s] of that tow's velocity."""

    settle_distance: float = 0.5
    settle_rate: float = 0.05
    turns: ClassVar[bool] = True  # False: the kind fixes the turn rate at 0 already
    steady_end_guess: ClassVar[bool] = True  # False: guess the end by the warm start's own

    def constrain(self, nlp):
        """No turn and no tow-point acceleration at the last node; the steady tow at the final speed
        and course (unknowns `steady_end`, solving R = 0); the whole system near it."""
        ship, psi, U = nlp.ship[:, -1], nlp.ship[2, -1], nlp.controls[0, -1]
        if self.turns:  # (a kind that never turns has these already)
            nlp.subject_to(nlp.controls[1, -1])
            nlp.subject_to(nlp.tow_acceleration[1, -1])
        nlp.subject_to(nlp.tow_acceleration[0, -1])
        course = ca.vertcat(ca.cos(psi), ca.sin(psi), 0)
        tow = ca.vertcat(ship[0], ship[1], 0, U * course, ca.MX.zeros(3))
        steady = nlp.steady_end
        still = nlp.translation @ (U * course)  # the whole system translating with the ship
        assert nlp.residual is not None
        nlp.subject_to(nlp.residual(steady, still, ca.MX.zeros(steady.shape), tow, nlp.p_end))
        rows = np.flatnonzero(nlp.translation.any(axis=1))  # the position rows of q
        d, r = self.settle_distance, self.settle_rate
        nlp.subject_to((nlp.q[:, -1] - steady)[rows], -d, d)
        nlp.subject_to((nlp.v[:, -1] - still)[rows], -r, r)


@dataclass(kw_only=True)
class UTurn(Manoeuvre):
    """The fastest heading change of `heading_change` [rad] with the body depth within
    +- `depth_band` [m] of its start throughout, ending in the new steady tow (`Manoeuvre`)."""

    kind: ClassVar[str] = "uturn"
    heading_change: float = math.pi
    depth_band: float = 5.0

    def warm_start(self, U0, steady_at):
        """30 s straight, a turn at half the top rate at `turn_speed`, then straight on at
        U0 (docs/model.md §10.3)."""
        if self.max_tension is not None:
            self._check_end_pull(U0, steady_at)
        rate = 0.5 * self.limits.turn_rate_max
        speed = self.turn_speed(U0, rate, steady_at)
        radius = speed / rate
        legs = [Leg(U0 * 30.0), Leg(radius * self.heading_change, radius, 1, speed)]
        settle = 60.0
        if speed != U0:  # back to U0 (a 30 s ramp) once round
            legs.append(Leg(U0 * 60.0, speed=U0))
            settle += 30.0
        return self.heading_change / rate + settle, legs_path(legs, U0, 0.0, 30.0)

    def turn_speed(self, U0, rate, steady_at) -> float:
        """The warm start's speed [m/s] in its turn at `rate` [rad/s]: U0, unless U0's
        steady turn sinks the body below the depth band (of the straight tow's depth at
        U0); then the holding speed, whose steady turn has the body at that depth (a turn
        sinks the body and speed raises it), at most the top speed. U0 when no steady turn
        is found."""
        from scipy.optimize import brentq  # here: scipy is slow to import

        top = self.limits.speed_max
        try:
            z0 = steady_at(U0).depth

            def sinking(U):
                return steady_at(U, rate).depth - z0

            if sinking(U0) <= self.depth_band:
                return U0
            if sinking(top) >= 0:
                return top
            return brentq(sinking, U0, top, xtol=1e-3)
        except SteadyError:  # no steady turn to judge by: the speed unchanged
            return U0

    def _check_end_pull(self, U0, steady_at):
        """Refuse a `max_tension` below every steady tow the turn may end in (IPOPT would run
        its iterations out): that tow has its body in the band, so (the body sinking as the
        tow slows, the pull growing with speed) it is no slower than the tow whose body is
        `depth_band` deeper, or than `speed_min`, and pulls at least as much as that one."""
        from scipy.optimize import brentq  # here: scipy is slow to import

        lim = self.limits
        try:
            goal = steady_at(U0).depth + self.depth_band
            slowest, tow = lim.speed_min, steady_at(lim.speed_min)
            if tow.depth > goal:  # below the band at the least speed: where it leaves it
                slowest = brentq(lambda U: steady_at(U).depth - goal, slowest, U0, xtol=1e-3)
                tow = steady_at(slowest)
            pull = tow.tension_tow_point
        except SteadyError:  # no steady tow to judge by: IPOPT decides
            return
        assert self.max_tension is not None
        if pull > self.max_tension:
            raise InputError(
                f"max_tension {self.max_tension:g} N: every steady tow with the body in the "
                f"depth band pulls at least {pull:.0f} N (at {slowest / KNOT:.2f} kn), so no "
                "U-turn can end in one"
            )

    def constrain(self, nlp):
        super().constrain(nlp)
        nlp.subject_to(nlp.depth - nlp.z0, -self.depth_band, self.depth_band)
        # and once settled: the new steady tow's depth in the band too
        nlp.subject_to(nlp.steady_end[nlp.depth_index] - nlp.z0, -self.depth_band, self.depth_band)
        nlp.subject_to(nlp.ship[2, -1] - self.heading_change)


@dataclass(kw_only=True)
class Corridor(UTurn):
    """A `UTurn` whose body stays at global X <= `corridor_x` [m] (the ship starts at X = 0
    heading +X)."""

    kind: ClassVar[str] = "corridor"
    corridor_x: float = 1000.0
    steady_end_guess: ClassVar[bool] = False  # (544 IPOPT iterations from it, not 140: §10.3)

    def constrain(self, nlp):
        super().constrain(nlp)
        nlp.subject_to(nlp.body_x, -np.inf, self.corridor_x)


@dataclass(kw_only=True)
class DepthChange(Manoeuvre):
    """The fastest change of the body depth by `depth_change` [m] (+ deeper) by speed alone,
    ending in the steady tow at the new depth (`Manoeuvre`)."""

    kind: ClassVar[str] = "depth"
    turns: ClassVar[bool] = False
    depth_change: float = 20.0

    def warm_start(self, U0, steady_at):  # a ramp to the speed of the new depth, and on
        from scipy.optimize import brentq  # here: scipy is slow to import

        lim = self.limits
        extreme = lim.speed_min if self.depth_change > 0 else lim.speed_max
        goal = steady_at(U0).depth + self.depth_change
        reach = steady_at(extreme).depth
        if (reach - goal) * self.depth_change < 0:  # no plan can end in a steady tow there
            raise InputError(
                f"depth_change {self.depth_change:g} m: the steady tow reaches only "
                f"{reach - goal + self.depth_change:+.1f} m at {extreme / KNOT:g} kn, the "
                f"speed limit"
            )
        target = brentq(lambda U: steady_at(U).depth - goal, extreme, U0, xtol=1e-3)
        pull = steady_at(target).tension_tow_point
        if self.max_tension is not None and pull > self.max_tension:
            raise InputError(
                f"max_tension {self.max_tension:g} N: the steady tow at the new depth pulls "
                f"{pull:.0f} N (at {target / KNOT:.2f} kn), so no plan can end in it"
            )
        ramp = abs(target - U0) / (0.5 * lim.acceleration_max)
        return ramp + 120.0, legs_path([Leg(1e6)], U0, 0.0, ramp, speed_changes=((0.0, target),))

    def bound(self, nlp):
        nlp.x.fix("controls", 0.0, row=1)  # r = 0

    def constrain(self, nlp):
        super().constrain(nlp)
        nlp.subject_to(nlp.depth[-1] - nlp.z0 - self.depth_change)
        nlp.subject_to(nlp.steady_end[nlp.depth_index] - nlp.z0 - self.depth_change)


@dataclass(kw_only=True)
class Winch(Problem):
    """Follow the seabed at `altitude` [m] above it, never closer than `clearance` [m], for
    `duration` [s] straight on at the start speed (or a free speed, `optimize_speed`), by
    paying out the top section (length within `length_bounds` [m], |rate| <= `payout_max`
    [m/s]). The seabed: the scenario's (docs/model.md §2.8) when it has one, else
    `seabed_depth` [m] minus Gaussian `hills` (x [m], height [m], width [m]) along global X."""

    kind: ClassVar[str] = "winch"
    duration: float = 600.0
    seabed_depth: float = 350.0
    hills: tuple[tuple[float, float, float], ...] = ((1500.0, 80.0, 300.0),)
    altitude: float = 30.0
    clearance: float = 15.0
    payout_max: float = 1.0
    length_bounds: tuple[float, float] = (50.0, 1000.0)
    optimize_speed: bool = False
    clearance_penalty: float | None = None  # None: hard; else w [m], see `constrain`

    def seabed(self, x):
        """Seabed depth [m] under global X = x [m] (numbers or CasADi symbols)."""
        exp = np.exp if isinstance(x, float | np.ndarray) else ca.exp
        z = self.seabed_depth
        for xc, height, width in self.hills:
            z = z - height * exp(-(((x - xc) / width) ** 2))
        return z

    def warm_start(self, U0, steady_at):  # straight on at constant length
        return self.duration, legs_path([Leg(1e6)], U0, 0.0, 30.0)

    def bound(self, nlp):
        x = nlp.x
        x.fix("T", self.duration)
        x.fix("controls", 0.0, row=1)
        if not self.optimize_speed:
            x.fix("controls", nlp.U0, row=0)
        x.bound("winch", *self.length_bounds, row=0)
        x.bound("winch", -self.payout_max, self.payout_max, row=1)

        x.scalar("depth_trim", 0.0, 0.0)  # 0 in a plan; a receding horizon's integral action
        if self.clearance_penalty is not None:
            x.nodal("clearance_slack", 1)
            x.bound("clearance_slack", 0.0, np.inf)

    def constrain(self, nlp):
        """The body at least `clearance` [m] above the seabed; with a `clearance_penalty` w
        [m], closer by a slack s_k >= 0 at a cost w h sum(s_k) in the objective: an exact
        penalty, so the hard constraint's optimum whenever that is feasible and w exceeds
        its multiplier (a receding horizon whose model cannot keep the clearance from a
        measured state still has a solution)."""
        seabed = nlp.bed or self.seabed  # the scenario's seabed, if it has one
        slack = nlp.x.symbols.get("clearance_slack", 0.0)
        nlp.subject_to(seabed(nlp.body_x) - nlp.depth + slack, self.clearance, np.inf)

    def objective(self, nlp):
        """The squared miss of the target depth (seabed - altitude + `depth_trim` [m], + deeper:
        0 but in `control.ModelPredictiveController`) integrated in time, plus 10 x the
        squared payout rate integrated (docs/model.md §10.4)."""
        seabed = nlp.bed or self.seabed
        trim = nlp.x.symbols["depth_trim"]
        miss = nlp.depth - (seabed(nlp.body_x) - self.altitude + trim)
        f = nlp.h * ca.sumsqr(miss) + 10.0 * nlp.h * ca.sumsqr(nlp.winch[1, :])
        if self.clearance_penalty is not None:
            f += self.clearance_penalty * nlp.h * ca.sum2(nlp.x.symbols["clearance_slack"])
        return f


@dataclass(kw_only=True)
class Replay(Problem):
    """No freedom: `controls` (U [m/s], r [rad/s] at the N+1 nodes; row 0 must be the start,
    U0 and 0) for `duration` [s]; the transcription must then reproduce a simulation."""

    kind: ClassVar[str] = "replay"
    controls: np.ndarray
    duration: float

    def warm_start(self, U0, steady_at):
        return self.duration, _controls_path(self.controls, self.duration)

    def bound(self, nlp):
        nlp.x.fix("T", self.duration)
        nlp.x.fix("controls", self.controls)


KINDS: dict[str, type[Problem]] = {k.kind: k for k in (UTurn, Corridor, DepthChange, Winch)}


@dataclass
class OCPResult(Solved):
    """An optimal control solution (or IPOPT's last iterate: see `status`, `message`) at the
    N+1 nodes; positions global [m], the ship starting at the origin heading +X."""

    error: ClassVar[type[OptimizationError]] = OptimizationError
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
    tension_tow_point: np.ndarray  # [N+1] N, |the cable's pull on the tow point|
    final_time: float  # [s]
    objective: float  # the kind's at the solution (T + the rate penalty [s], the fastest)
    status: Status  # SUCCESS when IPOPT reports success, else NOT_SOLVED
    message: str  # e.g. "IPOPT: Maximum_Iterations_Exceeded after 300 iterations"
    ipopt_status: str  # IPOPT's own return status
    iterations: int
    wall_time: float  # [s], IPOPT alone
    n_variables: int
    n_constraints: int
    warnings: list[str] = field(default_factory=list)
    backend: str = "vm"  # where the node derivatives were evaluated: "vm" or "compiled"


class ProblemFile(BaseModel):
    """An optimal control problem file (TOML): the scenario, the problem and the limits."""

    model_config = ConfigDict(extra="forbid", strict=True)
    scenario: str
    """The scenario file, relative to the problem file."""
    kind: Literal["uturn", "corridor", "depth", "winch"] = "uturn"
    """The problem: `uturn` (fastest U-turn), `corridor` (turn inside a corridor), `depth`
    (fastest depth change) or `winch` (terrain following with the winch)."""
    intervals: Annotated[int, Field(ge=2, le=2000)] = 100
    """Time intervals of the transcription [-]."""
    heading_change_deg: Annotated[float, Field(gt=0, le=720)] = 180.0
    """Heading change of a U-turn [deg]."""
    depth_band: Annotated[float, Field(gt=0)] = 2.0
    """Half-width of the depth band the body keeps [m]."""
    depth_change: float = 20.0
    """Depth change to make [m], + deeper (depth)."""
    speed_min_knots: Annotated[float, Field(gt=0)] = 2.0
    """Least ship speed [kn]."""
    speed_max_knots: Annotated[float, Field(gt=0)] = 15.0
    """Greatest ship speed [kn]."""
    turn_rate_max_deg_s: Annotated[float, Field(gt=0)] = 1.0
    """Greatest turn rate [deg/s]."""
    acceleration_max: Annotated[float, Field(gt=0)] = 0.05
    """Greatest ship acceleration |dU/dt| [m/s^2]."""
    turn_acceleration_max_deg_s2: Annotated[float, Field(gt=0)] = 0.05
    """Greatest turn acceleration [deg/s^2]."""
    duration: Annotated[float, Field(gt=0)] = 600.0
    """Planning horizon [s] (winch)."""
    seabed_depth: Annotated[float, Field(gt=0)] = 350.0
    """Depth of the seabed away from the hills [m] (winch; the scenario's [environment.seabed]
    instead, when it has one)."""
    hills: list[Annotated[list[float], Field(min_length=3, max_length=3)]] = [[1500.0, 80.0, 300.0]]
    """Gaussian hills on the seabed, each three numbers: x [m], height [m], width [m] (winch;
    not with a scenario's [environment.seabed])."""
    altitude: Annotated[float, Field(gt=0)] = 30.0
    """Target height of the body above the seabed [m] (winch)."""
    clearance: Annotated[float, Field(gt=0)] = 15.0
    """Least height of the body above the seabed [m] (winch)."""
    payout_max: Annotated[float, Field(gt=0)] = 1.0
    """Greatest winch rate [m/s] (winch)."""
    length_min: Annotated[float, Field(gt=0)] = 50.0
    """Least top-section length [m] (winch)."""
    length_max: Annotated[float, Field(gt=0)] = 1000.0
    """Greatest top-section length [m] (winch)."""
    optimize_speed: bool = False
    """Also optimize the ship's speed (winch)."""
    max_tension: Annotated[float, Field(gt=0)] | None = None
    """Bound on the cable's pull at the tow point [N]."""
    corridor_x: float = 1000.0
    """The body's global X stays below this [m] (corridor)."""
    settle_distance: Annotated[float, Field(gt=0)] = 0.5
    """How near every node and the body end to their places in the steady tow at the final
    speed and course [m] (uturn, corridor, depth)."""
    settle_rate: Annotated[float, Field(gt=0)] = 0.05
    """How near their velocities end to that steady tow's [m/s] (uturn, corridor, depth)."""
    rate_weight: Annotated[float, Field(ge=0, le=1)] = RATE_WEIGHT
    """Weight of the squared control rates, each over its limit, integrated and added to T
    [-] (uturn, corridor, depth; docs/model.md §10.4): 0 is the fastest alone, whose speed
    can switch between its acceleration limits at every node; it costs at most 2 x the
    weight x T."""


def load_problem(path) -> tuple[ProblemFile, Problem]:
    """Read a problem file: (the file, its kind's Problem, taking the settings it has);
    ScenarioError names the field on bad input."""
    from .scenario import read_toml, validated

    spec = validated(ProblemFile, read_toml(path, "scenario and kind"), str(path))
    settings = {
        "intervals": spec.intervals,
        "limits": ShipLimits(
            spec.speed_min_knots * KNOT,
            spec.speed_max_knots * KNOT,
            math.radians(spec.turn_rate_max_deg_s),
            spec.acceleration_max,
            math.radians(spec.turn_acceleration_max_deg_s2),
        ),
        "heading_change": math.radians(spec.heading_change_deg),
        "hills": tuple(tuple(h) for h in spec.hills),
        "length_bounds": (spec.length_min, spec.length_max),
    }
    settings |= spec.model_dump(exclude=set(settings) | {"scenario", "kind"})
    kind = KINDS[spec.kind]
    names = {f.name for f in dataclasses.fields(kind)}
    return spec, kind(**{k: v for k, v in settings.items() if k in names})


def _trapezoid(y, h, *rate):
    """y_{k+1} - y_k - h/2 (rate_k + rate_{k+1}) along a row of nodes, the rate the product
    of the `rate` rows."""
    return (
        y[1:]
        - y[:-1]
        - h / 2 * (reduce(mul, (f[:-1] for f in rate)) + reduce(mul, (f[1:] for f in rate)))
    )


def _tow_and_parameters(system: System, p: Iterable[Any], S, C, W, L):
    """(tow point state [9, nodes], parameters [n_p, nodes]) from the ship's position and
    heading S, controls C (U, r), horizontal tow-point acceleration W and winch L (the top
    section's length and payout rate, the winch of runs: docs/model.md §7.5); MX or SX; p:
    the parameters, numbers or SX scalars."""
    U, psi = C[0, :], S[2, :]
    zero = 0 * U
    tow = ca.vertcat(
        S[0, :], S[1, :], zero, U * ca.cos(psi), U * ca.sin(psi), zero, W[0, :], W[1, :], zero
    )
    i_len = system.parameter_index("cable.sections.0.length")
    i_rate = system.parameter_index("cable.payout_rate")
    rows: list[Any] = [value + zero for value in p]
    rows[i_len], rows[i_rate] = L[0, :], L[1, :]
    return tow, ca.vertcat(*rows)


def _node_residual(system: System) -> ca.Function:
    """R at one node (SX) of that node's unknowns z = (q, v, a, ship, controls,
    tow_acceleration, winch) and the parameters p: a small Function whose own derivatives
    `structured_derivatives` maps over the nodes."""
    n = system.nq
    z, p = ca.SX.sym("z", 3 * n + 9), ca.SX.sym("p", system.parameters.size)
    q, v, a = z[:n], z[n : 2 * n], z[2 * n : 3 * n]
    S, C, W, L = z[3 * n : 3 * n + 3], z[3 * n + 3 : 3 * n + 5], z[-4:-2], z[-2:]
    tow, P = _tow_and_parameters(system, ca.vertsplit(p), S, C, W, L)
    return ca.Function("node_residual", [z, p], [system.residual_sx(q, v, a, tow, P)])


def transcribe(system: System, problem: Problem, p: np.ndarray) -> Transcription:
    """The NLP of `problem` from the steady straight tow at the scenario's start speed
    (docs/model.md §10.3): unknowns, Newmark dynamics, ship kinematics, limits, the kind's
    own bounds, constraints and objective (stored as nlp.f), node 0 fixed to the start."""
    N, n, lim = problem.intervals, system.nq, problem.limits
    ix, iz = system.layout.body_position_index, system.layout.body_depth_index
    if ix is None or iz is None:
        raise InputError("an anchored cable tows nothing: no ship manoeuvre to optimize")
    U0 = float(np.linalg.norm(start_velocity(system.scenario)))
    solver = SteadySolver(system)  # every steady tow below: one build of its Functions
    steady = solve_steady(system, [U0, 0.0, 0.0], p=p, solver=solver)
    i_len = system.parameter_index("cable.sections.0.length")
    z0, length0 = float(steady.q[iz]), float(p[i_len])

    x = DecisionVector(N + 1)  # the order of x: T, q, v, a, ship, controls, W, winch, steady_end
    duration, guess = _warm_start(system, problem, steady, U0, p, solver)
    T = x.scalar("T", 10.0, 20000.0, guess=duration)
    Q, V, A = (x.nodal(name, n) for name in "qva")
    S = x.nodal("ship", 3)
    C, W, L = (x.nodal(name, 2) for name in ("controls", "tow_acceleration", "winch"))
    if isinstance(problem, Manoeuvre):  # its end: the steady tow it ends in
        x.column("steady_end", n, _steady_end_guess(system, problem, guess, p, solver))
    for name, values in guess.items():
        x.guess(name, values)
    x.guess("winch", [length0, 0.0])
    nlp = Transcription(x, T, Q, V, A, S, C, W, L, U0, z0, length0, ix, iz)
    nlp.structure = structure_key(system.scenario)
    bed = seabed(system.scenario)
    if bed is not None:  # its depth at the body's X, with this p's offset
        env = ca.DM(p[: len(ENVIRONMENT_PARAMETERS)])
        nlp.bed = lambda x_: ca.horzcat(*[bed.depth_at(x_[k], env) for k in range(x_.numel())])

    # dynamics: R = 0 at nodes 1..N (node 0 is the steady state), Newmark between nodes
    h, U, r, psi = nlp.h, C[0, :], C[1, :], S[2, :]
    tow, P = _tow_and_parameters(system, p, S, C, W, L)
    nlp.residual, nlp.p_end = system.residual_sx, P[:, -1]
    nlp.translation = system.layout.translation_matrix()
    node, Z = _node_residual(system), ca.vertcat(Q, V, A, S, C, W, L)[:, 1:]
    nlp.nodal = (len(nlp.g), node, Z, p)
    nlp.subject_to(node.map(N)(Z, p))
    observed = system.observe.map(N + 1)(Q, V, A, tow, P)
    nlp.tow_point_force = observed[OBSERVED.index("tow_point_force")]
    if problem.max_tension is not None:  # the end force's magnitude, squared (§8.3)
        nlp.subject_to(ca.sum1(nlp.tow_point_force**2)[1:], 0.0, problem.max_tension**2)
    c, s = ca.cos(psi), ca.sin(psi)
    nm = Newmark()  # the simulator's average acceleration
    q1, v1 = newmark_update(Q[:, :-1], V[:, :-1], A[:, :-1], A[:, 1:], h, nm.beta, nm.gamma)
    nlp.subject_to(Q[:, 1:] - q1)
    nlp.subject_to(V[:, 1:] - v1)
    for row, rate in enumerate(((U, c), (U, s), (r,))):  # ship X, Y, heading
        nlp.subject_to(_trapezoid(S[row, :], h, *rate))
    for u, w in ((U * c, W[0, :]), (U * s, W[1, :])):  # tow point: Newmark, as the cable
        _, u1 = newmark_update(0.0, u[:-1], w[:-1], w[1:], h, nm.beta, nm.gamma)
        nlp.subject_to(u[1:] - u1)

    # the ship's limits, then the kind's, then the start
    nlp.subject_to((C[0, 1:] - C[0, :-1]) / h, -lim.acceleration_max, lim.acceleration_max)
    nlp.subject_to(
        (C[1, 1:] - C[1, :-1]) / h, -lim.turn_acceleration_max, lim.turn_acceleration_max
    )
    x.bound("controls", lim.speed_min, lim.speed_max, row=0)
    x.bound("controls", -lim.turn_rate_max, lim.turn_rate_max, row=1)
    x.fix("winch", [length0, 0.0])  # constant unless the kind frees it
    for row in (system.layout.euler_indices or ())[:2]:  # roll, pitch: off the singularity
        x.bound("q", -PITCH_LIMIT, PITCH_LIMIT, row=row)
    problem.bound(nlp)
    if not x.is_fixed("winch"):  # the top section's length, when the kind frees it
        nlp.subject_to(_trapezoid(L[0, :], h, L[1, :]))
    problem.constrain(nlp)
    nlp.f = problem.objective(nlp)
    fix_start(
        nlp,
        q=steady.q,
        v=system.translation_velocity([U0, 0.0, 0.0]),
        a=np.zeros(n),
        ship=np.zeros(3),
        controls=[U0, 0.0],
        tow_acceleration=np.zeros(2),
        winch=[p[i_len], 0.0],
    )
    return nlp


def _steady_end_guess(system: System, problem: Manoeuvre, guess, p, solver) -> np.ndarray:
    """The guess of the steady tow a manoeuvre ends in (q): the warm start's last state, or
    (`Manoeuvre.steady_end_guess`) the steady tow at its final speed and course, the
    steady solver started from it too; the last state if that solve fails (docs/model.md
    §10.3)."""
    last = guess["q"][-1]
    if not problem.steady_end_guess:
        return last
    U, psi = guess["controls"][-1, 0], guess["ship"][-1, 2]
    velocity = [U * math.cos(psi), U * math.sin(psi), 0.0]
    tow_point = [*guess["ship"][-1, :2], 0.0]
    steady = solve_steady(
        system, velocity, p=p, tow_point=tow_point, guess=last, solver=solver, throw=False
    )
    return steady.q if steady.ok else last


def fix_start(nlp: Transcription, **state):
    """Fix node 0 of the transcription's blocks to `state` (q, v, a [nq]; ship X, Y [m],
    heading [rad]; controls U [m/s], r [rad/s]; tow_acceleration [m/s^2]; winch length [m],
    rate [m/s]): the start of the manoeuvre, or a receding horizon's measured state."""
    for name, value in state.items():
        nlp.x.fix(name, value, node=0)


def _cores() -> int:
    """The CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # (not on Linux)
        return os.cpu_count() or 1


NODE_DERIVATIVES = "towopt_node_derivatives"
"""The compiled node derivatives' module name (`node_derivatives`)."""


def node_derivatives_key(structure: str) -> list[str]:
    """The compile cache's key of the node derivatives: the model's structure (they take
    p as an input, so one library serves every parameter set) and towopt's source."""
    return ["node derivatives", structure, package_digest()]


def node_derivatives_cached(system: System) -> bool:
    """Whether the compiled node derivatives of this model's structure are cached."""
    key = node_derivatives_key(structure_key(system.scenario))
    return cached_library(key, NODE_DERIVATIVES).exists()


def node_derivatives(
    node: ca.Function, parameters: np.ndarray, structure: str, compiled: bool
) -> list[ca.Function]:
    """The node residual's Jacobian J(z, p) and the upper triangle of the Hessian of
    lam' R, H(z, lam, p), in SX (p's numbers `parameters` folded in, their p unused), or
    compiled: with p an input, generated as C and loaded
    from the compile cache (compiled first when not there: 17-23 s with gcc -Og at 12
    elements)."""
    z, p = (ca.SX.sym(name, node.sparsity_in(i)) for i, name in enumerate("zp"))
    r = node(z, p if compiled else parameters)  # in the VM, p's numbers folded in
    lam = ca.SX.sym("lam", r.numel())
    functions = [
        ca.Function("node_jacobian", [z, p], [ca.jacobian(r, z)]),
        ca.Function("node_hessian", [z, lam, p], [ca.triu(ca.hessian(ca.dot(lam, r), z)[0])]),
    ]
    if not compiled:
        return functions
    key = node_derivatives_key(structure)
    library = library_for(
        key, NODE_DERIVATIVES, lambda: generate_source(functions, NODE_DERIVATIVES)
    )
    return [ca.external(f.name(), str(library)) for f in functions]


def structured_derivatives(nlp: Transcription, compiled: bool = False) -> dict[str, ca.Function]:
    """IPOPT's constraint Jacobian and Lagrangian Hessian (nlpsol's `jac_g`, `hess_lag`)
    built from the structure (docs/model.md §10.3): the residual's rows from the node
    residual's own Jacobian and Hessian (`node_derivatives`, in CasADi's VM or compiled),
    mapped over the nodes and placed by the constant selection of each node's unknowns
    from x; every other row by CasADi's AD of its MX expression. The same derivatives as
    CasADi's of the whole NLP, at a fraction of their cost (the residual's are most of
    it), the nodes' side by side on every core."""
    assert nlp.nodal is not None and nlp.f is not None
    index, node, Z, p_nodes = nlp.nodal
    x, p = nlp.x.x, ca.MX.sym("p", 0)
    lam_f = ca.MX.sym("lam_f")
    sizes = [g.numel() for g in nlp.g]
    lam_g = ca.MX.sym("lam_g", sum(sizes))
    lams = ca.vertsplit(lam_g, np.cumsum([0, *sizes]).tolist())
    nz, nodes = Z.shape
    select = ca.Function("select", [x], [ca.jacobian(ca.vec(Z), x)])(np.zeros(x.numel()))
    threads = min(nodes, _cores())  # the nodes' derivatives evaluated side by side
    jac, hess = (
        f.map(nodes, "thread", threads)
        for f in node_derivatives(node, p_nodes, nlp.structure, compiled)
    )
    m = node.size1_out(0)
    lam_nodes = ca.reshape(lams[index], m, nodes)
    J_nodes = ca.diagcat(*ca.horzsplit(jac(Z, p_nodes), nz))
    H_nodes = ca.diagcat(*ca.horzsplit(hess(Z, lam_nodes, p_nodes), nz))
    rows = [J_nodes @ select if k == index else ca.jacobian(g, x) for k, g in enumerate(nlp.g)]
    rest = lam_f * nlp.f + sum(
        ca.dot(lam_k, g) for k, (lam_k, g) in enumerate(zip(lams, nlp.g, strict=True)) if k != index
    )
    H = ca.triu(ca.hessian(rest, x)[0]) + select.T @ H_nodes @ select
    return {
        "jac_g": ca.Function("nlp_jac_g", [x, p], [ca.vertcat(*nlp.g), ca.vertcat(*rows)]),
        "hess_lag": ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [H]),
    }


WARM_MU = 1e-5
"""IPOPT's initial barrier parameter in warm starts (`ipopt_solver`)."""
PIVOT_ORDER = 5
"""MUMPS' fill-reducing ordering of IPOPT's KKT matrix (ICNTL(7)): 5, METIS. Its default
(7, automatic) picks one that made a 24-interval tracking problem 3.3x slower (2.8 s against
0.84 s, 13 iterations; studies/optimization)."""


HEAP_KEPT = 1 << 30
"""Bytes below which glibc's allocator serves and keeps memory from its heap while IPOPT
solves (`kkt_runtime`): MUMPS' workspace, mapped afresh otherwise."""
GLIBC_THRESHOLD = 128 * 1024
"""glibc's initial M_MMAP_THRESHOLD and M_TRIM_THRESHOLD [bytes], set again after a solve."""


def _casadi_blas() -> ctypes.CDLL | None:
    """The OpenBLAS that CasADi's MUMPS has loaded (CasADi's own copy; NumPy has another),
    found by its name among those loaded (RTLD_NOLOAD), or None."""
    mode = getattr(os, "RTLD_NOLOAD", None)
    if mode is None:
        return None
    for path in Path(ca.__file__).parent.glob("libcasadi-tp-openblas*"):
        with contextlib.suppress(OSError):
            lib = ctypes.CDLL(path.name, mode=mode | os.RTLD_LAZY)
            if hasattr(lib, "openblas_set_num_threads"):
                return lib
    return None


def _allocator_thresholds(libc: ctypes.CDLL | None, value: int) -> bool:
    """glibc's mmap and trim thresholds set to `value` [bytes]; whether glibc took both."""
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # mallopt's parameters (malloc.h)
    if libc is None:
        return False
    return bool(libc.mallopt(M_MMAP_THRESHOLD, value) and libc.mallopt(M_TRIM_THRESHOLD, value))


@contextlib.contextmanager
def kkt_runtime():
    """The process's native settings while IPOPT factorizes its KKT systems with MUMPS
    (docs/model.md §10.3): CasADi's OpenBLAS on one thread (two spin in the kernel between
    MUMPS' small dense kernels), and on glibc an allocator that serves blocks below
    HEAP_KEPT bytes from its heap and keeps them when freed (else MUMPS' workspace is
    mapped afresh, page by page, at every factorization). After the solve: the thread
    count as it was, the allocator's thresholds at glibc's initial values (its own later
    raising of the mmap threshold stays off). Process-wide: not for solves running at the
    same time in threads of one process. No formula changes; MUMPS' round-off does with
    the threads."""
    blas = _casadi_blas()
    threads = blas.openblas_get_num_threads() if blas is not None else None
    libc = ctypes.CDLL(None) if platform.libc_ver()[0] == "glibc" else None
    try:
        if blas is not None:
            blas.openblas_set_num_threads(1)
        _allocator_thresholds(libc, HEAP_KEPT)
        yield
    finally:
        if blas is not None:
            blas.openblas_set_num_threads(threads)
        _allocator_thresholds(libc, GLIBC_THRESHOLD)


def ipopt_solver(
    nlp: Transcription,
    *,
    print_level: int = 0,
    max_iter: int = 300,
    strategy: str = "monotone",
    tol: float = 1e-8,
    expand: bool = False,
    warm: bool = False,
    structured: bool = True,
    compiled: bool = False,
) -> ca.Function:
    """IPOPT on the transcription's NLP (docs/model.md §10.3): exact Hessian, MUMPS without
    its permuting and scaling, METIS ordering, the KKT solves trusted without a residual
    check (`fast_step_computation`), no banner (a command's stdout is its result).
    Derivatives: `structured_derivatives` (default), or with structured=False CasADi's AD
    of the MX graph; compiled: the structured ones with the node derivatives' C
    (`node_derivatives`); expand: the NLP's functions expanded to SX and CasADi's AD of those,
    slower to build (4 s at 24 intervals of the 12-element model) but cheap to evaluate
    (for solvers built once and called often). warm: IPOPT starts near the optimum, at
    barrier parameter WARM_MU, from the given multipliers (a receding horizon's previous
    solution)."""
    options: dict[str, Any] = {
        "ipopt.print_level": print_level,
        "ipopt.sb": "yes",
        "print_time": False,
        "ipopt.mumps_permuting_scaling": 0,
        "ipopt.mumps_scaling": 0,
        "ipopt.mumps_pivot_order": PIVOT_ORDER,
        "ipopt.fast_step_computation": "yes",  # no residual check of the KKT solves
        "ipopt.max_iter": max_iter,
        "ipopt.tol": tol,
        "ipopt.mu_strategy": strategy,
        "expand": expand,
    }
    if structured and not expand and nlp.nodal is not None:
        options |= nlp.derivatives(compiled)
    if warm:  # from a nearby solution and its multipliers (lam_x0, lam_g0): near the end
        options |= {
            "ipopt.warm_start_init_point": "yes",
            "ipopt.mu_init": WARM_MU,
            "ipopt.warm_start_bound_push": WARM_MU / 10,
            "ipopt.warm_start_mult_bound_push": WARM_MU / 10,
        }
    return ca.nlpsol("ship_ocp", "ipopt", nlp.functions(expand), options)


DERIVATIVES_BACKENDS = ("auto", "vm", "compiled")


def derivatives_backend(system: System, backend: str) -> str:
    """backend="auto"'s choice of where the node derivatives are evaluated (docs/model.md
    §10.3): "compiled" when their library is in the compile cache, else CasADi's VM
    ("vm"), since their compile (17-23 s at 12 elements) costs more than one solve saves."""
    if backend not in DERIVATIVES_BACKENDS:
        raise InputError(f"backend = {backend!r}: must be one of {', '.join(DERIVATIVES_BACKENDS)}")
    if backend == "auto":  # (a cached library is still loaded through the compiler's step)
        return "compiled" if find_compiler() and node_derivatives_cached(system) else "vm"
    return backend


BARRIER_STRATEGIES = ("monotone", "adaptive")
"""IPOPT's barrier-parameter updates tried in turn by `optimize` (docs/model.md §10.3)."""


def optimize(
    system: System,
    problem: Problem,
    *,
    p: np.ndarray | None = None,
    print_level: int = 0,
    max_iter: int = 300,
    throw: bool = True,
    backend: str = "auto",
) -> OCPResult:
    """Solve `problem` with IPOPT (docs/model.md §10.3): its default (monotone) barrier
    update, and once more with the adaptive one when that does not converge (each rescues
    problems the other does not; the message says which solved it). A solve IPOPT does not
    report as successful raises OptimizationError carrying the result, or with throw=False
    returns it (status NOT_SOLVED). p: parameters (default the scenario's). backend: the
    node derivatives' evaluation, "vm", "compiled" or "auto" (`derivatives_backend`)."""
    p = system.parameters if p is None else np.asarray(p, float)
    compiled = derivatives_backend(system, backend) == "compiled"
    nlp = transcribe(system, problem, p)
    x = nlp.x
    wall, iterations = 0.0, 0
    for strategy in BARRIER_STRATEGIES:
        solver = ipopt_solver(
            nlp, print_level=print_level, max_iter=max_iter, strategy=strategy, compiled=compiled
        )
        t0 = time.perf_counter()
        with kkt_runtime():
            sol = solver(x0=x.x0, **nlp.bounds)
        wall += time.perf_counter() - t0
        stats = solver.stats()
        iterations += int(stats.get("iter_count", 0))
        if stats.get("success"):
            break
    ipopt_status = str(stats.get("return_status"))
    s = x.unpack(sol["x"])
    pull = ca.Function("tow_point_force", [x.x], [nlp.tow_point_force])
    return OCPResult(
        time=np.linspace(0.0, s["T"], problem.intervals + 1),
        q=s["q"],
        v=s["v"],
        a=s["a"],
        ship=s["ship"],
        speed=s["controls"][:, 0],
        turn_rate=s["controls"][:, 1],
        tow_acceleration=s["tow_acceleration"],
        cable_length=s["winch"][:, 0],
        payout_rate=s["winch"][:, 1],
        body_depth=s["q"][:, nlp.depth_index],
        tension_tow_point=np.linalg.norm(np.array(pull(sol["x"])), axis=0),
        final_time=s["T"],
        objective=float(sol["f"]),
        status=Status.SUCCESS if stats.get("success") else Status.NOT_SOLVED,
        message=f"IPOPT: {ipopt_status} after {iterations} iterations ({strategy} barrier)",
        ipopt_status=ipopt_status,
        iterations=iterations,
        wall_time=wall,
        n_variables=x.size,
        n_constraints=len(nlp.lbg),
        warnings=calm_sea_warnings(system.scenario),
        backend="compiled" if compiled else "vm",
    ).returned(throw)


def calm_sea_warnings(scenario) -> list[str]:
    """The optimal-control problem plans the mean manoeuvre: no ship motion in waves."""
    if scenario.ship is None:
        return []
    return [
        "optimal control plans in the calm mean sea: the scenario's ship motion in waves "
        "([environment.waves], [ship]) is not in the problem (docs/model.md §10.3)"
    ]


def steady_tows(
    system: System, p: np.ndarray, guess=None, solver: SteadySolver | None = None
) -> Callable[..., SteadyResult]:
    """steady_at(U, rate=0) for `Problem.warm_start`: the steady tow at speed U [m/s],
    straight (Newton from `guess`, q) or turning at `rate` [rad/s] (+ starboard), every one
    by the same `solver` (default: one built here)."""
    solver = solver or SteadySolver(system)

    def steady_at(U, rate=0.0):
        if rate == 0:
            return solve_steady(system, [U, 0.0, 0.0], p=p, guess=guess, solver=solver)
        side = "starboard" if rate > 0 else "port"
        return solve_steady_turn(system, U / abs(rate), side, [U, 0.0, 0.0], p=p, solver=solver)

    return steady_at


def _warm_start(system, problem, steady: SteadyResult, U0, p, solver=None):
    """(duration [s], guesses by block [N+1, rows]): the kind's feasible manoeuvre simulated
    on the transcription's grid from the steady tow (steady tows by `solver`)."""

    T, path = problem.warm_start(U0, steady_tows(system, p, steady.q, solver))
    N = problem.intervals
    sim = Simulator(system, path, integrator=Newmark(), output_every=1, p=p)
    initial = (steady.q, system.translation_velocity([U0, 0, 0]), np.zeros(system.nq))
    run = sim.run(T, T / N, initial=initial)
    states = np.array([np.concatenate(path.state(t)) for t in run.time])
    heading = np.unwrap(np.arctan2(states[:, 4], states[:, 3]))
    controls = np.column_stack(
        [np.linalg.norm(states[:, 3:5], axis=1), np.gradient(heading, run.time)]
    )
    return T, {
        "q": run.q,
        "v": run.v,
        "a": run.a,
        "ship": np.column_stack([states[:, 0], states[:, 1], heading]),
        "controls": controls,
        "tow_acceleration": states[:, 6:8],
    }


def _controls_path(controls, T, grid=None):
    """The ship path of piecewise-linear speed and turn-rate controls on a grid (default
    uniform over T [s]): its states sampled 20 times per interval, the velocity and
    acceleration those of the controls themselves (at an inner node, where the speed's slope
    changes, the mean of its two sides; at the ends, the one side's), the position
    integrated by the trapezoid rule; linear between samples (docs/model.md §10.6)."""
    n, per = len(controls) - 1, 20  # samples per interval: node k is sample per * k
    grid = np.linspace(0.0, T, n + 1) if grid is None else np.asarray(grid, float)
    fine = np.unique(np.concatenate([np.linspace(a, b, per + 1) for a, b in pairwise(grid)]))
    U, r = np.interp(fine, grid, controls[:, 0]), np.interp(fine, grid, controls[:, 1])
    slopes = np.diff(controls[:, 0]) / np.diff(grid)  # dU/dt on each interval
    dU = np.append(np.repeat(slopes, per), slopes[-1])
    dU[per:-1:per] = (slopes[1:] + slopes[:-1]) / 2  # the inner nodes
    dt = np.diff(fine)
    psi = np.concatenate([[0.0], np.cumsum((r[1:] + r[:-1]) / 2 * dt)])
    c, s = np.cos(psi), np.sin(psi)
    u = np.column_stack([U * c, U * s])
    xy = np.vstack([[0.0, 0.0], np.cumsum((u[1:] + u[:-1]) / 2 * dt[:, None], axis=0)])
    w = dU[:, None] * np.column_stack([c, s]) + (U * r)[:, None] * np.column_stack([-s, c])
    zero = np.zeros((len(fine), 1))
    return sampled_path(fine, np.hstack([xy, zero, u, zero, w, zero]))


def tow_states(result: OCPResult) -> np.ndarray:
    """The optimizer's tow point state (x [m], v [m/s], a [m/s^2], global) [N+1, 9]."""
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


def _winch_schedule(system: System, p: np.ndarray, grid, lengths):
    """t -> p with the top section's length and payout rate ([n, 2] at `grid` [s]) linear
    between the samples; None when the length never changes (no winch)."""
    if np.ptp(lengths[:, 0]) == 0:
        return None
    i_len = system.parameter_index("cable.sections.0.length")
    i_rate = system.parameter_index("cable.payout_rate")

    def schedule(t):
        pt = p.copy()
        pt[i_len] = np.interp(t, grid, lengths[:, 0])
        pt[i_rate] = np.interp(t, grid, lengths[:, 1])
        return pt

    return schedule


REPLAY_NEWTON = 200
"""Newton iterations a replay's step may take (runs: `integrators.NEWTON_ITERATIONS`). A
replay steps at the plan's interval, where a start from the last acceleration can be far
from the step's solution: on an earlier formulation's plan of the 125 m U-turn (5.3 s
intervals) two steps needed more than 25, so they were halved, and the halves took the tow
point between nodes, which the plan never sees (3.4 cm of depth). With 200 none is halved
(today's plan of that U-turn replays within 25)."""


def resimulate(system: System, result: OCPResult, *, p: np.ndarray | None = None):
    """The time integrator (Newmark, one step per interval) from the optimizer's node 0,
    driven by its tow point states (interpolated linearly between nodes) and, for the
    winch, its top-section length; agrees with the optimizer to the solvers' tolerances
    (docs/model.md §10.6) unless a step is halved (`attrs["halvings"]`)."""
    path = sampled_path(result.time, tow_states(result))
    sim = Simulator(
        system, path, integrator=Newmark(), output_every=1, p=p, newton_iterations=REPLAY_NEWTON
    )
    initial = (result.q[0], result.v[0], result.a[0])
    lengths = np.column_stack([result.cable_length, result.payout_rate])
    schedule = _winch_schedule(system, sim.p, result.time, lengths)

    dt = result.final_time / (len(result.time) - 1)
    return sim.run(result.final_time, dt, initial=initial, schedule=schedule)


def fly(
    system: System,
    result: OCPResult,
    *,
    refine: int = 10,
    after: float = 0.0,
    p: np.ndarray | None = None,
    backend: str = "auto",
):
    """The plan flown by the simulator (docs/model.md §10.6): the optimized controls (ship
    speed and turn rate, linear between nodes, the ship's path integrated from them; the
    winch's length) as a schedule from the steady tow of `system` (any mesh), stepped at
    the transcription's interval / `refine`, and held for `after` [s] past the end (straight
    on at the final speed). Its difference from the plan is the transcription's error."""
    T = result.final_time
    grid, controls = result.time, np.column_stack([result.speed, result.turn_rate])
    lengths = np.column_stack([result.cable_length, result.payout_rate])
    if after > 0:  # held: the last speed, no turn, no payout
        grid = np.append(grid, T + after)
        controls = np.vstack([controls, [controls[-1, 0], 0.0]])
        lengths = np.vstack([lengths, [lengths[-1, 0], 0.0]])
    path = _controls_path(controls, grid[-1], grid)
    steps = round(grid[-1] / (T / (len(result.time) - 1) / refine))
    base = system.parameters if p is None else np.asarray(p, float)
    schedule = _winch_schedule(system, base, grid, lengths)

    return simulate(
        system,
        path,
        duration=grid[-1],
        dt=grid[-1] / steps,
        integrator=Newmark(),
        output_every=1,
        p=p,
        backend=backend,
        schedule=schedule,
    )
