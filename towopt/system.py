"""System assembly: cable elements, ends and tow point into named CasADi Functions.

The one place where the laws of `cable.py` and `body.py` are assembled (docs/model.md §2.6, §4).
Generalized coordinates q = [free cable nodes (3 each, global, m); body coordinates], where
node 0 is the ship's tow point (prescribed) and the lowest node is, by body type:
  rigid, pinned      the tow point on the body, x = Xb + T(h)^T r_T (not in q)
  rigid, rigid-link  a free node joined to G by a stiff massless bar (the paper's option)
  point              a free node carrying the point mass
  free               a free node
  fixed              an anchor (not in q)
followed, for a rigid body, by [Xb (3, m), h (3, rad)].

Every physical number is an entry of the parameter vector p (`System.parameter_names`), so
one built model serves sweeps, calibration and design by changing p, not by rebuilding.
"""

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, TypeAlias

import casadi as ca
import numpy as np
import numpy.typing as npt

from .body import POINT_PARAMETERS, RIGID_PARAMETERS, point_body_function, rigid_body_function
from .cable import ELEMENT_PARAMETERS, DragLaw, element_function
from .errors import InputError
from .frames import Symbolic, euler_rate_matrix, global_to_body
from .scenario import Drag, Scenario, winch_limits
from .sea import ENVIRONMENT_PARAMETERS, CurrentProfile, Seabed, current_at

SECTION_FIELDS = ELEMENT_PARAMETERS[1:7]  # per-section values; element length = length / n
RIGID_LINK_STIFFNESS = 10.0
"""EA of the rigid-link bar as a multiple of the lowest section's EA: stiff enough that the
bar stretches by microns, soft enough that its force stays resolvable in double precision."""
OBSERVED = (
    *("nodes", "node_velocity", "tension", "energy", "body_position", "body_euler"),
    *("tow_point_force", "body_force"),
)
"""Outputs of `System.observe`, in order."""
SX_SOLVER_ELEMENTS = 400
"""Solvers expand models with at most this many elements to SX: a compact symbolic Jacobian,
fast to evaluate, but its construction grows with the model (~0.5 s at 200 elements)."""
SymbolClass: TypeAlias = Any
"""The class ca.SX or ca.MX, whose `sym` builds a model's symbols. Any: code written once for
either mixes its symbols with numbers, which CasADi's overloaded stubs cannot follow."""


@dataclass(frozen=True)
class Layout:
    """Where things are in q (docs/model.md §4): the one place that knows the order."""

    n_elements: int
    n_free_nodes: int  # cable nodes in q
    end: str  # "pinned", "rigid-link", "point", "free" or "fixed"
    section_elements: tuple[int, ...]
    winch: bool = False  # a tension-controlled winch: the cable's length is the last entry

    @property
    def n_body(self) -> int:
        return 6 if self.end in ("pinned", "rigid-link") else 0

    @property
    def nq(self) -> int:
        return 3 * self.n_free_nodes + self.n_body + int(self.winch)

    @property
    def body_slice(self) -> slice:
        start = 3 * self.n_free_nodes
        return slice(start, start + self.n_body)

    @property
    def winch_index(self) -> int | None:
        """Index in q of the whole cable's unstretched length [m] a tension winch controls
        (its rate is the same entry of v), or None."""
        return self.nq - 1 if self.winch else None

    @property
    def is_rigid(self) -> bool:
        return self.n_body == 6

    @property
    def is_anchored(self) -> bool:
        """The lower end is a fixed anchor (no body, nothing towed)."""
        return self.end == "fixed"

    @property
    def has_rigid_link(self) -> bool:
        return self.end == "rigid-link"

    @property
    def body_position_index(self) -> int | None:
        """Index in q of the body's X (CG of a rigid body, else the end node); None when
        anchored (the anchor is not in q). Y and Z follow it."""
        if self.is_rigid:
            start: int = self.body_slice.start
            return start
        return None if self.is_anchored else 3 * self.n_free_nodes - 3

    @property
    def body_depth_index(self) -> int | None:
        i = self.body_position_index
        return None if i is None else i + 2

    @property
    def euler_indices(self) -> tuple[int, int, int] | None:
        """Indices in q of roll, pitch, yaw of a rigid body (None otherwise)."""
        end = self.body_slice.stop
        return (end - 3, end - 2, end - 1) if self.is_rigid else None

    @property
    def pitch_index(self) -> int | None:
        return None if self.euler_indices is None else self.euler_indices[1]

    @property
    def yaw_index(self) -> int | None:
        return None if self.euler_indices is None else self.euler_indices[2]

    @property
    def position_mask(self) -> npt.NDArray[np.float64]:
        """1 for the coordinates of q that are global positions [m], 0 for angles [rad]."""
        mask = np.ones(self.nq)
        if self.is_rigid:
            mask[self.body_slice.stop - 3 : self.body_slice.stop] = 0.0
        if self.winch:
            mask[-1] = 0.0
        return mask

    def translation_matrix(self) -> np.ndarray:
        """E [nq, 3]: E u moves every position row by u [3] (angles and the winch's length
        stay), e.g. the generalized velocity of the system translating at u."""
        triples = (self.nq - int(self.winch)) // 3
        E = np.vstack([np.tile(np.eye(3), (triples, 1)), np.zeros((int(self.winch), 3))])
        moved: np.ndarray = self.position_mask[:, None] * E
        return moved

    def translated(self, vector: npt.ArrayLike) -> np.ndarray:
        """The generalized vector of every position row moved by `vector` [3]."""
        moved: np.ndarray = self.translation_matrix() @ np.asarray(vector, np.float64)
        return moved

    def body_velocity(self, v: np.ndarray) -> np.ndarray:
        """The body's velocity [m/s, global] (CG, or end node; zero when anchored) from
        generalized velocities v [..., nq]."""
        i = self.body_position_index
        if i is None:
            return np.zeros((*np.shape(v)[:-1], 3))
        return np.asarray(v)[..., i : i + 3]


