"""Calibration is identifiable: parameters used to make synthetic data are recovered."""

import numpy as np

from towopt import KNOT, Observation, build_system, calibrate, solve_steady

from .conftest import BARE, FAIRING, make, newton_slack

TRUE = {"body.volume": 0.05, "body.CD0": 0.45, "body.CZ0": -0.08}
SIGMA_DEPTH, SIGMA_TENSION = 1.0, 100.0  # [m], [N]: the misfit's scales


def test_calibration_recovers_the_parameters_of_synthetic_data():
    systems = [
        build_system(make(cable={"sections": [FAIRING]})),
        build_system(make(cable={"sections": [BARE, FAIRING]})),
    ]
    observations, data_errors = [], []
    for case, system in enumerate(systems):
        p = system.with_parameters(**{k.replace(".", "__"): v for k, v in TRUE.items()})
        for knots in (5.0, 10.0, 15.0):
            res = solve_steady(system, [knots * KNOT, 0, 0], p=p)
            observations.append(Observation(case, knots * KNOT, res.depth, res.tension_body))
            # the data's states balance to the Newton tolerance, the fit's (IPOPT, tol
            # 1e-9 of its scaled constraints) no worse
            force, length = newton_slack(res.tolerance, res.element_tension.min(), system)
            data_errors.append([length, force])
    start = {
        "body.volume": (0.02, 0.0, 1.0),
        "body.CD0": (0.8, 0.01, 5.0),
        "body.CZ0": (0.1, -1.0, 1.0),
    }
    fit = calibrate(systems, observations, start, SIGMA_DEPTH, SIGMA_TENSION)
    # Exact data, so only those imbalances can move the fit: by at most their weighted size
    # over the smallest singular value of the weighted sensitivity (rows depth, tension).
    scales = np.tile([SIGMA_DEPTH, SIGMA_TENSION], len(observations))
    weighted = fit.sensitivity / scales[:, None]
    data_errors = np.ravel(data_errors)
    bound = np.linalg.norm(data_errors / scales) / np.linalg.svd(weighted, compute_uv=False)[-1]
    error = np.array([fit.parameters[name] - value for name, value in TRUE.items()])
    assert np.all(np.abs(error) < bound), (error, bound)  # ~7e-8; the start is 60-200 % off
    # and the residuals by what that moves, plus the data's own error
    residual = np.abs(fit.sensitivity) @ np.full(len(TRUE), bound) + data_errors
    assert np.all(np.abs(fit.depth_residual) < residual[0::2])
    assert np.all(np.abs(fit.tension_residual) < residual[1::2])
    assert fit.sensitivity.shape == (12, 3) and np.all(np.isfinite(fit.correlation))
