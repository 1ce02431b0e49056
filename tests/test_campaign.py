"""Randomized campaign (fixed seed): every steady solve converges or reports failure clearly;
every short simulation completes without NaN or stops with a clear error."""

import importlib.util
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

spec = importlib.util.spec_from_file_location(
    "campaign", Path(__file__).parents[1] / "studies" / "robustness" / "campaign.py"
)
campaign = importlib.util.module_from_spec(spec)
spec.loader.exec_module(campaign)


@settings(
    max_examples=8,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    length=st.floats(50, 1000),
    elements=st.integers(1, 30),
    knots=st.floats(1, 16),
    current=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.just(0.0)),
    radius=st.floats(100, 5000),
    body=st.sampled_from(["rigid", "point"]),
)
def test_random_valid_cases_converge_or_fail_clearly(
    length, elements, knots, current, radius, body
):
    outcome = campaign.run_case(length, elements, knots, current, radius, body, duration=10.0)
    assert not any(v.startswith("DEFECT") for v in outcome.values()), outcome
