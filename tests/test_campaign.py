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


def _elements(case):
    sections = case["scenario"]["cable"]["sections"]
    return sum(s["elements"] for s in sections if isinstance(s.get("elements"), int))


def subset():
    """The first SUBSET small cases of the seed, and its first two small broken inputs."""
    rng = np.random.default_rng(campaign.SEED)
    cases = [campaign.draw(rng) for _ in range(300)]
    small = [c for c in cases if _elements(c) <= MAX_ELEMENTS]
    valid = [c for c in small if not c["broken"]][:SUBSET]
    return valid + [c for c in small if c["broken"]][:2]


CASES = subset()
# what each case gives, as the campaign of seed 2026 found: the valid ones succeed, the
# broken ones are refused as input; a regression that fails a valid case (however it is
# classed) or accepts a broken one fails here
EXPECTED = ["ok"] * SUBSET + ["input"] * 2


@pytest.mark.parametrize("k", range(len(EXPECTED)))
def test_a_random_case_gives_what_the_campaign_found(k):
    case = CASES[k]
    (result,) = compute_cases([campaign.task(k, case)])
    cls, note = campaign.outcome(case, result)
    assert cls == EXPECTED[k], note


def test_the_generator_draws_every_feature():
    rng = np.random.default_rng(campaign.SEED)
    drawn = set()
    for _ in range(300):
        drawn |= set(campaign.draw(rng)["features"])
    for feature in ("waves jonswap", "seabed profile", "winch tension", "attachments",
                    "end fixed", "integrator generalized-alpha", "compression bilateral",
                    "drag law table", "elements 121-240", "broken input"):  # fmt: skip
        assert feature in drawn, feature
