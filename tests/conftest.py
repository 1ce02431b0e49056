"""Shared helpers: small scenarios built in code, the command line run in process, a
compile cache of the test session's own (never the user's ~/.cache/towopt), and one
reproducible Hypothesis profile."""

import contextlib
import copy
import io
import os
import tempfile
from dataclasses import dataclass

import pytest
from hypothesis import settings

from towopt import parse_scenario

os.environ["TOWOPT_CACHE"] = tempfile.mkdtemp(prefix="towopt-test-cache-")

# Property-based tests draw the same examples on every run and machine (derandomize: the
# examples follow from each test's source, no example database is read or written), so a
# failure reproduces. Each test states its own max_examples.
settings.register_profile("towopt", derandomize=True, database=None, deadline=None)
settings.load_profile("towopt")


@dataclass
class Completed:
    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: str) -> Completed:
    """`towopt ARGS` in this process (through `towopt.cli.main`), its output captured."""
    from towopt.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as exc:  # argparse's own errors
            code = exc.code if isinstance(exc.code, int) else 1
    return Completed(code, out.getvalue(), err.getvalue())


@pytest.fixture
def nothing_is_built(monkeypatch):
    """Fail the test if a model gets built: the check under test must come first."""
    import towopt.system

    def refuse(*_, **__):
        raise AssertionError("a model was built before the input or output was checked")

    monkeypatch.setattr(towopt.system, "build_system", refuse)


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


def newton_slack(tolerance, min_tension, system):
    """What a force imbalance `tolerance` [N] can move: forces by twice it [N] (two solutions
    each balanced to within it, or one imbalance applied suddenly: a step load's dynamic
    factor), and nodes by that force over the cable's weakest, transverse stiffness
    min_tension / length [m] (a string of tension T and length L yields at most L/T)."""
    force = 2 * tolerance
    length = sum(s.length for s in system.scenario.cable.sections)
    return force, force * length / min_tension
