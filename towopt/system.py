"""System assembly: cable elements, ends and tow point into named CasADi Functions.

The one place where the laws of `cable.py` and `body.py` are assembled (MODEL.md 2.6, 4).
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

from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

from .body import POINT_PARAMETERS, RIGID_PARAMETERS, point_body_function, rigid_body_function
from .cable import ELEMENT_PARAMETERS, DragLaw, element_function
from .frames import euler_rate_matrix, global_to_body
from .scenario import Scenario

SECTION_FIELDS = ELEMENT_PARAMETERS[1:7]  # per-section values; element length = length / n
RIGID_LINK_STIFFNESS = 10.0
"""EA of the rigid-link bar as a multiple of the lowest section's EA: stiff enough that the
bar stretches by microns, soft enough that its force stays resolvable in double precision."""
EXPAND_LIMIT = 400
"""Solvers expand models with at most this many elements to SX: a compact symbolic Jacobian,
fast to evaluate, but its construction grows with the model (~0.5 s at 200 elements)."""


@dataclass(frozen=True)
class Layout:
    """Where things are in q."""

    n_elements: int
    n_free_nodes: int  # cable nodes in q
    end: str  # "pinned", "rigid-link", "point", "free" or "fixed"
    section_elements: tuple[int, ...]

    @property
    def n_body(self) -> int:
        return 6 if self.end in ("pinned", "rigid-link") else 0

    @property
    def nq(self) -> int:
        return 3 * self.n_free_nodes + self.n_body

    @property
    def body_slice(self) -> slice:
        return slice(3 * self.n_free_nodes, self.nq)

    @property
    def is_rigid(self) -> bool:
        return self.n_body == 6


@dataclass
class System:
    """A built cable-body model: symbolic Functions plus the numbers that feed them.

    residual(q, v, a, tow, p) -> residual [nq]: zero on a motion of the system; tow is the
        ship's tow point [x (m), v (m/s), a (m/s^2)], global, 9 entries.
    observe(q, v, a, tow, p) -> nodes [3 x (N+1), m], node_velocity [3 x (N+1), m/s],
        tension [N elements, N], energy [J, strain], body_position [3, m], body_euler [3, rad].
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

    @property
    def prefers_sx(self) -> bool:
        """Whether solvers should work on `residual_sx` (small and medium models)."""
        return self.layout.n_elements <= EXPAND_LIMIT

    def symbolic_residual(self, sx: bool | None = None):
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
            raise KeyError(f"no parameter {name!r}; known: {known}") from None

    def with_parameters(self, **values: float) -> np.ndarray:
        """A copy of p with named entries replaced (names with '.' written as '__')."""
        p = self.parameters.copy()
        for name, value in values.items():
            p[self.parameter_index(name.replace("__", "."))] = value
        return p

    def force_scale(self, p: np.ndarray | None = None) -> float:
        """A force [N] against which residuals are judged: the system's total wet weight
        plus 1e-6 EA of each section (so that a weightless cable still has a scale)."""
        p = self.parameters if p is None else p
        P = dict(zip(self.parameter_names, p, strict=True))
        rho, g = P["environment.water_density"], P["environment.gravity"]
        scale = 1.0
        for s in range(len(self.layout.section_elements)):
            get = lambda f, s=s: P[f"cable.sections.{s}.{f}"]  # noqa: E731
            wet = abs(get("mass_per_length") - rho * np.pi * get("diameter") ** 2 / 4) * g
            scale += wet * get("length") + 1e-6 * get("axial_stiffness")
        return float(scale + P.get("body.mass", 0.0) * g)

    def rigid_motion(self, q, tow_point, velocity, turn_rate):
        """Generalized (v, a) of the whole system moving rigidly with the tow point: translating
        at `velocity` [m/s] and turning at `turn_rate` [rad/s, + to starboard] about the vertical
        through the turning centre. Every point then moves at v = U + W x (x - x0) and
        accelerates at W x v, W = (0, 0, turn_rate); the body's Euler rates are (0, 0,
        turn_rate). Symbolic or numeric; turn_rate = 0 is the straight tow."""
        lay = self.layout
        points = ca.reshape(q[: 3 * lay.n_free_nodes], 3, lay.n_free_nodes)
        if lay.is_rigid:
            points = ca.horzcat(points, q[lay.body_slice][:3])
        ez = ca.DM([0, 0, 1])

        def turn(w):
            return turn_rate * ca.vertcat(-w[1, :], w[0, :], ca.DM.zeros(1, w.shape[1]))

        U = ca.repmat(ca.vertcat(*[velocity[i] for i in range(3)]), 1, points.shape[1])
        vel = U + turn(points - ca.repmat(tow_point, 1, points.shape[1]))
        acc = turn(vel)
        v, a = ca.vec(vel), ca.vec(acc)
        if lay.is_rigid:  # after the CG velocity: Euler rates (0, 0, turn rate), constant
            v = ca.vertcat(v, turn_rate * ez)
            a = ca.vertcat(a, 0 * ez)
        return v, a

    def translation_velocity(self, velocity) -> np.ndarray:
        """Generalized velocity v of the whole system translating at `velocity` [m/s]."""
        v = np.tile(np.asarray(velocity, float), self.layout.n_free_nodes)
        if self.layout.is_rigid:
            v = np.concatenate([v, velocity, np.zeros(3)])
        return v