@dataclass
class System:
    """A built cable-body model: symbolic Functions plus the numbers that feed them.

    residual(q, v, a, tow, p) -> residual [nq]: zero on a motion of the system; tow is the
        ship's tow point [x (m), v (m/s), a (m/s^2)], global, 9 entries.
    observe(q, v, a, tow, p) -> nodes [3 x (N+1), m], node_velocity [3 x (N+1), m/s],
        tension [N elements, N], energy [J, strain], body_position [3, m], body_euler [3, rad],
        tow_point_force [3, N], body_force [3, N]: the forces the cable exerts on the ship's
        tow point and on what holds its lower end (body, anchor), global (docs/model.md §8.3).
    """

    scenario: Scenario
    layout: Layout
    residual: ca.Function
    observe: ca.Function
    parameter_names: tuple[str, ...]
    parameters: np.ndarray = field(repr=False)

    @property
    def nq(self) -> int:
        return self.layout.nq

    @cached_property
    def residual_sx(self) -> ca.Function:
        """`residual` expanded to one SX expression graph (built on first use, then cached)."""
        return self.residual.expand()

    @cached_property
    def observe_sx(self) -> ca.Function:
        """`observe` expanded to SX (built on first use, then cached): ~3x faster per sample
        at 12 elements, for the many samples of a run."""
        return self.observe.expand()

    @property
    def prefers_sx(self) -> bool:
        """Whether solvers should work on `residual_sx` (small and medium models)."""
        return self.layout.n_elements <= SX_SOLVER_ELEMENTS

    def symbolic_residual(self, sx: bool | None = None) -> tuple[ca.Function, SymbolClass]:
        """(residual Function, symbol class) for building derived Functions: SX when `sx`
        (default `prefers_sx`), else the MX graph with the mapped element Function. Time
        steppers always take SX: its Jacobian is several times cheaper per step."""
        sx = self.prefers_sx if sx is None else sx
        return (self.residual_sx, ca.SX) if sx else (self.residual, ca.MX)

    def parameter_index(self, name: str) -> int:
        """Index of a named parameter in p (e.g. 'cable.sections.0.length')."""
        try:
            return self.parameter_names.index(name)
        except ValueError:
            known = ", ".join(self.parameter_names)
            raise InputError(f"no parameter {name!r}; known: {known}") from None

    def parameter_slice(self, name: str) -> slice:
        """Where a named parameter, or a vector of them ('environment.current' for
        'environment.current[0..2]'), sits in p."""
        hits = [i for i, n in enumerate(self.parameter_names) if n == name or
                n.startswith(name + "[")]  # fmt: skip
        if not hits:
            self.parameter_index(name)  # raises, listing the known names
        return slice(hits[0], hits[-1] + 1)

    def view(self, p: np.ndarray | None = None) -> dict[str, float]:
        """p as {parameter name: value}."""
        p = self.parameters if p is None else p
        return dict(zip(self.parameter_names, np.asarray(p, float).tolist(), strict=True))

    def current(self, p: np.ndarray | None = None, depth: float = 0.0) -> np.ndarray:
        """The current [m/s, global] at `depth` [m] for parameters p (docs/model.md §2.7)."""
        p = np.asarray(self.parameters if p is None else p, float)
        env = ca.DM(p[: len(ENVIRONMENT_PARAMETERS)])
        return np.array(ca.DM(current_at(current_profile(self.scenario), depth, env))).ravel()

    def seabed_depth(self, x: npt.ArrayLike, p: np.ndarray | None = None) -> np.ndarray | None:
        """The seabed's depth [m] under global X = x [m] (None in deep water, §2.8)."""
        bed = seabed(self.scenario)
        if bed is None:
            return None
        env = ca.DM(
            np.asarray(self.parameters if p is None else p, float)[: len(ENVIRONMENT_PARAMETERS)]
        )
        return np.array([float(bed.depth_at(float(xi), env)) for xi in np.ravel(x)])

    @property
    def has_current_profile(self) -> bool:
        return self.scenario.environment.current_profile is not None

    def with_parameters(
        self, values: Mapping[str, Any] | None = None, /, *, p: Symbolic | None = None, **named: Any
    ) -> Any:
        """A copy of p (default the scenario's) with named entries replaced: `values` by
        their dotted names ({'cable.sections.0.length': 300.0}), or as keywords with '.'
        written '__'. Symbolic values (CasADi) give a symbolic p."""
        changes = dict(values or {}) | {k.replace("__", "."): v for k, v in named.items()}
        base = self.parameters if p is None else p
        index = {self.parameter_index(k): v for k, v in changes.items()}
        if any(isinstance(v, (ca.MX, ca.SX)) for v in index.values()) or not isinstance(
            base, np.ndarray
        ):
            entries = [index.get(i, base[i]) for i in range(self.parameters.size)]
            return ca.vertcat(*entries)
        out = np.array(base, float)
        for i, v in index.items():
            out[i] = v
        return out

    def force_scale(self, p: np.ndarray | None = None) -> float:
        """A force [N] against which residuals are judged: the system's total wet weight
        plus 1e-6 EA of each section (so that a weightless cable still has a scale)."""
        P = self.view(p)
        rho, g = P["environment.water_density"], P["environment.gravity"]
        scale = 1.0
        for s in range(len(self.layout.section_elements)):

            def get(f: str, s: int = s) -> float:
                return P[f"cable.sections.{s}.{f}"]

            wet = abs(get("mass_per_length") - rho * np.pi * get("diameter") ** 2 / 4) * g
            scale += wet * get("length") + 1e-6 * get("axial_stiffness")
        return float(scale + P.get("body.mass", 0.0) * g)

    def element_stiffness(self, p: np.ndarray | None = None) -> float:
        """The stiffest element's axial stiffness EA / L0 [N/m]."""
        P = self.view(p)
        return max(
            P[f"cable.sections.{s}.axial_stiffness"] * n / P[f"cable.sections.{s}.length"]
            for s, n in enumerate(self.layout.section_elements)
        )

    def rigid_motion(
        self, q: Symbolic, tow_point: Symbolic, velocity: Symbolic, turn_rate: Symbolic
    ) -> tuple[Symbolic, Symbolic]:
        """Generalized (v, a) of the whole system moving rigidly with the tow point: translating
        at `velocity` [m/s] and turning at `turn_rate` [rad/s, + to starboard] about the vertical
        through the turning centre. Every point then moves at v = U + W x (x - x0) and
        accelerates at W x v, W = (0, 0, turn_rate); the body's Euler rates are (0, 0,
        turn_rate). Symbolic or numeric; turn_rate = 0 is the straight tow."""
        lay = self.layout
        points: Symbolic = ca.reshape(q[: 3 * lay.n_free_nodes], 3, lay.n_free_nodes)
        if lay.is_rigid:
            points = ca.horzcat(points, q[lay.body_slice][:3])
        ez = ca.DM([0, 0, 1])

        def turn(w: Symbolic) -> Symbolic:
            return turn_rate * ca.vertcat(-w[1, :], w[0, :], ca.DM.zeros(1, w.shape[1]))

        U = ca.repmat(ca.vertcat(*[velocity[i] for i in range(3)]), 1, points.shape[1])
        vel = U + turn(points - ca.repmat(tow_point, 1, points.shape[1]))
        acc = turn(vel)
        v: Symbolic = ca.vec(vel)
        a: Symbolic = ca.vec(acc)
        if lay.is_rigid:  # after the CG velocity: Euler rates (0, 0, turn rate), constant
            v = ca.vertcat(v, turn_rate * ez)
            a = ca.vertcat(a, 0 * ez)
        if lay.winch:  # a steady winch neither pays out nor hauls in
            v, a = ca.vertcat(v, 0), ca.vertcat(a, 0)
        return v, a

    def translation_velocity(self, velocity: npt.ArrayLike) -> np.ndarray:
        """Generalized velocity v of the whole system translating at `velocity` [m/s]."""
        return self.layout.translated(velocity)  # positions move with it, angles do not

    def place(
        self,
        nodes: npt.ArrayLike,
        up: npt.ArrayLike,
        heading: float,
        p: np.ndarray | None = None,
    ) -> np.ndarray:
        """q from cable node positions [N+1, 3, m, global]; a rigid body is placed level at
        `heading` [rad] under the cable end (pinned: its tow point on the end node; rigid
        link: its CG one link length from the end node against the unit vector `up`,
        pointing up the cable)."""
        lay = self.layout
        nodes = np.asarray(nodes, float)
        q = nodes[1 : 1 + lay.n_free_nodes].ravel()
        P = self.view(p)
        q = self._place_body(q, nodes, up, heading, P)
        if lay.winch:  # the winch holds the scenario's length to begin with
            q = np.concatenate([q, [self.cable_length(p)]])
        return q

    def cable_length(self, p: np.ndarray | None = None) -> float:
        """The whole cable's unstretched length [m] from the parameters (a tension winch's
        length is a coordinate instead: q[layout.winch_index])."""
        P = self.view(p)
        return float(
            sum(P[f"cable.sections.{s}.length"] for s in range(len(self.layout.section_elements)))
        )

    def _place_body(
        self, q: np.ndarray, nodes: np.ndarray, up: npt.ArrayLike, heading: float, P: Mapping
    ) -> np.ndarray:
        """q of the cable nodes followed by a rigid body's coordinates (level at `heading`
        under the cable end, see `place`)."""
        lay = self.layout
        if not lay.is_rigid:
            return np.asarray(q, float)
        rt = np.array([P[f"body.tow_point_{c}"] for c in "xyz"])
        if lay.end == "pinned":
            T = np.array(ca.DM(global_to_body(ca.DM([0, 0, heading]))))
            cg = nodes[-1] - T.T @ rt
        else:
            cg = nodes[-1] - np.linalg.norm(rt) * np.asarray(up, float)
        return np.concatenate([q, cg, [0.0, 0.0, heading]])

    def anchor(self, p: np.ndarray | None = None) -> np.ndarray | None:
        """The fixed lower end [m, global], or None when something is towed."""
        if not self.layout.is_anchored:
            return None
        return np.asarray(self.parameters if p is None else p, float)[
            self.parameter_slice("body.position")
        ]

    def body_end_load(self, flow: npt.ArrayLike, p: np.ndarray | None = None) -> np.ndarray:
        """The load [N, global] the body's wet weight and its drag at zero incidence put on
        the cable end in a flow of `flow` [m/s, body velocity through the water]: what the
        steady initial guess marches up from (rigid body: CD0 S; point body: Cd A)."""
        lay, P = self.layout, self.view(p)
        if lay.is_anchored or lay.end == "free":
            return np.zeros(3)
        rho, g = P["environment.water_density"], P["environment.gravity"]
        if lay.is_rigid:
            area = P["body.reference_area"] * P["body.CD0"]
        else:
            area = P["body.drag_area"]
        flow = np.asarray(flow, float)
        weight = (P["body.mass"] - rho * P["body.volume"]) * g
        load: np.ndarray = -(
            weight * np.array([0.0, 0.0, 1.0]) - 0.5 * rho * area * np.linalg.norm(flow) * flow
        )
        return load

    def attachment_force(
        self, k: int, flow: npt.ArrayLike, p: np.ndarray | None = None
    ) -> np.ndarray:
        """The steady force [N, global] on attachment k moving through the water at `flow`
        [m/s]: wet weight, drag and downforce (docs/model.md §4.1), what the cable above it
        must hold in addition (the steady initial guess marches it up)."""
        P, here = self.view(p), f"cable.attachments.{k}"
        rho, g = P["environment.water_density"], P["environment.gravity"]
        u = np.asarray(flow, float)
        down = np.array([0.0, 0.0, 1.0])
        weight = (P[f"{here}.mass"] - rho * P[f"{here}.volume"]) * g * down
        drag = -0.5 * rho * P[f"{here}.drag_area"] * np.linalg.norm(u) * u
        lift = 0.5 * rho * P[f"{here}.lift_area"] * (u[0] ** 2 + u[1] ** 2) * down
        force: np.ndarray = weight + drag + lift
        return force


