"""Calibration is identifiable: parameters used to make synthetic data are recovered."""

import numpy as np
import pytest

from towopt import KNOT, Observation, build_system, calibrate, solve_steady

from .conftest import BARE, FAIRING, make

TRUE = {"body.volume": 0.05, "body.CD0": 0.45, "body.CZ0": -0.08}


def test_calibration_recovers_the_parameters_of_synthetic_data():
    systems = [
        build_system(make(cable={"sections": [FAIRING]})),
        build_system(make(cable={"sections": [BARE, FAIRING]})),
    ]
    observations = []
    for case, system in enumerate(systems):
        p = system.with_parameters(**{k.replace(".", "__"): v for k, v in TRUE.items()})
        for knots in (5.0, 10.0, 15.0):
            res = solve_steady(system, [knots * KNOT, 0, 0], p=p)
            observations.append(Observation(case, knots * KNOT, res.depth, res.tension_body))
    start = {
        "body.volume": (0.02, 0.0, 1.0),
        "body.CD0": (0.8, 0.01, 5.0),
        "body.CZ0": (0.1, -1.0, 1.0),
    }
    fit = calibrate(systems, observations, start)
    for name, value in TRUE.items():
        assert fit.parameters[name] == pytest.approx(value, rel=1e-5, abs=1e-7)
    assert np.max(np.abs(fit.depth_residual)) < 1e-4
    assert np.max(np.abs(fit.tension_residual)) < 1e-2
    assert fit.sensitivity.shape == (12, 3) and np.all(np.isfinite(fit.correlation))
