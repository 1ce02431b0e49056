"""Steady design and linearization (docs/model.md §10)."""

import numpy as np
import pytest

from towopt import (
    KNOT,
    DesignError,
    build_system,
    design,
    linearize,
    load_scenario,
    parse_scenario,
    solve_steady,
)

from .test_against_string_frequencies import CM, EA, MU, RHO, STRAIN, D, L, taut

PAPER = "scenarios/paper/cable460_straight.toml"
DESIGN_TOLERANCE = 1e-3  # [m]: design's default `tolerance`, what it promises on the target
EPS = np.finfo(float).eps


@pytest.fixture(scope="module")
def system():
    return build_system(load_scenario(PAPER))


def test_designed_length_reproduces_the_target_depth_when_solved_forward(system):
    # a round trip (consistency): design's root finding against a plain forward solve
    result = design(system, 300.0, solve_for="length", speed=10 * KNOT)
    p = system.with_parameters(cable__sections__0__length=result.value)
    forward = solve_steady(system, [10 * KNOT, 0, 0], p=p)
    assert forward.depth == pytest.approx(300.0, abs=DESIGN_TOLERANCE)
    assert 335.0 < result.value < 500.0  # deeper than the paper cable's 288 m needs more cable


def test_designed_speed_and_layback_targets(system):
    fast = design(system, 250.0, solve_for="speed")
    depth = solve_steady(system, [fast.value, 0, 0]).depth
    assert depth == pytest.approx(250.0, abs=DESIGN_TOLERANCE)
    lay = design(system, 300.0, target="layback", solve_for="length", speed=10 * KNOT)
    assert lay.steady.layback == pytest.approx(300.0, abs=DESIGN_TOLERANCE)


def test_a_tension_target_gives_the_length_a_hanging_line_needs():
    # a constant-tension winch in steady state: a line hanging from a fixed tow point with a
    # point mass pulls with the wet weight of the mass plus w L, so the length for a pull T
    # is (T - W) / w; design meets T within its 0.1 N tolerance, i.e. L within 0.1 N / w
    line = {
        "length": 100.0,
        "elements": 10,
        "diameter": 0.03,
        "mass_per_length": 2.0,
        "axial_stiffness": 1e7,
        "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.01},
    }
    data = {
        "cable": {"sections": [line]},
        "body": {"type": "point", "mass": 300.0},
        "tow": {"type": "fixed"},
    }
    hanging = build_system(parse_scenario(data))
    w = (2.0 - 1025.0 * np.pi * 0.03**2 / 4) * 9.81
    result = design(hanging, 8000.0, target="tension", solve_for="length")
    assert result.steady.tension_tow_point == pytest.approx(8000.0, abs=0.1)
    assert result.value == pytest.approx((8000.0 - 300.0 * 9.81) / w, abs=0.1 / w)


def test_unreachable_target_and_tension_bound_are_reported(system):
    with pytest.raises(DesignError, match="unreachable.*reachable"):
        design(system, 5000.0, solve_for="length", speed=10 * KNOT)
    with pytest.raises(DesignError, match="above max_tension"):
        design(system, 400.0, solve_for="length", speed=10 * KNOT, max_tension=40000.0)


def test_linear_model_matches_finite_differences_of_the_nonlinear_model(system):
    # consistency of the linearization with the model it linearizes; the physics is checked
    # against the string's frequencies below
    lm = linearize(system)
    z, u = lm.equilibrium, lm.inputs
    # the steady tow is an equilibrium: its Newton tolerance (~5e-5 N) over the lightest
    # node's mass (~60 kg) leaves accelerations below 1e-6 m/s^2
    assert np.abs(np.array(lm.dynamics(z, u))).max() < 1e-6

    def f(zz, uu):
        return np.array(lm.dynamics(zz, uu)).ravel()

    h = 1e-6
    A = np.array([(f(z + h * e, u) - f(z - h * e, u)) / (2 * h) for e in np.eye(z.size)]).T
    B = np.array([(f(z, u + h * e) - f(z, u - h * e)) / (2 * h) for e in np.eye(2)]).T
    # central differences: the h^2 truncation is negligible; f's round-off, a few ulps of
    # its terms ~ |A| |z|, over h gives 10 eps |z| / h of |A|
    fd = 10 * EPS * np.abs(z).max() / h
    np.testing.assert_allclose(lm.A, A, rtol=0, atol=fd * np.abs(lm.A).max())
    np.testing.assert_allclose(lm.B, B, rtol=0, atol=fd * np.abs(lm.B).max())
    # towing is stable (one zero: the heading), to the eigenvalues' round-off ~ eps |A|
    assert lm.eigenvalues.real.max() < 100 * EPS * np.abs(lm.A).max()


@pytest.mark.parametrize("n", [6, 10])
def test_taut_string_eigenvalues_are_the_discrete_string_frequencies(n):
    lm = linearize(taut(n), velocity=[0.0, 0.0, 0.0])
    T, m = EA * STRAIN, MU + CM * RHO * np.pi * D**2 / 4
    h, h_s = L / n, L / n * (1 + STRAIN)
    th = np.arange(1, n) * np.pi / n
    transverse = np.sqrt((T / h_s) * (2 - 2 * np.cos(th)) / ((m * h / 6) * (4 + 2 * np.cos(th))))
    freqs = np.sort(np.abs(lm.eigenvalues.imag[lm.eigenvalues.imag > 1e-9]))
    roundoff = 100 * EPS * np.abs(lm.A).max()  # [1/s]: an eigenvalue's, a few eps |A|
    for w in transverse:  # each transverse mode twice (y and z), no damping
        assert np.sum(np.isclose(freqs, w, rtol=0, atol=roundoff)) == 2
    assert np.abs(lm.eigenvalues.real).max() < roundoff