def _parameter_entries(sc: Scenario) -> list[tuple[str, str | None, float]]:
    """(name in p, scenario path it comes from or None, value) for every entry of p."""
    env = sc.environment
    out: list[tuple[str, str | None, float]] = [
        ("environment.water_density", "environment.water_density", env.water_density),
        ("environment.gravity", "environment.gravity", env.gravity),
    ]
    out += [
        (f"environment.current[{i}]", "environment.current", c) for i, c in enumerate(env.current)
    ]
    profile = env.current_profile  # without one, scale and rotation act on a zero profile
    for field_name, default in (("scale", 1.0), ("rotation_deg", 0.0)):
        path = f"environment.current_profile.{field_name}" if profile else None
        value = getattr(profile, field_name) if profile else default
        out.append((f"environment.current_profile.{field_name}", path, value))
    out += [(f"environment.seabed.{name}", path, value) for name, path, value in _seabed(sc)]
    for s, sec in enumerate(sc.cable.sections):
        here = f"cable.sections.{s}"
        (cn, n_path), (ct, t_path) = _drag_scales(sec.drag)
        out.append((f"{here}.length", f"{here}.length", sec.length))
        values: tuple[float, ...] = (sec.axial_stiffness, sec.mass_per_length, sec.diameter)
        values += (sec.added_mass_coefficient, cn, ct)
        paths: list[str | None] = [f"{here}.{f}" for f in SECTION_FIELDS[:4]]
        paths += [n_path and f"{here}.{n_path}", t_path and f"{here}.{t_path}"]
        out += [
            (f"{here}.{f}", q, v) for f, q, v in zip(SECTION_FIELDS, paths, values, strict=True)
        ]
    for k, att in enumerate(sc.cable.attachments):
        here = f"cable.attachments.{k}"
        out += [(f"{here}.{f}", f"{here}.{f}", getattr(att, f)) for f in POINT_PARAMETERS]
        wet = (att.mass - env.water_density * att.volume) * env.gravity
        stiffness = att.contact_stiffness or max(abs(wet), 1.0) / 0.03  # 3 cm at rest
        path = f"{here}.contact_stiffness" if att.contact_stiffness else None
        out.append((f"{here}.contact_stiffness", path, stiffness))
    damping = sc.cable.damping
    # the top section's payout rate [m/s]: 0 but while a winch runs (docs/model.md §7.5)
    out.append(("cable.payout_rate", None, 0.0))
    winch = sc.winch
    if winch is not None and winch.mode == "tension":
        assert winch.target_tension is not None  # the schema requires it in this mode
        out += [
            ("winch.target_tension", "winch.target_tension", winch.target_tension),
            ("winch.max_rate", "winch.max_rate", winch.max_rate),
            ("winch.band", "winch.band", winch.band),
            ("winch.drive_time", None, winch.max_rate / winch.max_acceleration),
            ("winch.active", None, 1.0),
            ("winch.hold_length", None, sc.cable.length),
            *zip(("winch.min_length", "winch.max_length"), (None, None), _drum(sc), strict=True),
        ]
    out.append(("cable.damping.mass", "cable.damping.mass", damping.mass))
    out.append(("cable.damping.stiffness", "cable.damping.stiffness", damping.stiffness))
    body = sc.body
    if body.type == "rigid":
        vectors = {
            "inertia": ("Ixx", "Iyy", "Izz"),
            "tow_point": ("tow_point_x", "tow_point_y", "tow_point_z"),
            "centre_of_buoyancy": ("buoyancy_x", "buoyancy_y", "buoyancy_z"),
        }
        flat = {"mass": ("body.mass", body.mass), "volume": ("body.volume", body.volume)}
        for key, names in vectors.items():
            flat |= {n: (f"body.{key}", v) for n, v in zip(names, getattr(body, key), strict=True)}
        flat |= {n: (f"body.{n}", getattr(body, n)) for n in ("reference_area", "reference_length")}
        flat |= {
            n: (f"body.coefficients.{n}", v) for n, v in body.coefficients.model_dump().items()
        }
        out += [(f"body.{n}", *flat[n]) for n in RIGID_PARAMETERS]
    elif body.type == "point":
        out += [(f"body.{n}", f"body.{n}", getattr(body, n)) for n in POINT_PARAMETERS]
    elif body.type == "fixed":
        out += [(f"body.position[{i}]", "body.position", x) for i, x in enumerate(body.position)]
    return [(name, path, float(value)) for name, path, value in out]


