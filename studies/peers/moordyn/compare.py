"""towopt side by side with MoorDyn v2 on the same physical problem (from one scenario).

Run: pip install -e ".[peers]" && python studies/peers/moordyn/compare.py
Writes REPORT.md, uturn_histories.png and accuracy_speed.png here; every number in the report
comes from this run (about 5 min on 2 cores with the compiled models cached).
(a) steady straight tow of the nine paper configurations (MoorDyn by time stepping the towed
system to steady state; its IC solver has no currents): element tension against element
tension, end force against end force, and what MoorDyn's API reports, measured;
(b) the 460 m U-turn at 10 kn; (c) wall time for 2000 s at equal accuracy: both codes' body
depth errors against one common reference, timings the median of alternating repeats.

Frames: towopt X forward, Y starboard, Z down; MoorDyn z up. Forces and velocities go from one
to the other by (x, y, z) -> (x, y, -z), positions also SURFACE_CLEARANCE lower in MoorDyn
(below its water surface); every vector below is in towopt's frame.
"""

import os
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import moordyn  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from translate import peer_scenario_data  # noqa: E402

from towopt import (  # noqa: E402
    KNOT,
    Newmark,
    SimulationError,
    Simulator,
    build_system,
    parse_scenario,
    solve_steady,
)
from towopt.cable import ELEMENT_PARAMETERS  # noqa: E402
from towopt.moordyn import moordyn_input  # noqa: E402
from towopt.sea import ENVIRONMENT_PARAMETERS  # noqa: E402
from towopt.system import section_element  # noqa: E402
from towopt.towpath import Leg, build_tow_path, legs_path  # noqa: E402

HERE = Path(__file__).parent
CONFIGS = {125: (0.0, 0), 293: (168.0, 5), 460: (335.0, 9)}  # total length: bare m, elements
SPEEDS = (5, 10, 15)  # [kn]
UTURN = {"type": "uturn", "speed_knots": 10.0, "radius": 1000.0, "turn_start": 200.0}

SURFACE_CLEARANCE = 1.0  # [m] the MoorDyn system this far below its water surface (z = 0)
STEADY_DTM = 0.005  # [s] MoorDyn internal step in (a) and (b)
MOORDYN_FINE_DTM = {2: 0.001, 4: 0.0005}  # [s] its internal step on refined meshes (stable)
STEADY_RAMP = 100.0  # [s] (a): the tow point's speed ramp from rest
STEADY_TIME = 1200.0  # [s] (a): MoorDyn's run to steady state
STEADY_REFINE = (1, 2, 4)  # (a): element count factors of the mesh refinement study
DRIFT_WINDOW = 100.0  # [s] (a): body depth change over the run's last window: is it steady?
SPINUP = 1200.0  # [s] (b), (c): MoorDyn towed from rest to the path's start
UTURN_TIME = 1400.0  # [s] (b)
UTURN_DT = 0.1  # [s] (b): towopt's step and MoorDyn's coupling step

TIMED = 2000.0  # [s] (c): simulated time of a timed run
SAMPLE = 10.0  # [s] (c): error sampling interval
COUPLING = 0.5  # [s] (c): MoorDyn coupling step
TOWOPT_SCAN = {f: (0.1, 0.5, 1.0, 2.0, 5.0) for f in (1, 2, 4)}  # (c): factor: dt [s]
MOORDYN_SCAN = {1: (0.004, 0.008, 0.012, 0.016), 2: (0.001, 0.002, 0.003), 4: (0.0005,)}
REFERENCE_REFINE = 8  # (c): the reference: towopt with 8x the elements of every section ...
REFERENCE_DT = 0.05  # [s] ... at this step
REFERENCE_EVERY = 20  # steps per output of the reference runs (one compiled chunk for both)
CHECK_DT = 0.1  # [s] (c): the reference mesh again at this step
CHECK_REFINE = 4  # (c): and this mesh at the reference step: the mesh convergence
TIMED_LEVELS = (1, 2)  # (c): equal accuracy: as accurate as MoorDyn at these mesh factors
REPEATS = 9  # (c): alternating timed repeats (towopt, MoorDyn, towopt, ...)
QUIET_CORES = 0.3  # (c): timing starts once other processes use fewer cores than this ...
QUIET_WINDOW = 15.0  # [s] ... over this window ...
QUIET_WAIT = 600.0  # [s] ... or after this long a wait


def _flip(v):
    """towopt (Z down) <-> MoorDyn (z up)."""
    v = np.asarray(v, float)
    return np.array([v[0], v[1], -v[2]])


def _pct(a, b):
    return 100.0 * (a - b) / b


def _norm(v):
    return float(np.linalg.norm(v))


class MoorDynModel:
    """A MoorDyn system from a towopt scenario; its tow point a coupled point, its lines one
    per section (line 1 at the tow point, each line's node 0 at its lower end)."""

    def __init__(self, scenario, dtm, clearance=None):
        self.clearance = SURFACE_CLEARANCE if clearance is None else clearance
        self.folder = tempfile.TemporaryDirectory()  # the input file; MoorDyn writes there too
        path = Path(self.folder.name) / "lines.txt"
        path.write_text(moordyn_input(scenario, dt=dtm, clearance=self.clearance))
        self.system = moordyn.Create(str(path))
        n = len(scenario.cable.sections)
        self.lines = [moordyn.GetLine(self.system, i + 1) for i in range(n)]  # top first
        self.tow_point = moordyn.GetPoint(self.system, 1)
        self.body = moordyn.GetPoint(self.system, n + 1)
        self.step_force = np.zeros(3)

    def start(self, x, v):
        moordyn.Init(self.system, list(self._position(x)), list(_flip(v)))
        self.segments = [moordyn.GetLineN(line) for line in self.lines]
        self.segment_length = [
            moordyn.GetLineUnstretchedLength(line) / n
            for line, n in zip(self.lines, self.segments, strict=True)
        ]
        self.ea = [moordyn.GetLineConstantEA(line) for line in self.lines]

    def _position(self, x):
        """towopt position -> MoorDyn's, `clearance` below MoorDyn's water surface."""
        return _flip(x) - [0.0, 0.0, self.clearance]

    def _towopt_position(self, p):
        return _flip(np.add(p, [0.0, 0.0, self.clearance]))

    def step(self, x, v, t, dt):
        """One coupling step from t: MoorDyn moves the coupled point from x at velocity v."""
        force = moordyn.Step(self.system, list(self._position(x)), list(_flip(v)), t, dt)
        self.step_force = _flip(force)

    def strain_tensions(self):
        """EA (stretched / unstretched length - 1) of every segment from the node positions,
        top to bottom [N]."""
        out = []
        for line, n, length, ea in zip(
            self.lines, self.segments, self.segment_length, self.ea, strict=True
        ):
            r = np.array([moordyn.GetLineNodePos(line, i) for i in range(n + 1)])
            stretched = np.linalg.norm(np.diff(r, axis=0), axis=1)
            out.append(ea * (stretched / length - 1)[::-1])
        return np.concatenate(out)

    def sample(self):
        """What MoorDyn reports now, vectors in towopt's frame."""
        top, bottom, n_top = self.lines[0], self.lines[-1], self.segments[0]
        load = np.add(moordyn.GetLineNodeWeight(top, n_top), moordyn.GetLineNodeDrag(top, n_top))
        return {
            "tow_point_position": self._towopt_position(moordyn.GetPointPos(self.tow_point)),
            "body_position": self._towopt_position(moordyn.GetPointPos(self.body)),
            "fairlead_tension": moordyn.GetLineFairTen(top),
            "bottom_segment_tension": _norm(moordyn.GetLineNodeTen(bottom, 0)),
            "strain_tension": self.strain_tensions(),
            "tow_point_force": _flip(moordyn.GetPointForce(self.tow_point)),
            "step_force": self.step_force,
            "top_segment_pull": -_flip(moordyn.GetLineNodeTen(top, n_top)),
            "top_node_load": _flip(load),
            "body_force": _flip(moordyn.GetLineNodeForce(bottom, 0)),
            "body_net_force": _flip(moordyn.GetPointForce(self.body)),
            "top_node_drag": _flip(moordyn.GetLineNodeDrag(top, n_top)),
            "top_node_velocity": _flip(moordyn.GetLineNodeVel(top, n_top)),
            "top_segment": _flip(moordyn.GetLineNodePos(top, n_top))
            - _flip(moordyn.GetLineNodePos(top, n_top - 1)),
        }

    def close(self):
        moordyn.Close(self.system)
        self.folder.cleanup()