def scenario_parameters(sc: Scenario) -> tuple[list[str], list[float]]:
    """(names, values) of the parameter vector p a scenario defines (same order as
    `System.parameter_names`): models of the same structure share the names."""
    env = sc.environment
    names = ["environment.water_density", "environment.gravity"]
    values = [env.water_density, env.gravity]
    names += [f"environment.current[{i}]" for i in range(3)]
    values += list(env.current)
    for s, sec in enumerate(sc.cable.sections):
        cn, ct = _drag_scales(sec.drag)
        vals = (
            sec.axial_stiffness,
            sec.mass_per_length,
            sec.diameter,
            sec.added_mass_coefficient,
            cn,
            ct,
        )
        names.append(f"cable.sections.{s}.length")
        values.append(sec.length)
        names += [f"cable.sections.{s}.{f}" for f in SECTION_FIELDS]
        values += list(vals)
    names += ["cable.damping.mass", "cable.damping.stiffness"]
    values += [sc.cable.damping.mass, sc.cable.damping.stiffness]
    body = sc.body
    if body.type == "rigid":
        flat = {
            "mass": body.mass,
            "volume": body.volume,
            **dict(zip(("Ixx", "Iyy", "Izz"), body.inertia, strict=True)),
            **dict(
                zip(
                    ("buoyancy_x", "buoyancy_y", "buoyancy_z"), body.centre_of_buoyancy, strict=True
                )
            ),
            **dict(zip(("tow_point_x", "tow_point_y", "tow_point_z"), body.tow_point, strict=True)),
            "reference_area": body.reference_area,
            "reference_length": body.reference_length,
            **body.coefficients.model_dump(),
        }
        names += [f"body.{n}" for n in RIGID_PARAMETERS]
        values += [flat[n] for n in RIGID_PARAMETERS]
    elif body.type == "point":
        names += [f"body.{n}" for n in POINT_PARAMETERS]
        values += [getattr(body, n) for n in POINT_PARAMETERS]
    elif body.type == "fixed":
        names += [f"body.position[{i}]" for i in range(3)]
        values += list(body.position)
    return names, [float(v) for v in values]


def _drag_scales(drag) -> tuple[float, float]:
    """(normal, tangential) multipliers of a drag law: D0, (Cn, Ct) or 1 for tables."""
    if drag.law == "crossflow":
        return drag.normal, drag.tangential
    if drag.law == "table":
        return 1.0, 1.0
    return drag.scale, drag.scale