def _seabed(sc: Scenario) -> list[tuple[str, str | None, float]]:
    """(field, scenario path or None, value) of the seabed's parameters (zeros, unused,
    without a seabed)."""
    bed = sc.environment.seabed
    names = ("depth", "stiffness", "damping_ratio", "body_stiffness", "body_clearance")
    if bed is None:
        return [(n, None, 0.0) for n in names]
    body = sc.body
    env = sc.environment
    wet = 0.0
    if body.type in ("rigid", "point"):
        wet = (body.mass - env.water_density * body.volume) * env.gravity
    values = {
        "depth": 0.0 if isinstance(bed.depth, list) else bed.depth,  # a table's offset
        "stiffness": bed.stiffness,
        "damping_ratio": bed.damping_ratio,
        "body_stiffness": bed.body_stiffness or max(abs(wet), 1.0) / 0.03,  # 3 cm at rest
        "body_clearance": bed.body_clearance,
    }
    paths: dict[str, str | None] = {n: f"environment.seabed.{n}" for n in names}
    if isinstance(bed.depth, list):
        paths["depth"] = None
    if bed.body_stiffness is None:
        paths["body_stiffness"] = None
    return [(n, paths[n], float(values[n])) for n in names]


def scenario_parameters(sc: Scenario) -> tuple[list[str], list[float]]:
    """(names, values) of the parameter vector p a scenario defines (same order as
    `System.parameter_names`): models of the same structure share the names."""
    entries = _parameter_entries(sc)
    return [e[0] for e in entries], [e[2] for e in entries]


