"""The peer comparisons' system as a towopt scenario: the paper's cable with the calibrated
body as a point mass. Its MoorDyn v2 input comes from `towopt.moordyn.moordyn_input` (the
translation of `towopt export-moordyn`; conventions in docs/model.md §8.8).
"""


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
