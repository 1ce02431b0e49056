"""Shared helpers: small scenarios built in code."""

import copy

import pytest

from towopt import parse_scenario

BARE = {
    "name": "bare",
    "length": 335.0,
    "elements": 9,
    "diameter": 0.0411,
    "mass_per_length": 5.20,
    "axial_stiffness": 2.625e7,
    "added_mass_coefficient": 1.0,
    "drag": {"law": "bare", "scale": 1.8},
}
FAIRING = {
    "name": "fairing",
    "length": 125.0,
    "elements": 3,
    "diameter": 0.08,
    "mass_per_length": 8.32,
    "axial_stiffness": 2.625e7,
    "added_mass_coefficient": 0.25,
    "drag": {"law": "fairing", "scale": 0.15},
}
PAPER = {
    "name": "paper 460 m",
    "cable": {"sections": [BARE, FAIRING]},
    "body": {"type": "rigid", "preset": "paper"},
    "tow": {"type": "straight", "speed_knots": 10.0},
}


def scenario_dict(base=PAPER, **changes):
    """A deep copy of `base` with dotted-path changes, e.g. {'tow.speed_knots': 5}."""
    data = copy.deepcopy(base)
    for path, value in changes.items():
        keys = path.split("__")
        node = data
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node.setdefault(k, {})
        node[keys[-1]] = value
    return data


def make(base=PAPER, **changes):
    return parse_scenario(scenario_dict(base, **changes))


@pytest.fixture(scope="session")
def paper():
    return make()