NOT_IN_MODEL = ("name", "description", "tow", "simulation", "body.preset")
"""Scenario fields the built model does not depend on (the tow path and the run settings are
given to the solvers, a preset only fills in parameters)."""


def structure_key(sc: Scenario) -> str:
    """What fixes the symbolic model of a scenario: every field except those that only
    feed the parameter vector p and those in NOT_IN_MODEL. Scenarios with equal keys can
    share one built System (changing p, not rebuilding). A new scenario field is part of
    the key unless it is declared a parameter, so a cache keyed by it is never stale."""
    data = sc.model_dump(mode="json")
    for path in NOT_IN_MODEL + tuple(p for _, p, _ in _parameter_entries(sc) if p):
        *parents, last = path.split(".")
        node = data
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        node.pop(last, None)
    return json.dumps(data, sort_keys=True)


def _drag_scales(drag: Drag) -> tuple[tuple[float, str | None], tuple[float, str | None]]:
    """(normal, tangential) multipliers of a drag law, D0, (Cn, Ct) or 1 for tables, each
    with the field of the law it comes from (relative to the section)."""
    if drag.law == "crossflow":
        return (drag.normal, "drag.normal"), (drag.tangential, "drag.tangential")
    if drag.law == "table":
        return (1.0, None), (1.0, None)
    return (drag.scale, "drag.scale"), (drag.scale, "drag.scale")