def _drag_law(drag) -> DragLaw:
    if drag.law == "table":
        return DragLaw("table", tuple(drag.angle_deg), tuple(drag.normal), tuple(drag.tangential))
    return DragLaw(drag.law)


def section_element(scenario: Scenario, s: int) -> ca.Function:
    """The element Function of section s (one per section: laws differ between sections)."""
    cab = scenario.cable
    law = _drag_law(cab.sections[s].drag)
    return element_function(law, cab.drag_speed, cab.compression, cab.slack_blend, cab.quadrature)


def section_parameters(P, s: int, n: int):
    """Element parameter column (ELEMENT_PARAMETERS) of section s with n elements, from a
    mapping of parameter names to values (numbers or symbols)."""
    return ca.vertcat(
        P[f"cable.sections.{s}.length"] / n,
        *(P[f"cable.sections.{s}.{f}"] for f in SECTION_FIELDS),
        P["cable.damping.mass"],
        P["cable.damping.stiffness"],
    )


def _rigid_link(x_end, qb, pb, stiffness):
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


def build_system(scenario: Scenario) -> System:
    """Assemble the scenario's model into CasADi Functions (one element Function, mapped)."""
    sc = scenario
    cab = sc.cable
    n_sec = [s.elements for s in cab.sections]
    N = sum(n_sec)
    end = sc.body.coupling if sc.body.type == "rigid" else sc.body.type
    n_free = N - 1 if end in ("pinned", "fixed") else N
    layout = Layout(N, n_free, end, tuple(n_sec))
    names, values = scenario_parameters(sc)
    p = ca.MX.sym("p", len(names))
    P = {n: p[i] for i, n in enumerate(names)}
    env = p[0:5]

    q, v, a = (ca.MX.sym(s, layout.nq) for s in "qva")
    tow = ca.MX.sym("tow", 9)
    free = [ca.reshape(w[: 3 * n_free], 3, n_free) for w in (q, v, a)]
    body_res = ca.MX.zeros(layout.n_body)
    if end == "pinned":
        rigid = rigid_body_function()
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
        point = point_body_function()
        pb = ca.vertcat(*(P[f"body.{n}"] for n in POINT_PARAMETERS))
        r_point = point(X[:, N], V[:, N], A[:, N], pb, env)
        cable_rows = ca.horzcat(cable_rows[:, :-1], cable_rows[:, -1] + r_point)
    elif end == "pinned":
        body_res = body_res + J.T @ node_force[:, N]
    elif end == "rigid-link":
        rigid = rigid_body_function()
        pb = ca.vertcat(*(P[f"body.{n}"] for n in RIGID_PARAMETERS))
        qb, vb, ab = (w[layout.body_slice] for w in (q, v, a))
        body_res = rigid(qb, vb, ab, pb, env)[0]
        ea = RIGID_LINK_STIFFNESS * P[f"cable.sections.{len(n_sec) - 1}.axial_stiffness"]
        f_link, link_body = _rigid_link(X[:, N], qb, pb, ea)
        cable_rows = ca.horzcat(cable_rows[:, :-1], cable_rows[:, -1] + f_link)
        body_res = body_res + link_body
    residual = ca.vertcat(ca.vec(cable_rows), body_res)

    if layout.is_rigid:
        body_position, body_euler = q[layout.body_slice][:3], q[layout.body_slice][3:]
    else:
        body_position, body_euler = X[:, N], ca.MX.zeros(3)
    args = [q, v, a, tow, p]
    arg_names = ["q", "v", "a", "tow", "p"]
    res_f = ca.Function("residual", args, [residual], arg_names, ["residual"])
    obs_f = ca.Function(
        "observe",
        args,
        [X, V, ca.horzcat(*t_cols), ca.sum2(ca.horzcat(*e_cols)), body_position, body_euler],
        arg_names,
        ["nodes", "node_velocity", "tension", "energy", "body_position", "body_euler"],
    )
    return System(sc, layout, res_f, obs_f, tuple(names), np.array(values))
