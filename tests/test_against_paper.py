"""The paper reproduction (studies/paper): smoke versions of the study's claims."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from towopt import build_system, load_scenario, simulate
from towopt.scenario import PRESETS

STUDY = Path(__file__).parents[1] / "studies" / "paper" / "run_paper.py"


@pytest.fixture(scope="module")
def study():
    spec = importlib.util.spec_from_file_location("run_paper", STUDY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("convention, preset", [("component", "paper"), ("total", "paper-total")])
def test_presets_are_the_calibration_of_the_paper_table(study, convention, preset):
    fit, _ = study.run_calibration(convention)
    values = PRESETS[preset]
    # the presets are the fit rounded to 4 decimals: 5e-5, plus 1e-6 for the fit's own
    # reproducibility (IPOPT's tolerance 1e-8 moves these parameters by ~1e-8)
    rounding = 5e-5 + 1e-6
    assert fit.parameters["body.volume"] == pytest.approx(values["volume"], abs=rounding)
    for name in ("CD0", "CZ0"):
        assert fit.parameters[f"body.{name}"] == pytest.approx(
            values["coefficients"][name], abs=rounding
        )
    expected = {"component": ["body.volume"], "total": ["body.CD0"]}[convention]
    assert fit.on_bound == expected and len(fit.warnings) == 1  # the fit says it hit a bound


def test_component_convention_reproduces_the_paper_depths_better(study):
    errors = {}
    for convention in ("total", "component"):
        fit, _ = study.run_calibration(convention)
        errors[convention] = np.sqrt(np.mean(fit.depth_residual**2))
    assert errors["component"] < errors["total"]  # the claim of docs/model.md §9.5
    assert errors["component"] < 10.0  # [m] rms over the nine cases: the claim of §9.5


def _turn_depth_change(name):
    system = build_system(load_scenario(f"scenarios/paper/{name}.toml"))
    run = simulate(system, duration=420.0, dt=0.2, backend="vm")  # the turn starts at 200 s
    return run.body_depth[-1] - run.body_depth[0]


def test_long_cable_body_dives_in_the_turn():
    assert _turn_depth_change("cable460_uturn_10kn") > 1.0


@pytest.mark.xfail(
    strict=True,
    reason="paper: the 125 m body rises in the U-turn; towopt's "
    "calibrated body stays within 0.15 m (see studies/paper/REPORT.md)",
)
def test_short_cable_body_rises_in_the_turn():
    assert _turn_depth_change("cable125_uturn_15kn") < -0.01