def _drag_law(drag: Drag) -> DragLaw:
    if drag.law == "table":
        return DragLaw("table", tuple(drag.angle_deg), tuple(drag.normal), tuple(drag.tangential))
    return DragLaw(drag.law)


def current_profile(scenario: Scenario) -> CurrentProfile | None:
    """The scenario's current table as the law takes it (None: uniform current)."""
    table = scenario.environment.current_profile
    if table is None:
        return None
    return CurrentProfile(tuple(table.depth), *table.components())


def seabed(scenario: Scenario) -> Seabed | None:
    """The scenario's seabed as the law takes it (None: deep water)."""
    bed = scenario.environment.seabed
    if bed is None:
        return None
    if isinstance(bed.depth, list):
        return Seabed(tuple(bed.x or ()), tuple(bed.depth))
    return Seabed()


def section_element(scenario: Scenario, s: int) -> ca.Function:
    """The element Function of section s (one per section: laws differ between sections)."""
    cab = scenario.cable
    law = _drag_law(cab.sections[s].drag)
    return element_function(
        law,
        cab.drag_speed,
        cab.compression,
        cab.slack_blend,
        cab.quadrature,
        current_profile(scenario),
        seabed(scenario),
    )


def section_parameters(P: Mapping[str, Symbolic], s: int, n: int) -> Symbolic:
    """Element parameters (ELEMENT_PARAMETERS) of section s with n elements, one column per
    element, from a mapping of parameter names to values (numbers or symbols). The top
    section's material feeds past its nodes when a winch pays it out at `cable.payout_rate`
    [m/s]: at the section's node k, (1 - k/n) x the rate (docs/model.md §7.5)."""
    fixed = ca.vertcat(
        P[f"cable.sections.{s}.length"] / n,
        *(P[f"cable.sections.{s}.{f}"] for f in SECTION_FIELDS),
        P["cable.damping.mass"],
        P["cable.damping.stiffness"],
    )
    rate = P["cable.payout_rate"] if s == 0 else 0.0
    fraction = np.arange(n + 1) / n
    feed = ca.vertcat(ca.DM(1 - fraction[:-1]).T, ca.DM(1 - fraction[1:]).T) * rate
    return ca.vertcat(ca.repmat(fixed, 1, n), feed)


