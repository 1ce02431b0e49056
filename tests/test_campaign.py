"""The robustness campaign's generator (studies/robustness/campaign.py), a fixed-seed subset:
random cases over the whole feature set, computed as sweeps compute their cases, each
succeeding with finite outputs or failing with a message and a class, never otherwise."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from towopt.sweep import compute_cases

spec = importlib.util.spec_from_file_location(
    "campaign", Path(__file__).parents[1] / "studies" / "robustness" / "campaign.py"
)
campaign = importlib.util.module_from_spec(spec)
spec.loader.exec_module(campaign)

SUBSET = 10  # cases of the campaign's own seed, the first of at most MAX_ELEMENTS elements
MAX_ELEMENTS = 60  # keeps the subset to seconds


def subset():
    rng = np.random.default_rng(campaign.SEED)
    cases = [campaign.draw(rng) for _ in range(200)]
    small = [c for c in cases if sum(s["elements"] for s in _sections(c)) <= MAX_ELEMENTS]
    return small[:SUBSET]


def _sections(case):
    sections = case["scenario"]["cable"]["sections"]
    return [s for s in sections if isinstance(s.get("elements"), int)]


CASES = subset()


@pytest.mark.parametrize("k", range(SUBSET))
def test_a_random_case_succeeds_or_fails_with_a_message_and_a_class(k):
    case = CASES[k]
    (result,) = compute_cases([campaign.task(k, case)])
    cls, note = campaign.outcome(case, result)
    assert cls != "DEFECT", note


def test_the_generator_draws_every_feature():
    rng = np.random.default_rng(campaign.SEED)
    drawn = set()
    for _ in range(300):
        drawn |= set(campaign.draw(rng)["features"])
    for feature in ("waves jonswap", "seabed profile", "winch tension", "attachments",
                    "end fixed", "integrator generalized-alpha", "compression bilateral",
                    "drag law table", "elements 121-240", "broken input"):  # fmt: skip
        assert feature in drawn, feature