def spun_up(tow_path, spinup):
    """state(t) -> (x, v): from rest along the path's initial heading, the speed ramped over
    the first half of `spinup` s, reaching the path's start at its speed at t = spinup, then
    the path. MoorDyn's initial-condition solver has no flow: this is how it reaches the
    steady tow that towopt starts from."""
    x0, v0, _ = tow_path.state(0.0)
    speed = _norm(v0)
    heading = float(np.arctan2(v0[1], v0[0]))
    ramp = legs_path([Leg(1e7)], 0.0, heading, spinup / 2, speed_changes=((0.0, speed),))
    shift = x0 - ramp.state(spinup)[0]

    def state(t):
        if t < spinup:
            x, v, _ = ramp.state(t)
            return x + shift, v
        x, v, _ = tow_path.state(t - spinup)
        return x, v

    return state


def drive(md, state, duration, coupling_dt, every, timed_from=0.0):
    """Step md along state(t) -> (x, v) for `duration` s, each coupling step from the state at
    its start; sample it every `every` s from `timed_from` on (times counted from there).
    Returns (samples: dict of arrays with "time", or None if MoorDyn went unstable; wall
    time [s] of the steps from timed_from to the end, the tow path evaluated beforehand)."""
    n_steps = int(round(duration / coupling_dt))
    starts = [state(i * coupling_dt) for i in range(n_steps)]
    per_sample = int(round(every / coupling_dt))
    first_timed = int(round(timed_from / coupling_dt))
    md.start(*starts[0])
    rows = []
    clock = time.perf_counter()
    try:
        for i, (x, v) in enumerate(starts):
            if i == first_timed:
                clock = time.perf_counter()
            md.step(x, v, i * coupling_dt, coupling_dt)
            done = i + 1 - first_timed  # steps since timed_from
            if done >= 0 and done % per_sample == 0:
                row = md.sample()
                depth = row["body_position"][2]
                if not np.all(np.isfinite(row["body_position"])) or abs(depth) > 1e5:
                    return None, time.perf_counter() - clock
                rows.append({"time": done * coupling_dt, **row})
    except RuntimeError:  # MoorDyn's own NaN detection: the explicit scheme went unstable
        return None, time.perf_counter() - clock
    finally:
        wall = time.perf_counter() - clock
        md.close()
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}, wall


def steady_case(bare, n, knots, refine=1, clearance=None):
    """towopt's steady solution and MoorDyn's end of a straight tow from rest."""
    sc = parse_scenario(peer_scenario_data(bare, n, knots, refine=refine))
    system = build_system(sc)
    res = solve_steady(system)
    ramp = legs_path([Leg(1e6)], 0.0, 0.0, STEADY_RAMP, speed_changes=((0.0, knots * KNOT),))
    md = MoorDynModel(sc, MOORDYN_FINE_DTM.get(refine, STEADY_DTM), clearance)

    def state(t):
        x, v, _ = ramp.state(t)
        return x, v

    out, _ = drive(md, state, STEADY_TIME, UTURN_DT, DRIFT_WINDOW)
    assert sum(md.segments) == system.layout.n_elements  # element against element needs this
    end = {k: v[-1] for k, v in out.items()}
    end["drift"] = abs(out["body_position"][-1, 2] - out["body_position"][-2, 2])
    end["layback"] = end["tow_point_position"][0] - end["body_position"][0]
    section = sc.cable.sections[0]
    area = np.pi * section.diameter**2 / 4
    wet_weight = (section.mass_per_length - sc.environment.water_density * area) * (
        sc.environment.gravity
    )
    end["half_segment_weight"] = wet_weight * md.segment_length[0] / 2
    end["drag_length_ratio"] = _norm(end["top_node_drag"]) / _norm(
        crossflow_drag(sc, end["top_segment"], end["top_node_velocity"]) * md.segment_length[0] / 2
    )
    end["top_strain"] = _norm(end["top_segment"]) / md.segment_length[0] - 1
    return res, end, system.layout.n_elements


def towopt_drag_stretch(strain):
    """towopt's drag on one element of the top section stretched by `strain`, over its drag
    at zero strain, both moving at tow speed with the same direction (no weight, EA = 0:
    the element's residual is its drag alone)."""
    sc = parse_scenario(peer_scenario_data(335.0, 9, 10.0))
    sec = sc.cable.sections[0]
    element = section_element(sc, 0)
    length = sec.length / sec.elements
    pe = dict.fromkeys(ELEMENT_PARAMETERS, 0.0) | {
        "length": length,
        "mass_per_length": sec.mass_per_length,
        "diameter": sec.diameter,
        "added_mass_coefficient": sec.added_mass_coefficient,
        "drag_normal": sec.drag.normal,
        "drag_tangential": sec.drag.tangential,
    }  # EA, damping and payout 0
    env = build_system(sc).parameters[: len(ENVIRONMENT_PARAMETERS)].copy()
    env[ENVIRONMENT_PARAMETERS.index("gravity")] = 0.0  # no weight
    velocity = np.tile([10.0 * KNOT, 0.0, 0.0], 2)
    direction = np.array([np.cos(0.5), 0.0, np.sin(0.5)])  # an oblique element

    def drag(e):
        x = np.concatenate([np.zeros(3), (1 + e) * length * direction])
        r = element(x, velocity, np.zeros(6), list(pe.values()), env)[0]
        return _norm(np.array(r).ravel())

    return drag(strain) / drag(0.0)