def _rigid_link(
    x_end: Symbolic, qb: Symbolic, pb: Symbolic, stiffness: Symbolic
) -> tuple[Symbolic, Symbolic]:
    """Residual terms of the paper's rigid link (Eq. 30-31) joining x_end to G."""
    rt = ca.vertcat(*(pb[RIGID_PARAMETERS.index(f"tow_point_{c}")] for c in "xyz"))
    rest = ca.norm_2(rt)
    d = x_end - qb[:3]
    length = ca.norm_2(d)
    force_on_body = stiffness * (length / rest - 1) * d / length  # pulls G towards x_end
    h = qb[3:]
    moment = ca.cross(rt, global_to_body(h) @ force_on_body)  # the paper's tau_c, body axes
    body = ca.vertcat(-force_on_body, -euler_rate_matrix(h).T @ moment)
    return force_on_body, body


def _winch_row(
    P: Mapping[str, Symbolic],
    tension: Symbolic,
    length: Symbolic,
    rate: Symbolic,
    acceleration: Symbolic,
) -> Symbolic:
    """The tension winch's equation (docs/model.md §7.5), in N: its drive follows the
    commanded payout rate max_rate tanh((T - target) / (band target)) with the time constant
    tau = max_rate / max_acceleration, tau dr/dt + r = command, the command held within
    max_rate x (room left) / (4 max_rate tau) of the drum's limits (so it reverses past them). With
    `winch.active` 0 it holds the length `winch.hold_length` instead (a steady solve's
    first stage)."""
    target, top, band = P["winch.target_tension"], P["winch.max_rate"], P["winch.band"]
    tau = P["winch.drive_time"]
    command = top * ca.tanh((tension - target) / (band * target))
    zone = 4 * top * tau  # the slow-down zone: the drive then stops critically damped
    most = top * (P["winch.max_length"] - length) / zone
    least = -top * (length - P["winch.min_length"]) / zone
    command = ca.fmin(ca.fmax(command, least), most)
    drive = target / top * (tau * acceleration + rate - command)
    hold = target / P["winch.hold_length"] * (length - P["winch.hold_length"])
    return P["winch.active"] * drive + (1 - P["winch.active"]) * hold


def _drum(sc: Scenario) -> tuple[float, float]:
    """A tension winch's (least, most) whole-cable length [m]; no limit is 1e9 m."""
    least, most = winch_limits(sc)
    return least, min(most, 1e9)


