"""The same physical problem for MoorDyn v2, from a towopt scenario.

towopt -> MoorDyn: z down -> z up; crossflow normal drag Cn (per d l) -> Cd = Cn; tangential
Ct (per d l) -> CdAx = Ct / pi (MoorDyn's axial drag is referenced to pi d l); normal added
mass Cm -> Ca, no axial added mass (CaAx = 0); Rayleigh stiffness damping c [s] -> BA = c EA
(both are damping force per unit strain rate); the point body's mass, volume and drag area
as a MoorDyn free point with Ca = added_mass / (rho V). Sections become lines joined at free,
massless points; the tow point is a coupled point driven along the tow path.
"""

import math


def moordyn_input(scenario, water_depth: float = 6000.0, dt: float = 0.005) -> str:
    """MoorDyn v2 input file text for a scenario with crossflow drag and a point body."""
    cab, body, env = scenario.cable, scenario.body, scenario.environment
    if body.type != "point":
        raise ValueError("MoorDyn comparison needs a point body")
    types, lines, points = [], [], ["1  Coupled  0  0  0  0  0  0  0"]
    n = len(cab.sections)
    for i, s in enumerate(cab.sections):
        if s.drag.law != "crossflow":
            raise ValueError(f"section {i}: MoorDyn comparison needs crossflow drag")
        ba = cab.damping.stiffness * s.axial_stiffness
        types.append(
            f"sec{i}  {s.diameter!r}  {s.mass_per_length!r}  {s.axial_stiffness!r}  {ba!r}  0  "
            f"{s.drag.normal!r}  {s.added_mass_coefficient!r}  {s.drag.tangential / math.pi!r}  0"
        )
    below = 0.0
    for i, s in enumerate(cab.sections):  # initial guesses: hanging straight down
        below += s.length
        if i < n - 1:
            points.append(f"{i + 2}  Free  0  0  {-below!r}  0  0  0  0")
    ca = body.added_mass / (env.water_density * body.volume) if body.volume > 0 else 0.0
    points.append(
        f"{n + 1}  Free  0  0  {-below!r}  {body.mass!r}  {body.volume!r}  {body.drag_area!r}  {ca!r}"
    )
    for i, s in enumerate(cab.sections):  # line i: from the point below (A) to the one above (B)
        lines.append(f"{i + 1}  sec{i}  {i + 2}  {i + 1}  {s.length!r}  {s.elements}  -")
    return "\n".join(
        [
            "--------------------- MoorDyn Input File ------------------------------------",
            f"towopt scenario: {''.join(c for c in scenario.name if c.isalnum() or c in ' .,-')}",
            "---------------------- LINE TYPES ----------------------------------------------",
            "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
            *types,
            "---------------------- POINTS ---------------------------------------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (word/ID) (m) (m) (m) (kg) (m^3) (m^2) (-)",
            *points,
            "---------------------- LINES ----------------------------------------------------",
            "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
            "(#) (name) (ID) (ID) (m) (-) (-)",
            *lines,
            "---------------------- OPTIONS --------------------------------------------------",
            f"{dt!r} dtM",
            "rk2 tScheme",
            f"{env.gravity!r} g",
            f"{env.water_density!r} rho",
            f"{water_depth!r} WtrDpth",
            "0 writeLog",
            "1 disableOutput",
            "1 disableOutTime",
            "---------------------- OUTPUTS --------------------------------------------------",
            "---------------------- END ------------------------------------------------------",
            "",
        ]
    )


def peer_scenario_data(
    length_bare: float, elements_bare: int, knots: float, tow: dict | None = None, refine: int = 1
) -> dict:
    """The paper cable (bare over faired, crossflow drag at the paper's normal coefficients)
    with the calibrated body as a point mass: a towopt scenario mapping. `refine` multiplies
    every section's element count (the fairing has 3 elements unrefined)."""
    sections = []
    if length_bare > 0:
        sections.append(
            {
                "name": "bare",
                "length": length_bare,
                "elements": elements_bare * refine,
                "diameter": 0.0411,
                "mass_per_length": 5.2,
                "axial_stiffness": 2.625e7,
                "added_mass_coefficient": 1.0,
                "drag": {"law": "crossflow", "normal": 1.8, "tangential": 1.8 * 0.0059},
            }
        )
    sections.append(
        {
            "name": "fairing",
            "length": 125.0,
            "elements": 3 * refine,
            "diameter": 0.08,
            "mass_per_length": 8.32,
            "axial_stiffness": 2.625e7,
            "added_mass_coefficient": 0.25,
            "drag": {"law": "crossflow", "normal": 0.15, "tangential": 0.15 * 0.273},
        }
    )
    return {
        "name": f"peer: {length_bare + 125:.0f} m cable at {knots} kn, point body",
        "cable": {"sections": sections, "damping": {"stiffness": 0.01}},
        "body": {"type": "point", "mass": 3250.0, "volume": 0.018, "drag_area": 0.626},
        "tow": tow or {"type": "straight", "speed_knots": knots},
    }