def crossflow_drag(scenario, segment, velocity):
    """Drag per unit length [N/m] on the top section moving at `velocity` in still water
    along `segment`: 1/2 rho d (Cn |vn| vn + Ct |vt| vt), v the flow relative to the cable."""
    sec, rho = scenario.cable.sections[0], scenario.environment.water_density
    t = segment / _norm(segment)
    flow = -np.asarray(velocity)
    vt = (flow @ t) * t
    vn = flow - vt
    return (
        0.5
        * rho
        * sec.diameter
        * (sec.drag.normal * _norm(vn) * vn + sec.drag.tangential * _norm(vt) * vt)
    )


def steady_comparison(lines):
    rows = []
    for L, (bare, n) in CONFIGS.items():
        for knots in SPEEDS:
            res, md, n_elements = steady_case(bare, n, knots)
            rows.append((f"{L} m", f"{knots} kn", res, md, n_elements))
            print(f"steady {L} m {knots} kn done", flush=True)
    label = "| cable | speed |"
    lines += [
        "## (a) Steady straight tow, nine configurations",
        "",
        f"MoorDyn: tow point driven from rest to the speed by a {STEADY_RAMP:.0f} s smooth ramp,",
        f"{STEADY_TIME:.0f} s in all (RK2, dtM = {STEADY_DTM} s, coupling step {UTURN_DT} s);",
        "towopt: Newton on the steady equations. MoorDyn's system runs "
        f"{SURFACE_CLEARANCE:g} m below its water surface",
        "(see the end of this section). Element counts: MoorDyn's segments equal",
        "towopt's elements in every case (checked: "
        + ", ".join(f"{r[0]}: {r[4]}" for r in rows[:: len(SPEEDS)])
        + "). 'drift': MoorDyn's body depth",
        f"change over the last {DRIFT_WINDOW:.0f} s (how steady its end state is).",
        "",
        "### Shape",
        "",
        label + " depth towopt [m] | MoorDyn [m] | diff [m] | layback towopt [m] |"
        " MoorDyn [m] | diff [m] | diff [%] | MoorDyn drift [m] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for L, kn, res, md, _ in rows:
        depth_md = md["body_position"][2]
        lines.append(
            f"| {L} | {kn} | {res.depth:.2f} | {depth_md:.2f} | {res.depth - depth_md:+.3f} | "
            f"{res.layback:.2f} | {md['layback']:.2f} | {res.layback - md['layback']:+.3f} | "
            f"{_pct(res.layback, md['layback']):+.2f} | {md['drift']:.1e} |"
        )
    lines += [
        "",
        "### Element tension against element tension",
        "",
        "towopt `element_tension` (EA eps of each element) against MoorDyn's segment tension:",
        "top element against `GetLineFairTen` of line 1, bottom element against",
        "|`GetLineNodeTen`(bottom line, node 0)|, and every element against EA (stretched /",
        "unstretched length - 1) of MoorDyn's segments from its node positions.",
        "",
        label + " top towopt [N] | MoorDyn [N] | diff [%] | bottom towopt [N] | MoorDyn [N] |"
        " diff [%] | largest diff over all elements [%] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for L, kn, res, md, _ in rows:
        top_to, bottom_to = res.element_tension[0], res.element_tension[-1]
        every = np.abs(_pct(res.element_tension, md["strain_tension"])).max()
        lines.append(
            f"| {L} | {kn} | {top_to:.1f} | {md['fairlead_tension']:.1f} | "
            f"{_pct(top_to, md['fairlead_tension']):+.3f} | {bottom_to:.1f} | "
            f"{md['bottom_segment_tension']:.1f} | "
            f"{_pct(bottom_to, md['bottom_segment_tension']):+.4f} | {every:.3f} |"
        )
    lines += [
        "",
        "### End force against end force",
        "",
        "The force the cable exerts on the tow point: towopt `tow_point_force` against",
        "MoorDyn's force on the coupled point (`GetPointForce`); on the body: towopt",
        "`body_force` against MoorDyn's net force on the bottom line's end node",
        "(`GetLineNodeForce`(bottom line, 0)).",
        "|dF|: magnitude of the vector difference. Last column: the previous report's",
        "comparison, towopt's end force against MoorDyn's fairlead (segment) tension.",
        "",
        label + " tow point towopt [N] | MoorDyn [N] | diff [%] | abs dF [N] |"
        " body towopt [N] | MoorDyn [N] | diff [%] | abs dF [N] |"
        " towopt end force vs MoorDyn fairlead tension [%] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for L, kn, res, md, _ in rows:
        tow_md, body_md = _norm(md["tow_point_force"]), _norm(md["body_force"])
        lines.append(
            f"| {L} | {kn} | {res.tension_tow_point:.1f} | {tow_md:.1f} | "
            f"{_pct(res.tension_tow_point, tow_md):+.3f} | "
            f"{_norm(res.tow_point_force - md['tow_point_force']):.1f} | "
            f"{res.tension_body:.1f} | {body_md:.1f} | {_pct(res.tension_body, body_md):+.4f} | "
            f"{_norm(res.body_force - md['body_force']):.2f} | "
            f"{_pct(res.tension_tow_point, md['fairlead_tension']):+.2f} |"
        )
    lines += [
        "",
        "### What MoorDyn's API reports, measured",
        "",
        "Columns: (1) `GetLineFairTen` minus the top segment's EA (stretched / unstretched - 1)",
        "from node positions; (2) |`GetPointForce`(tow point)| minus `GetLineFairTen`; (3)",
        "|W + D| of the top node (`GetLineNodeWeight` + `GetLineNodeDrag`); (4) half a top",
        "segment's wet weight from the line properties; (5) |`GetPointForce`(tow point) -",
        "(-`GetLineNodeTen`(top node) + W + D)|; (6) |forces returned by `Step` -",
        "`GetPointForce`(tow point)|; (7) |`GetLineNodeTen`(bottom line, 0)| minus the bottom",
        "segment's EA strain; (8) |`GetPointForce`(body)| (its net force: zero when steady);",
        "(9) |`GetLineNodeDrag`(top node)| / |the crossflow drag per unit length (the same",
        "coefficients, the top segment's direction, the node's velocity) x half the top",
        "segment's unstretched length|: 1 if MoorDyn's drag is on the unstretched length,",
        "1 / (1 + strain) if on the stretched one; (10) the top segment's strain.",
        "",
        label + " (1) [N] | (2) [N] | (3) [N] | (4) [N] | (5) [N] | (6) [N] | (7) [N] | (8) [N] |"
        " (9) | (10) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for L, kn, _, md, _ in rows:
        tow = md["tow_point_force"]
        lines.append(
            f"| {L} | {kn} | {md['fairlead_tension'] - md['strain_tension'][0]:+.2e} | "
            f"{_norm(tow) - md['fairlead_tension']:+.1f} | {_norm(md['top_node_load']):.1f} | "
            f"{md['half_segment_weight']:.1f} | "
            f"{_norm(tow - md['top_segment_pull'] - md['top_node_load']):.1e} | "
            f"{_norm(md['step_force'] - tow):.1e} | "
            f"{md['bottom_segment_tension'] - md['strain_tension'][-1]:+.2e} | "
            f"{_norm(md['body_net_force']):.1e} | {md['drag_length_ratio']:.6f} | "
            f"{md['top_strain']:.2e} |"
        )
    L, kn, res, md, _ = rows[len(rows) - 2]  # 460 m at 10 kn
    raw = md["tow_point_force"] * [1, 1, -1]  # back in MoorDyn's frame
    along = "aft" if res.tow_point_force[0] < 0 and raw[0] < 0 else "NOT aft in both"
    down = "down" if res.tow_point_force[2] > 0 and raw[2] < 0 else "NOT down in both"
    lines += [
        "",
        f"Signs and frames, {L} at {kn}: MoorDyn's `GetPointForce`(tow point) in its own frame",
        f"(z up) is ({raw[0]:.1f}, {raw[1]:.1f}, {raw[2]:.1f}) N; towopt's `tow_point_force`",
        f"(Z down) is ({', '.join(f'{c:.1f}' for c in res.tow_point_force)}) N: both pull "
        f"{along} and {down} on the tow point.",
        "",
    ]
    bare, n = CONFIGS[460]
    _, at_surface, _ = steady_case(bare, n, 10, clearance=0.0)
    lines += [
        f"Water surface: the MoorDyn system runs {SURFACE_CLEARANCE:g} m below MoorDyn's water "
        "surface (towopt has none). With the",
        f"tow point at the surface instead (460 m, 10 kn), column (9) is "
        f"{at_surface['drag_length_ratio']:.6f} and the top node's",
        f"|W + D| {_norm(at_surface['top_node_load']):.1f} N (against "
        f"{_norm(md['top_node_load']):.1f} N); the tow-point force changes by",
        f"{_norm(at_surface['tow_point_force']) - _norm(md['tow_point_force']):+.2f} N. "
        "*Interpretation:* MoorDyn counts a segment touching the surface as partly",
        "out of the water.",
        "",
    ]
    summary = {
        "depth [m]": max(abs(r[2].depth - r[3]["body_position"][2]) for r in rows),
        "layback [m]": max(abs(r[2].layback - r[3]["layback"]) for r in rows),
        "top element tension [%]": max(
            abs(_pct(r[2].element_tension[0], r[3]["fairlead_tension"])) for r in rows
        ),
        "tow-point force magnitude [%]": max(
            abs(_pct(r[2].tension_tow_point, _norm(r[3]["tow_point_force"]))) for r in rows
        ),
        "body force magnitude [%]": max(
            abs(_pct(r[2].tension_body, _norm(r[3]["body_force"]))) for r in rows
        ),
    }
    lines += [
        "Largest |towopt - MoorDyn| over the nine cases: "
        + "; ".join(f"{k}: {v:.3g}" for k, v in summary.items())
        + ".",
        "",
    ]
    refinement, drag_length = refinement_study(lines)
    return {"rows": rows, "refinement": refinement, "drag_length": drag_length}


def refinement_study(lines):
    """The 460 m cable at 10 kn with every section's element count multiplied; returns
    {factor: (towopt result, MoorDyn end state)}."""
    bare, n = CONFIGS[460]
    lines += [
        "Mesh refinement, 460 m at 10 kn: both codes with the element (segment) count of",
        "every section multiplied; MoorDyn's dtM "
        + ", ".join(f"{MOORDYN_FINE_DTM.get(f, STEADY_DTM)} s at factor {f}" for f in STEADY_REFINE)
        + " (its explicit scheme",
        "needs a smaller step on shorter segments: see (c)'s scan).",
        "",
        "| factor | elements | top element towopt [N] | MoorDyn [N] | diff [%] |"
        " tow-point force towopt [N] | MoorDyn [N] | diff [%] | depth towopt [m] |"
        " MoorDyn [m] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    out = {}
    for refine in STEADY_REFINE:
        res, md, n_elements = steady_case(bare, n, 10, refine)
        out[refine] = res, md
        top_md, tow_md = md["fairlead_tension"], _norm(md["tow_point_force"])
        lines.append(
            f"| {refine} | {n_elements} | {res.element_tension[0]:.1f} | {top_md:.1f} | "
            f"{_pct(res.element_tension[0], top_md):+.3f} | {res.tension_tow_point:.1f} | "
            f"{tow_md:.1f} | {_pct(res.tension_tow_point, tow_md):+.3f} | {res.depth:.3f} | "
            f"{md['body_position'][2]:.3f} |"
        )
        print(f"refinement {refine} done", flush=True)
    finest = max(STEADY_REFINE)
    res = out[finest][0]
    sections = parse_scenario(peer_scenario_data(bare, n, 10, refine=finest)).cable.sections
    ea = np.concatenate([[sec.axial_stiffness] * sec.elements for sec in sections])
    strain = float(np.mean(res.element_tension / ea))
    scaled = peer_scenario_data(bare, n, 10, refine=finest)
    for section in scaled["cable"]["sections"]:
        section["drag"]["normal"] /= 1 + strain
        section["drag"]["tangential"] /= 1 + strain
    emulated = solve_steady(build_system(parse_scenario(scaled)))
    lines += [
        "",
        "Drag length: towopt's element drag at a strain of "
        f"{strain:.2e} over its drag unstrained, the same motion: "
        f"{towopt_drag_stretch(strain):.6f}",
        "(towopt applies the drag per unit length to the stretched element); MoorDyn's is on",
        "the unstretched segment (column (9) above). towopt with its drag coefficients divided",
        "by 1 + the mean strain,",
        f"at factor {finest}: depth {emulated.depth:.3f} m ({emulated.depth - res.depth:+.3f} m),"
        f" tow-point force {emulated.tension_tow_point:.1f} N "
        f"({_pct(emulated.tension_tow_point, res.tension_tow_point):+.3f} %).",
        "",
    ]
    return out, emulated.depth - res.depth


def towopt_simulator(scenario, dt, every, output_every=None):
    """A compiled-backend Newmark simulator with an output every `every` s (or every
    `output_every` steps)."""
    system = build_system(scenario)
    path = build_tow_path(scenario.tow)
    output_every = output_every or max(1, int(round(every / dt)))
    return Simulator(
        system, path, integrator=Newmark(), output_every=output_every, backend="compiled"
    )


def timed_towopt(sim, duration, dt):
    """(run, wall [s]) from the steady start (not timed), or (None, message) on failure."""
    start = sim.initial_state()
    clock = time.perf_counter()
    try:
        run = sim.run(duration, dt, initial=start)
    except SimulationError as exc:
        return None, str(exc).split(";")[0][:70]
    return run, time.perf_counter() - clock


def timed_moordyn(scenario, dtm, duration, coupling_dt, every):
    """(samples, wall [s] of the `duration` after the spin-up, which is not timed)."""
    md = MoorDynModel(scenario, dtm)
    state = spun_up(build_tow_path(scenario.tow), SPINUP)
    return drive(md, state, SPINUP + duration, coupling_dt, every, timed_from=SPINUP)


def uturn_comparison(lines):
    sc = parse_scenario(peer_scenario_data(335.0, 9, 10.0, UTURN))
    sim = towopt_simulator(sc, UTURN_DT, 1.0)
    run, _ = timed_towopt(sim, UTURN_TIME, UTURN_DT)
    md, _ = timed_moordyn(sc, STEADY_DTM, UTURN_TIME, UTURN_DT, 1.0)
    t = md["time"]

    def at(values):
        return np.stack([np.interp(t, run.time, c) for c in np.atleast_2d(values.T)], axis=-1)

    depth_to, depth_md = at(run.body_depth)[:, 0], md["body_position"][:, 2]
    top_to, bottom_to = at(run.element_tension[:, 0])[:, 0], at(run.element_tension[:, -1])[:, 0]
    tow_to, body_to = at(run.tow_point_force), at(run.body_force)
    tow_md, body_md = md["tow_point_force"], md["body_force"]
    path = build_tow_path(sc.tow)
    acceleration = np.array([path.state(s)[2] for s in t])
    mass = np.array(moordyn_point_mass(sc))
    inertia = np.linalg.norm(acceleration @ mass.T, axis=1)
    path_position = np.array([path.state(s)[0] for s in t])
    speed = _norm(path.state(0.0)[1])
    identity = np.linalg.norm(
        md["tow_point_force"] - md["top_segment_pull"] - md["top_node_load"], axis=1
    ).max()
    off_path = np.linalg.norm(md["tow_point_position"] - path_position, axis=1).max()

    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    axes[0].plot(run.time, run.body_depth, label="towopt")
    axes[0].plot(t, depth_md, "--", label="MoorDyn")
    axes[0].invert_yaxis()
    axes[0].set_ylabel("body depth [m]")
    axes[1].plot(run.time, run.tension_tow_point / 1e3, label="towopt |tow_point_force|")
    axes[1].plot(t, np.linalg.norm(tow_md, axis=1) / 1e3, "--", label="MoorDyn |GetPointForce|")
    axes[1].plot(run.time, run.element_tension[:, 0] / 1e3, label="towopt top element")
    axes[1].plot(t, md["fairlead_tension"] / 1e3, "--", label="MoorDyn GetLineFairTen")
    axes[1].set_ylabel("at the tow point [kN]")
    axes[2].plot(run.time, run.tension_body / 1e3, label="towopt |body_force|")
    axes[2].plot(t, np.linalg.norm(body_md, axis=1) / 1e3, "--", label="MoorDyn |node 0 force|")
    axes[2].plot(run.time, run.element_tension[:, -1] / 1e3, label="towopt bottom element")
    axes[2].plot(t, md["bottom_segment_tension"] / 1e3, "--", label="MoorDyn bottom segment")
    axes[2].set_ylabel("at the body [kN]")
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle("460 m cable, U-turn R = 1000 m at 10 kn, point body")
    fig.tight_layout()
    fig.savefig(HERE / "uturn_histories.png", dpi=110)
    plt.close(fig)

    def largest(a, b):
        diff = np.abs(a - b) if a.ndim == 1 else np.linalg.norm(a - b, axis=1)
        return diff.max()

    lines += [
        "## (b) 460 m U-turn at 10 kn",
        "",
        f"towopt: Newmark, dt = {UTURN_DT} s, from its steady tow; MoorDyn: dtM = {STEADY_DTM} s,",
        f"coupling step {UTURN_DT} s, after a {SPINUP:.0f} s spin-up from rest. Compared every 1 s",
        f"over {UTURN_TIME:.0f} s. Largest differences (towopt - MoorDyn):",
        "",
        "| quantity | largest diff | towopt range | MoorDyn range |",
        "|---|---:|---:|---:|",
    ]
    quantities = [
        ("body depth [m]", depth_to, depth_md, "{:.3f}"),
        ("top element tension / GetLineFairTen [N]", top_to, md["fairlead_tension"], "{:.0f}"),
        (
            "bottom element tension / bottom segment tension [N]",
            bottom_to,
            md["bottom_segment_tension"],
            "{:.0f}",
        ),
        ("tow-point force, abs of vector diff [N]", tow_to, tow_md, "{:.0f}"),
        ("body force, abs of vector diff [N]", body_to, body_md, "{:.1f}"),
    ]
    for name, a, b, fmt in quantities:
        ra = a if a.ndim == 1 else np.linalg.norm(a, axis=1)
        rb = b if b.ndim == 1 else np.linalg.norm(b, axis=1)
        lines.append(
            f"| {name} | {fmt.format(largest(a, b))} | "
            f"{fmt.format(ra.min())} to {fmt.format(ra.max())} | "
            f"{fmt.format(rb.min())} to {fmt.format(rb.max())} |"
        )
    lines += [
        "",
        "This script passes `Step` the tow path's state at the step's start; after each step",
        f"MoorDyn's coupled point is at most {off_path:.1e} m from the path's position at the "
        "step's end. *Interpretation:*",
        "MoorDyn moves the point on from the state passed; passing the end state, as the",
        f"previous script did, would put it a step ahead ({speed * UTURN_DT:.2f} m here).",
        "`GetPointForce`(tow point) - (-`GetLineNodeTen`(top node) + W + D) over the turn: at",
        f"most {identity:.1e} N, while the tow point accelerates: the coupled-point force has no",
        "inertia term. The coupled point's mass (`GetPointM`) times the tow point's acceleration",
        f"is at most {inertia.max():.1f} N here. Figure: `uturn_histories.png`.",
        "",
    ]


def moordyn_point_mass(scenario):
    """The coupled point's mass matrix [kg] (MoorDyn: the top node's mass + added mass)."""
    md = MoorDynModel(scenario, STEADY_DTM)
    x, v, _ = build_tow_path(scenario.tow).state(0.0)
    md.start(x, v)
    mass = np.array(moordyn.GetPointM(md.tow_point))
    md.close()
    flip = np.diag([1.0, 1.0, -1.0])
    return flip @ mass @ flip


def depth_error(time_, depth, reference):
    """max |body depth - reference| at the reference's samples [m]."""
    on = np.interp(reference["time"], time_, depth)
    return float(np.abs(on - reference["depth"]).max())


def uturn_scenario(refine=1):
    return parse_scenario(peer_scenario_data(335.0, 9, 10.0, UTURN, refine=refine))


def moordyn_depth(scenario, dtm, coupling_dt):
    """MoorDyn's body depth every SAMPLE s of a TIMED s run, and its wall time."""
    out, wall = timed_moordyn(scenario, dtm, TIMED, coupling_dt, SAMPLE)
    if out is None:
        return None, wall
    return {"time": out["time"], "depth": out["body_position"][:, 2], "note": ""}, wall


def towopt_depth(sim, dt):
    """towopt's body depth over a TIMED s run, and its wall time (or a failure message)."""
    run, wall = timed_towopt(sim, TIMED, dt)
    if run is None:
        return None, wall
    note = f"{run.attrs['halvings']} step halvings" if run.attrs["halvings"] else ""
    return {"time": run.time, "depth": run.body_depth, "note": note}, wall


def on_grid(sol):
    """The samples at multiples of SAMPLE s (where the candidates are sampled: no error from
    interpolating them between samples)."""
    keep = np.isclose(np.remainder(sol["time"] + 1e-6, SAMPLE), 1e-6, atol=1e-4)
    return {k: v[keep] if isinstance(v, np.ndarray) else v for k, v in sol.items()}


def change_error(time_, depth, reference):
    """max |(depth - its start) - (reference - its start)| [m]: the error in the depth change."""
    on = np.interp(reference["time"], time_, depth)
    return float(np.abs((on - on[0]) - (reference["depth"] - reference["depth"][0])).max())


class OtherCpu:
    """CPU time used by processes other than this one, from /proc/stat (Linux)."""

    def _busy(self):
        with open("/proc/stat") as f:
            jiffies = [int(x) for x in f.readline().split()[1:]]
        idle = jiffies[3] + jiffies[4]  # idle, iowait
        return (sum(jiffies[:8]) - idle) / os.sysconf("SC_CLK_TCK")

    def mark(self):
        return time.perf_counter(), self._busy(), time.process_time()

    def since(self, mark):
        """Cores used by other processes on average since `mark`."""
        wall, busy, own = mark
        return (self._busy() - busy - (time.process_time() - own)) / (time.perf_counter() - wall)


OTHERS = OtherCpu()


def quiet_start():
    """Wait (up to QUIET_WAIT s) until other processes use under QUIET_CORES cores over a
    QUIET_WINDOW s window; report lines on the load at the start of timing."""
    waited, start = 0.0, time.perf_counter()
    while True:
        mark = OTHERS.mark()
        time.sleep(QUIET_WINDOW)
        others = OTHERS.since(mark)
        waited = time.perf_counter() - start
        if others < QUIET_CORES or waited >= QUIET_WAIT:
            break
        print(f"waiting for a quiet machine: others use {others:.2f} cores", flush=True)
    return [
        f"Load at the start of timing: other processes used {others:.2f} of the "
        f"{os.cpu_count()} cores over the last {QUIET_WINDOW:.0f} s",
        f"(waited {waited:.0f} s for under {QUIET_CORES} cores, at most {QUIET_WAIT:.0f} s); load"
        f" average (1, 5, 15 min, this script included): "
        f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}.",
    ]


def candidates_scan(reference):
    """Both codes at each mesh factor over their step scans (a scan stops at its first
    failure): rows (code, factor, step, wall of one run, error, change error, note) and the
    towopt simulators by (factor, dt), built once and reused."""
    rows, sims = [], {}

    def add(code, factor, step, sol, wall):
        if sol is None:
            rows.append((code, factor, step, None, None, None, wall or "unstable (NaN)"))
            return False
        err = depth_error(sol["time"], sol["depth"], reference)
        change = change_error(sol["time"], sol["depth"], reference)
        rows.append((code, factor, step, wall, err, change, sol["note"]))
        print(rows[-1], flush=True)
        return True

    for factor, steps in TOWOPT_SCAN.items():
        sc = uturn_scenario(factor)
        for dt in steps:
            sims[factor, dt] = towopt_simulator(sc, dt, SAMPLE)
            if not add("towopt", factor, dt, *towopt_depth(sims[factor, dt], dt)):
                break
    for factor, steps in MOORDYN_SCAN.items():
        sc = uturn_scenario(factor)
        for dtm in steps:
            sol, wall = moordyn_depth(sc, dtm, COUPLING)
            if not add("MoorDyn", factor, dtm, sol, None if sol is None else wall):
                break
    return rows, sims


def cheapest(rows, code, tolerance):
    """The row of `code` meeting the tolerance at the least single-run wall time."""
    ok = [r for r in rows if r[0] == code and r[4] is not None and r[4] <= tolerance]
    return min(ok, key=lambda r: r[3]) if ok else None


def alternating_repeats(sims, towopt_row, moordyn_row):
    """Wall times [s] of REPEATS alternating runs: towopt, MoorDyn, towopt, MoorDyn, ..."""
    walls = {"towopt": [], "MoorDyn": []}
    _, factor_to, dt, *_ = towopt_row
    _, factor_md, dtm, *_ = moordyn_row
    sc_md = uturn_scenario(factor_md)
    for _ in range(REPEATS):
        walls["towopt"].append(towopt_depth(sims[factor_to, dt], dt)[1])
        walls["MoorDyn"].append(moordyn_depth(sc_md, dtm, COUPLING)[1])
        print("repeat", walls["towopt"][-1], walls["MoorDyn"][-1], flush=True)
    return walls


def work_precision_figure(rows, tolerances, n_elements, figure):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for code, style in (("towopt", "o-"), ("MoorDyn", "s--")):
        for factor in sorted({r[1] for r in rows if r[0] == code}):
            pts = [(r[3], r[4]) for r in rows if r[0] == code and r[1] == factor and r[4]]
            if pts:
                w, e = zip(*pts, strict=True)
                ax.loglog(w, e, style, label=f"{code}, {factor * n_elements} elements")
    for tol in tolerances:
        ax.axhline(tol, color="grey", lw=0.8)
    ax.set_xlabel(f"wall time for {TIMED:.0f} s simulated, one run [s]")
    ax.set_ylabel("max |body depth - reference| [m]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("460 m U-turn at 10 kn: error against the common reference")
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
    plt.close(fig)


def _fmt(x, spec):
    return "" if x is None else format(x, spec)


def accuracy_and_speed(lines, figure=HERE / "accuracy_speed.png"):
    """Section (c) into `lines`, its work-precision figure into `figure` (beside the report
    the lines go to: each report's figure from its own run)."""
    n_elements = build_system(uturn_scenario()).layout.n_elements
    fine = towopt_simulator(uturn_scenario(REFERENCE_REFINE), REFERENCE_DT, SAMPLE, REFERENCE_EVERY)
    reference = on_grid(towopt_depth(fine, REFERENCE_DT)[0])
    print("reference done", flush=True)
    excursion = reference["depth"].max() - reference["depth"].min()
    check_mesh = towopt_simulator(uturn_scenario(CHECK_REFINE), REFERENCE_DT, SAMPLE)
    step_check, _ = towopt_depth(fine, CHECK_DT)
    mesh_check, _ = towopt_depth(check_mesh, REFERENCE_DT)
    checks = {
        f"towopt, {REFERENCE_REFINE * n_elements} elements, dt = {CHECK_DT} s": step_check,
        f"towopt, {CHECK_REFINE * n_elements} elements, dt = {REFERENCE_DT} s": mesh_check,
    }
    print("checks done", flush=True)
    rows, sims = candidates_scan(reference)

    def moordyn_level(factor):
        """MoorDyn's accuracy at a mesh: its largest error over its stable steps there."""
        errors = [r[4] for r in rows if r[0] == "MoorDyn" and r[1] == factor and r[4] is not None]
        return max(errors) if errors else None

    levels = {f: moordyn_level(f) for f in TIMED_LEVELS}
    tolerances = [t for t in levels.values() if t is not None]
    work_precision_figure(rows, tolerances, n_elements, figure)
    mesh_change = depth_error(mesh_check["time"], mesh_check["depth"], reference)
    lines += [
        f"## (c) Wall time for {TIMED:.0f} s simulated at equal accuracy (460 m U-turn, 10 kn)",
        "",
        f"Common reference: towopt with {REFERENCE_REFINE}x the elements of every section "
        f"({REFERENCE_REFINE * n_elements} elements), Newmark, dt = {REFERENCE_DT} s. Why towopt's: it",
        "is the one of the two that can be refined this far within the run's time: towopt's",
        "implicit step need not shrink with the elements, MoorDyn's explicit one must (the",
        "scan: its stable dtM falls with the segment length, and its cost per simulated second",
        "grows with segments / dtM). MoorDyn's finest run in the scan shows how close its own",
        "refinement comes to the reference. Error: max |body depth - reference|,",
        f"every {SAMPLE:.0f} s over the {TIMED:.0f} s (reference depth excursion in the turn: "
        f"{excursion:.3f} m);",
        "'change error': the same for the depth change from the run's start (the dynamic",
        "response without the steady offset). The reference's own uncertainty:",
        "",
        "| solution | max abs depth difference from the reference [m] |",
        "|---|---:|",
        *(
            f"| {name} | {depth_error(sol['time'], sol['depth'], reference):.4f} |"
            for name, sol in checks.items()
        ),
        "",
        f"Estimated error of the reference (interpretation: second-order mesh convergence, "
        f"Richardson: the {CHECK_REFINE * n_elements}-element difference / 3): "
        f"{mesh_change / 3:.4f} m.",
        "",
        f"Candidates: both codes at {n_elements} elements (the production mesh) and finer.",
        "towopt: compiled backend (compiled before timing), Newmark (implicit), from its steady",
        "tow (the steady solve not timed); MoorDyn: RK2 (explicit), coupling step "
        f"{COUPLING} s ({TIMED / COUPLING:.0f} `Step` calls from Python), after a",
        f"{SPINUP:.0f} s spin-up from rest (not timed; the tow path evaluated before timing);",
        "each scan stops at its first failure. Wall times here: one run each (the timing below",
        f"is the repeated one). Figure: `{Path(figure).name}`.",
        "",
        "| code | elements | step [s] | wall, one run [s] | error [m] | change error [m] | note |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for code, factor, step, wall, err, change, note in rows:
        lines.append(
            f"| {code} | {factor * n_elements} | {step:g} | {_fmt(wall, '.3f')} | "
            f"{_fmt(err, '.4f')} | {_fmt(change, '.4f')} | {note} |"
        )
    lines += [
        "",
        "Equal accuracy: as accurate as MoorDyn at a mesh, i.e. max depth error <= MoorDyn's",
        "largest error over its stable steps at that mesh. At each such level, the candidate of",
        f"each code with the least one-run wall time, then {REPEATS} alternating repeats of the",
        "two (towopt, MoorDyn, towopt, ...) in this run. Ratio: MoorDyn / towopt wall time of",
        "each pair.",
        "",
        *quiet_start(),
        "",
        "| level | error <= [m] | towopt (elements, dt) | MoorDyn (elements, dtM) |"
        " towopt wall [s] median (min-max) | MoorDyn wall [s] median (min-max) |"
        " ratio median (min-max) |",
        "|---|---:|---|---|---:|---:|---:|",
    ]
    clock = OTHERS.mark()
    for factor, tol in levels.items():
        name = f"MoorDyn at {factor * n_elements} elements"
        to_row = md_row = None
        if tol is not None:
            to_row, md_row = cheapest(rows, "towopt", tol), cheapest(rows, "MoorDyn", tol)
        if to_row is None or md_row is None:
            lines.append(f"| {name} | {_fmt(tol, '.4f')} | no candidate | | | | |")
            continue
        walls = alternating_repeats(sims, to_row, md_row)
        ratio = np.array(walls["MoorDyn"]) / np.array(walls["towopt"])

        def spread(w, spec=".3f"):
            return f"{np.median(w):{spec}} ({np.min(w):{spec}}-{np.max(w):{spec}})"

        lines.append(
            f"| {name} | {tol:.4f} | {to_row[1] * n_elements}, {to_row[2]:g} s | "
            f"{md_row[1] * n_elements}, {md_row[2]:g} s | {spread(walls['towopt'])} | "
            f"{spread(walls['MoorDyn'])} | {spread(ratio, '.1f')} |"
        )
    others = OTHERS.since(clock)
    lines += [
        "",
        f"During the timing, other processes used {others:.2f} of the {os.cpu_count()} cores on"
        " average; load average",
        f"at its end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}.",
        "",
        *time_step_share(rows, n_elements),
    ]
    return {"rows": rows, "n_elements": n_elements}


STEP_SHARE = 0.1
"""A step's own error counts as small where it adds at most this fraction to the error of
the smallest step scanned at the same mesh (the mesh's own error) (`time_step_share`)."""


def time_step_share(rows, n_elements) -> list[str]:
    """How much of towopt's error the time step adds at each mesh of the scan, and what
    that leaves an adaptive step (the issue's lever): lines for the report."""
    lines = [
        "### The time step's share of the error (towopt's scan above)",
        "",
        "Per mesh: the error at the smallest step scanned (the mesh's own error, nearly), what",
        "each larger step adds to it, and the largest step up to which every step scanned adds",
        f"at most {STEP_SHARE:.0%} (its one-run wall).",
        "",
        "| elements | error at the smallest step [m] | added by the step: dt [s] +% |"
        f" steps adding <= {STEP_SHARE:.0%} up to [s] | its wall, one run [s] |",
        "|---:|---:|---|---:|---:|",
    ]
    for factor in sorted({r[1] for r in rows if r[0] == "towopt"}):
        scan = sorted((r for r in rows if r[0] == "towopt" and r[1] == factor and r[4] is not None),
                      key=lambda r: r[2])  # fmt: skip
        if not scan or scan[0][4] <= 0:
            continue
        base = scan[0][4]
        added = [(r[4] - base) / base for r in scan]
        within = scan[0]
        for r, a in zip(scan, added, strict=True):
            if a > STEP_SHARE:
                break
            within = r
        largest = " (the largest scanned)" if within is scan[-1] else ""
        lines.append(
            f"| {factor * n_elements} | {base:.4f} | "
            + ", ".join(f"{r[2]:g}: {a:+.2%}" for r, a in zip(scan, added, strict=True))
            + f" | {within[2]:g}{largest} | {within[3]:.3f} |"
        )
    lines += [
        "",
        "*Interpretation:* an adaptive step (a controller on a local error estimate, as",
        "OrcaFlex and WHOI Cable offer) lengthens the steps of calm phases while the fastest",
        "phase sets a fixed step. It pays where that fixed step is far below what the calm",
        "phases could take. Here a fixed step adds little to the mesh's own error up to the",
        "step in the fourth column (at least that: where it is the largest scanned), so a",
        "fixed-step run held to the mesh's accuracy can take it; an adaptive run can save at",
        "most that run's stepping wall (last column), and this scan measures nothing about the",
        "phases separately. Not built for that reason; runs with short events in long calm",
        "stretches (a winch stop, a snap load) would gain more and are not measured here.",
        "",
    ]
    return lines


def interpretation(lines, steady, timing):
    """What the measurements suggest: computed numbers, marked reasoning."""
    rows, refinement = steady["rows"], steady["refinement"]
    old_gap = [_pct(r[2].tension_tow_point, r[3]["fairlead_tension"]) for r in rows]
    own = [_norm(r[3]["tow_point_force"]) - r[3]["fairlead_tension"] for r in rows]
    like = [_pct(r[2].tension_tow_point, _norm(r[3]["tow_point_force"])) for r in rows]
    fair_vs_strain = max(abs(r[3]["fairlead_tension"] - r[3]["strain_tension"][0]) for r in rows)
    identity = max(
        _norm(r[3]["tow_point_force"] - r[3]["top_segment_pull"] - r[3]["top_node_load"])
        for r in rows
    )
    by_mesh = {
        f: _pct(res.tension_tow_point, _norm(md["tow_point_force"]))
        for f, (res, md) in refinement.items()
    }
    coarse, finest = min(refinement), max(refinement)

    def change(code_force):
        a, b = code_force(refinement[coarse]), code_force(refinement[finest])
        return _pct(b, a)

    towopt_change = change(lambda c: c[0].tension_tow_point)
    moordyn_change = change(lambda c: _norm(c[1]["tow_point_force"]))
    depth_diffs = [abs(r[2].depth - r[3]["body_position"][2]) for r in rows]
    worst = rows[int(np.argmax(depth_diffs))]
    drifting = max(rows, key=lambda r: r[3]["drift"])
    scan, n = timing["rows"], timing["n_elements"]

    def error_range(code, factor):
        errs = [r[4] for r in scan if r[0] == code and r[1] == factor and r[4] is not None]
        return (min(errs), max(errs)) if errs else (np.nan, np.nan)

    def first_unstable(factor):
        bad = [r[2] for r in scan if r[0] == "MoorDyn" and r[1] == factor and r[4] is None]
        return f"{bad[0]:g} s" if bad else "none in the scan"

    lo_to, hi_to = error_range("towopt", 1)
    lo_md, hi_md = error_range("MoorDyn", 1)
    lines += [
        "## Interpretation",
        "",
        "The numbers in this section are computed from the tables above; the sentences marked",
        "*Interpretation* are reasoning about them, not measurements.",
        "",
        "- Tow-point tension. The previous report compared towopt's end force with MoorDyn's",
        "  `GetLineFairTen` and explained the gap by lumped against consistent loads. Measured:",
        "  `GetLineFairTen` is the top segment's tension (equal to its EA strain within "
        f"{fair_vs_strain:.1e} N),",
        "  and MoorDyn's force on the coupled point is minus that tension vector plus the top",
        f"  node's weight and drag (within {identity:.1e} N). The old gap, "
        f"{min(old_gap):+.2f} to {max(old_gap):+.2f} %, is",
        "  MoorDyn's own point force minus fairlead tension "
        f"({min(own):+.0f} to {max(own):+.0f} N) plus the like-for-like",
        f"  end-force difference ({min(like):+.2f} to {max(like):+.2f} %). The latter falls with "
        "the mesh (" + ", ".join(f"{v:+.2f} % at {f}x" for f, v in by_mesh.items()) + ");",
        f"  from {coarse}x to {finest}x, towopt's tow-point force changes by "
        f"{towopt_change:+.2f} %, MoorDyn's by {moordyn_change:+.2f} %.",
        "  *Interpretation:* the remaining difference at the production mesh is mostly",
        "  MoorDyn's discretization of the distributed drag (lumped at the nodes along the",
        "  node's averaged tangent, where towopt integrates it along each element with the",
        "  element's own tangent); the two differ most where the cable curves.",
        "- Body end. *Interpretation:* in steady tow the cable's pull on the point body balances",
        "  the body's own weight, buoyancy and drag, the same in both codes, so its agreement",
        "  checks frames and signs rather than the cable models.",
        f"- Depth. The largest steady depth difference is {max(depth_diffs):.2f} m ({worst[0]}, "
        f"{worst[1]}). *Interpretation:* of the",
        "  size of the drag-length model difference (towopt emulating MoorDyn's unstretched",
        f"  drag length: {steady['drag_length']:+.3f} m at 460 m, 10 kn) plus the discretization "
        "differences of the",
        "  refinement table. MoorDyn's largest drift over its last "
        f"{DRIFT_WINDOW:.0f} s: {drifting[3]['drift']:.1e} m ({drifting[0]}, {drifting[1]}).",
        f"- Timing. At {n} elements towopt's depth error stays within {lo_to:.3f} to "
        f"{hi_to:.3f} m over its steps and",
        f"  MoorDyn's within {lo_md:.3f} to {hi_md:.3f} m over its stable steps; MoorDyn's first "
        f"unstable dtM is {first_unstable(1)} at {n}",
        f"  elements and {first_unstable(2)} at {2 * n}. *Interpretation:* at these meshes "
        "the error is set by the mesh,",
        "  not the step; MoorDyn's step is bounded by its explicit scheme's stability, which",
        "  tightens as the segments get shorter, while towopt's implicit step is not (it ran",
        "  every scanned step; the notes give its step halvings): that is where the ratios come",
        "  from, and why they grow with the mesh. Against towopt's reference, MoorDyn's errors",
        "  also contain the drag-length model difference, which makes MoorDyn's converged depth",
        "  deeper than towopt's while its coarser meshes are shallower (refinement table): the",
        "  two partly cancel, so the levels are if anything lenient to MoorDyn.",
        "",
    ]


def problem_description():
    """The problem, from the scenario the script runs (the 460 m cable)."""
    sc = parse_scenario(peer_scenario_data(335.0, 9, 10.0))
    sections = "; ".join(
        f"{s.name}: Cn = {s.drag.normal:g}, Ct = {s.drag.tangential:.3g} (MoorDyn CdAx = Ct/pi = "
        f"{s.drag.tangential / np.pi:.3g}), Cm = {s.added_mass_coefficient:g}"
        for s in sc.cable.sections
    )
    b = sc.body
    return [
        "# towopt and MoorDyn v2 on the same problem",
        "",
        f"MoorDyn {version('moordyn')} (Python package); towopt from this repository. Generated",
        "by `python studies/peers/moordyn/compare.py` (translation: `towopt.moordyn`, system: `translate.py`); every number",
        "below comes from that run. The problem: the paper's cables with crossflow drag",
        f"({sections}), the same wet weights and added mass, and the calibrated paper body as a",
        f"point ({b.mass:g} kg, {b.volume:g} m^3, CdA {b.drag_area:g} m^2). Vectors in towopt's",
        "frame (X forward, Y starboard, Z down); MoorDyn's (z up) flipped in z.",
        "",
    ]


def main():
    start = time.perf_counter()
    lines = problem_description()
    steady = steady_comparison(lines)
    uturn_comparison(lines)
    timing = accuracy_and_speed(lines)
    interpretation(lines, steady, timing)
    lines += [f"Run time of this script: {(time.perf_counter() - start) / 60:.1f} min.", ""]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