def build_system(scenario: Scenario) -> System:
    """Assemble the scenario's model into CasADi Functions (one element Function, mapped)."""
    sc = scenario
    cab = sc.cable
    n_sec = [s.elements for s in cab.sections]
    N = sum(n_sec)
    end = sc.body.coupling if sc.body.type == "rigid" else sc.body.type
    n_free = N - 1 if end in ("pinned", "fixed") else N
    tension_winch = sc.winch is not None and sc.winch.mode == "tension"
    layout = Layout(N, n_free, end, tuple(n_sec), tension_winch)
    names, values = scenario_parameters(sc)
    p = ca.MX.sym("p", len(names))
    P = {n: p[i] for i, n in enumerate(names)}
    env = p[0 : len(ENVIRONMENT_PARAMETERS)]
    water, bed = current_profile(sc), seabed(sc)

    q, v, a = (ca.MX.sym(s, layout.nq) for s in "qva")
    tow = ca.MX.sym("tow", 9)
    w = layout.nq - 1  # a tension winch's entry, when there is one (Layout.winch_index)
    if tension_winch:  # the top section's length and payout rate are the winch's state
        below = sum(P[f"cable.sections.{s}.length"] for s in range(1, len(n_sec)))
        P = {**P, "cable.sections.0.length": q[w] - below, "cable.payout_rate": v[w]}
    free = [ca.reshape(w[: 3 * n_free], 3, n_free) for w in (q, v, a)]
    body_res = ca.MX.zeros(layout.n_body)
    if end == "pinned":
        rigid = rigid_body_function(water, bed)
        pb = ca.vertcat(*(P[f"body.{n}"] for n in RIGID_PARAMETERS))
        qb, vb, ab = (w[layout.body_slice] for w in (q, v, a))
        body_res, x_end, v_end, a_end, J = rigid(qb, vb, ab, pb, env)
        ends = [x_end, v_end, a_end]
    elif end == "fixed":
        anchor = ca.vertcat(*(P[f"body.position[{i}]"] for i in range(3)))
        ends = [anchor, ca.MX.zeros(3), ca.MX.zeros(3)]
    else:
        ends = [ca.MX.zeros(3, 0)] * 3
    X, V, A = (ca.horzcat(tow[3 * i : 3 * i + 3], free[i], ends[i]) for i in range(3))  # 3 x (N+1)

    r_cols, t_cols, e_cols = [], [], []
    first = 0
    for s, sec in enumerate(cab.sections):
        n = sec.elements
        cols = slice(first, first + n)
        nodes = slice(first, first + n + 1)
        elem = section_element(sc, s).map(n)
        pe = section_parameters(P, s, n)
        stack = [ca.vertcat(M[:, nodes][:, :-1], M[:, nodes][:, 1:]) for M in (X, V, A)]
        r, tension, energy = elem(*stack, pe, env)
        r_cols.append(r)
        t_cols.append(tension)
        e_cols.append(energy)
        first = cols.stop
    r = ca.horzcat(*r_cols)
    node_force = ca.horzcat(r[:3, :], ca.MX.zeros(3, 1)) + ca.horzcat(ca.MX.zeros(3, 1), r[3:, :])
    cable_rows = node_force[:, 1 : 1 + n_free]
    if end == "point":
        point = point_body_function(water, bed)
        pb = ca.vertcat(*(P[f"body.{n}"] for n in POINT_PARAMETERS))
        r_point = point(X[:, N], V[:, N], A[:, N], pb, env)
        cable_rows = ca.horzcat(cable_rows[:, :-1], cable_rows[:, -1] + r_point)
    elif end == "pinned":
        body_res = body_res + J.T @ node_force[:, N]
    elif end == "rigid-link":
        rigid = rigid_body_function(water, bed)
        pb = ca.vertcat(*(P[f"body.{n}"] for n in RIGID_PARAMETERS))
        qb, vb, ab = (w[layout.body_slice] for w in (q, v, a))
        body_res = rigid(qb, vb, ab, pb, env)[0]
        ea = RIGID_LINK_STIFFNESS * P[f"cable.sections.{len(n_sec) - 1}.axial_stiffness"]
        f_link, link_body = _rigid_link(X[:, N], qb, pb, ea)
        cable_rows = ca.horzcat(cable_rows[:, :-1], cable_rows[:, -1] + f_link)
        body_res = body_res + link_body
    if cab.attachments:
        point = point_body_function(water, bed)
        loads = [ca.MX.zeros(3, 1)] * n_free
        for k, j in enumerate(cab.attachment_nodes()):
            here = f"cable.attachments.{k}"
            pa = ca.vertcat(*(P[f"{here}.{n}"] for n in POINT_PARAMETERS))
            env_k = ca.vertcat(env[:10], P[f"{here}.contact_stiffness"], 0)  # clearance 0
            loads[j - 1] = loads[j - 1] + point(X[:, j], V[:, j], A[:, j], pa, env_k)
        cable_rows = cable_rows + ca.horzcat(*loads)
    residual = ca.vertcat(ca.vec(cable_rows), body_res)
    if tension_winch:
        residual = ca.vertcat(
            residual, _winch_row(P, ca.norm_2(node_force[:, 0]), q[w], v[w], a[w])
        )

    if layout.is_rigid:
        body_position, body_euler = q[layout.body_slice][:3], q[layout.body_slice][3:]
    else:
        body_position, body_euler = X[:, N], ca.MX.zeros(3)
    args = [q, v, a, tow, p]
    arg_names = ["q", "v", "a", "tow", "p"]
    res_f = ca.Function("residual", args, [residual], arg_names, ["residual"])
    # The cable's end loads: minus the element terms (inertia, damping, elastic, drag,
    # weight) gathered at the end nodes, i.e. what the attachment must supply (§8.3).
    tow_point_force, body_force = -node_force[:, 0], -node_force[:, N]
    obs_f = ca.Function(
        "observe",
        args,
        [X, V, ca.horzcat(*t_cols), ca.sum2(ca.horzcat(*e_cols)), body_position, body_euler]
        + [tow_point_force, body_force],
        arg_names,
        OBSERVED,
    )
    return System(sc, layout, res_f, obs_f, tuple(names), np.array(values))
