"""A steady two-part tow against MoorDyn v2 (docs/model.md §3.6, §4.1, §8.3): a main line, a
depressor at the joint, a light pennant and a point body: depths and end loads within the
sum of the known differences (0.37 %, inside the issue's 1 %).

The system: the tow point moves at 2 m/s along +X in still, deep water; a 300 m main line
(30 elements) down to a 1 t depressor, `[[cable.attachments]]` at 300 m; a 60 m near-neutral
pennant (12 elements) to a near-neutral point body. MoorDyn: the same two lines, line 1 from
the depressor (a free point, end A) up to the tow point (a coupled point, end B), line 2 from
the body (a free point) up to the depressor; its water surface 1 m above the tow point, so
that no segment is partly out of the water (studies/peers/moordyn/REPORT.md, (a)). The input
file is towopt's own translation (`towopt.moordyn.moordyn_input`, what `towopt export-moordyn`
writes), so this test also checks the export's physics.

Conventions, matched term by term (MoorDyn source: Line.cpp `Line::getStateDeriv`, Point.cpp
`Point::doRHS`, read at v2.7.1; run with 2.7.2):
- Line drag: towopt's `crossflow` law in the `total` speed convention is
  -1/2 rho D (Cn |Vn| Vn + Ct |Vt| Vt) with V decomposed into normal and tangential parts
  (docs §2.3); MoorDyn's node drag is 1/2 rho d (Cd |vp| vp + CdAx pi |vq| vq) per unit
  length, so Cd = Cn and CdAx = Ct / pi.
- Point loads: MoorDyn's point has weight and buoyancy g (rho V - M) and drag
  1/2 rho CdA |vi| vi (vi the water's velocity relative to it), towopt's point mass
  -(m - rho V) g ez + 1/2 rho CdA |u| u in its residual (§3.6, u = -vi): the same. MoorDyn's
  points have no downforce wing, so the depressor's `lift_area` is 0 here.
- Mass, added mass (Can = Cm, CaAx = 0, point Ca = added mass / rho V), internal damping
  (MoorDyn's BA, towopt none) and bending (none in either) do not enter a steady state;
  MoorDyn's BA = -0.5 (a damping ratio) only makes it settle.
- Weight per unstretched length, tension EA strain on a taut segment: the same in both.
- Known model difference: MoorDyn puts the drag on the unstretched segment length, towopt on
  the stretched one (§2.3), a factor 1 + strain (3e-4 to 7e-4 here) on the line drag.

Compared like with like (§8.3): end force against end force (towopt `tow_point_force`,
`body_force`; MoorDyn `GetPointForce` of the coupled point, `GetLineNodeForce` of the
pennant's end node), and element tension against segment tension (towopt `element_tension`;
MoorDyn `GetLineFairTen` and `GetLineNodeTen` at line ends, its end segments' tensions).

MoorDyn has no steady towing solver: it is stepped in time (RK2) from towopt's steady shape
(its free points there, its lines MoorDyn's catenaries between them, all at rest), the tow
point at constant velocity, each coupling step driven from the state at the step's start,
until the slowest mode (decay time about 100 s) has died out; the settling is checked (the
change over the last 100 s). Tolerance: 0.37 % in depths and end loads, the sum of the
known sources of difference bounded below (TOLERANCE), and the issue's 1 % on element
tensions. Margin: measured with MoorDyn 2.7.2
the two codes differ by at most 0.05 % in depths and end forces (0.2 % in the pennant's
element tensions, arising over its last elements above the body, where it curves most), and
each known source of difference (towopt's mesh change from N to 2N elements, MoorDyn's, the
drag length) is asserted below 0.1 %.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from towopt import KNOT, build_system, parse_scenario, solve_steady
from towopt.moordyn import moordyn_input

moordyn = pytest.importorskip("moordyn", reason="MoorDyn is the reference (towopt[peers])")

RHO = 1025.0  # [kg/m^3], the default water density
SPEED = 2.0  # [m/s] along +X
CROSSFLOW = {"law": "crossflow", "normal": 1.2, "tangential": math.pi * 0.008}  # CdAx 0.008
MAIN = {
    "name": "main",
    "length": 300.0,
    "elements": 30,
    "diameter": 0.0411,
    "mass_per_length": 5.2,
    "axial_stiffness": 2.625e7,
    "added_mass_coefficient": 1.0,
    "drag": CROSSFLOW,
}
PENNANT = {  # near-neutral: rho pi d^2 / 4 = 0.72 kg/m
    "name": "pennant",
    "length": 60.0,
    "elements": 12,
    "diameter": 0.03,
    "mass_per_length": 0.8,
    "axial_stiffness": 2.0e6,
    "added_mass_coefficient": 1.0,
    "drag": CROSSFLOW,
}
POINT_CA = 1.0  # added mass = Ca rho V of both point masses
DEPRESSOR = {"name": "depressor", "position": 300.0, "mass": 1000.0, "volume": 0.13}
DEPRESSOR |= {"drag_area": 0.5, "added_mass": POINT_CA * RHO * 0.13, "lift_area": 0.0}
BODY = {"type": "point", "mass": 200.0, "volume": 0.15, "drag_area": 0.3}
BODY |= {"added_mass": POINT_CA * RHO * 0.15}

CLEARANCE = 1.0  # [m] MoorDyn's tow point below its water surface
DAMPING_RATIO = 0.5  # MoorDyn's BA = -0.5: no load in a steady state
DTM = {1: 0.002, 2: 0.001}  # [s] MoorDyn's step: half of one that failed (0.004, 0.002 s)
SETTLE = 1000.0  # [s] MoorDyn's run: 10 decay times of its slowest mode
WINDOW = 100.0  # [s] the settling check: the change over the run's last WINDOW
COUPLING = 1.0  # [s] coupling step (constant tow velocity: its size does not matter)
MARGIN = 1e-3  # each known source of difference stays below this
# Depths and end loads: each code's discretization error is at most 4/3 of its own N -> 2N
# change (second order: the change is 3/4 of the error at N), each change is below MARGIN,
# and the drag-length difference is below MARGIN: together at most (4/3 + 4/3 + 1) MARGIN.
TOLERANCE = (4 / 3 + 4 / 3 + 1) * MARGIN  # 0.37 %, within the 1 %
# Element tensions: the margins above were not measured on them; the 1 %.
TENSION_TOLERANCE = 0.01


def scenario(refine=1, drag_factor=(1.0, 1.0)):
    """The two-part tow, every section's elements times `refine`, its drag coefficients
    divided by `drag_factor` (one per section)."""
    sections = []
    for section, factor in zip((MAIN, PENNANT), drag_factor, strict=True):
        drag = CROSSFLOW | {k: CROSSFLOW[k] / factor for k in ("normal", "tangential")}
        sections.append(section | {"elements": section["elements"] * refine, "drag": drag})
    return parse_scenario(
        {
            "name": "two-part tow",
            "cable": {"drag_speed": "total", "sections": sections, "attachments": [DEPRESSOR]},
            "body": BODY,
            "tow": {"type": "straight", "speed_knots": SPEED / KNOT},
        }
    )


def _flip(v):
    """towopt (Z down) <-> MoorDyn (z up), for vectors."""
    v = np.asarray(v, float)
    return np.array([v[0], v[1], -v[2]])


def towopt_quantities(sc, res):
    """The compared quantities of a towopt steady result, towopt's frame, positions relative
    to the tow point."""
    (k,) = sc.cable.attachment_nodes()
    n_main = sc.cable.sections[0].elements
    return {
        "depressor": res.nodes[k] - res.nodes[0],
        "body": res.nodes[-1] - res.nodes[0],
        "tow_point_force": np.asarray(res.tow_point_force),
        "body_force": np.asarray(res.body_force),
        "top_segment": res.element_tension[0],
        "above_depressor": res.element_tension[n_main - 1],
        "below_depressor": res.element_tension[n_main],
        "bottom_segment": res.element_tension[-1],
    }


def moordyn_quantities(system):
    """The same quantities from MoorDyn's present state, in towopt's frame."""
    main, pennant = moordyn.GetLine(system, 1), moordyn.GetLine(system, 2)
    tow, depressor, body = (moordyn.GetPoint(system, i) for i in (1, 2, 3))
    x0 = np.array(moordyn.GetPointPos(tow))
    ends = moordyn.GetLineN(pennant)
    return {
        "depressor": _flip(np.subtract(moordyn.GetPointPos(depressor), x0)),
        "body": _flip(np.subtract(moordyn.GetPointPos(body), x0)),
        "tow_point_force": _flip(moordyn.GetPointForce(tow)),  # the lines' pull on it
        "body_force": _flip(moordyn.GetLineNodeForce(pennant, 0)),  # the pennant's on the body
        "top_segment": moordyn.GetLineFairTen(main),
        "above_depressor": float(np.linalg.norm(moordyn.GetLineNodeTen(main, 0))),
        "below_depressor": float(np.linalg.norm(moordyn.GetLineNodeTen(pennant, ends))),
        "bottom_segment": float(np.linalg.norm(moordyn.GetLineNodeTen(pennant, 0))),
    }


def moordyn_steady(folder, refine):
    """MoorDyn's state after SETTLE s of steady tow from towopt's shape: (quantities at the
    end, quantities WINDOW s earlier, towopt's result at the same mesh)."""
    sc = scenario(refine)
    res = solve_steady(build_system(sc))
    path = Path(folder) / f"two_part_{refine}.txt"
    text = moordyn_input(sc, res.nodes, DTM[refine], CLEARANCE, damping_ratio=DAMPING_RATIO)
    path.write_text(text)
    system = moordyn.Create(str(path))
    x0, velocity = _flip(res.nodes[0]) - [0.0, 0.0, CLEARANCE], np.array([SPEED, 0.0, 0.0])
    steps = int(round(SETTLE / COUPLING))
    try:
        moordyn.Init_NoIC(system, list(x0), list(velocity))
        for i in range(steps):
            t = i * COUPLING  # each step driven from the tow point's state at its start
            moordyn.Step(system, list(x0 + velocity * t), list(velocity), t, COUPLING)
            if i + 1 == steps - int(round(WINDOW / COUPLING)):
                before = moordyn_quantities(system)
        end = moordyn_quantities(system)
        assert moordyn.GetLineN(moordyn.GetLine(system, 1)) == sc.cable.sections[0].elements
    finally:
        moordyn.Close(system)
    return end, before, (sc, res)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("moordyn")
    return {refine: moordyn_steady(folder, refine) for refine in (1, 2)}


def _size(v):
    return float(np.linalg.norm(v))


def depths_and_end_loads(q):
    """The issue's quantities: depths (and laybacks) of the depressor and the body below
    (astern of) the tow point [m], the end forces' magnitudes [N]."""
    return {
        "depressor depth": q["depressor"][2],
        "depressor layback": -q["depressor"][0],
        "body depth": q["body"][2],
        "body layback": -q["body"][0],
        "tow point force": _size(q["tow_point_force"]),
        "body force": _size(q["body_force"]),
    }


def _relative(a, b):
    return {k: abs(a[k] - b[k]) / abs(b[k]) for k in b}


def test_a_steady_two_part_tow_agrees_with_moordyn_within_its_known_differences(runs):
    md, before, (sc, res) = runs[1]
    to = towopt_quantities(sc, res)
    # MoorDyn has settled: the change over the last WINDOW s is 1e-4 of each quantity at
    # most (what is left of a decay of time constant ~WINDOW is 0.6 times that change)
    settling = _relative(depths_and_end_loads(md), depths_and_end_loads(before))
    assert max(settling.values()) < 1e-4, settling
    assert depths_and_end_loads(md)["body depth"] > depths_and_end_loads(md)["depressor depth"]
    # depths and laybacks of the depressor and the body, end forces (the quantities)
    differences = _relative(depths_and_end_loads(to), depths_and_end_loads(md))
    assert max(differences.values()) < TOLERANCE, differences
    # the end forces as vectors: the same direction, too
    for name in ("tow_point_force", "body_force"):
        assert _size(to[name] - md[name]) < TOLERANCE * _size(md[name]), name
    # element tension against segment tension: at the tow point, either side of the
    # depressor (the step there is its load) and at the body
    for name in ("top_segment", "above_depressor", "below_depressor", "bottom_segment"):
        assert to[name] == pytest.approx(md[name], rel=TENSION_TOLERANCE), name


def test_each_known_difference_is_below_its_margin(runs):
    # The margin of the 1 %: both codes converge at second order in the element length, so
    # a change from N to 2N elements is about three times the error left at N; towopt's and
    # MoorDyn's (which lumps mass and drag at its nodes) changes stay below MARGIN, and so
    # does the one model difference, the drag on the unstretched length (towopt emulating
    # it: its drag coefficients divided by 1 + each section's mean strain).
    md_n, _, (sc, res_n) = runs[1]
    md_2n, _, (sc_2n, res_2n) = runs[2]
    coarse = depths_and_end_loads(towopt_quantities(sc, res_n))
    towopt_mesh = _relative(depths_and_end_loads(towopt_quantities(sc_2n, res_2n)), coarse)
    assert max(towopt_mesh.values()) < MARGIN, towopt_mesh
    moordyn_mesh = _relative(depths_and_end_loads(md_2n), depths_and_end_loads(md_n))
    assert max(moordyn_mesh.values()) < MARGIN, moordyn_mesh
    ea = np.concatenate([[s.axial_stiffness] * s.elements for s in sc.cable.sections])
    strain = res_n.element_tension / ea
    n_main = sc.cable.sections[0].elements
    factor = (1 + strain[:n_main].mean(), 1 + strain[n_main:].mean())
    assert 1e-4 < min(factor) - 1 and max(factor) - 1 < 1e-3  # strains ~1e-3 or less
    unstretched = scenario(1, factor)
    emulated = towopt_quantities(unstretched, solve_steady(build_system(unstretched)))
    drag_length = _relative(depths_and_end_loads(emulated), coarse)
    assert max(drag_length.values()) < MARGIN, drag_length
