"""The NPFEM element (docs/model.md §2.1, §12): rigid motions carry no strain and no force."""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from towopt.cable import ELEMENT_PARAMETERS, DragLaw, element_function
from towopt.sea import ENVIRONMENT_PARAMETERS

PE = np.array([40.0, 2.6e7, 5.2, 0.04, 1.0, 1.8, 1.8, 0.0, 0.0, 0.0, 0.0])
ENV = np.array([1025.0, 9.81, 0.0, 0.0, 0.0, 1.0] + [0.0] * 6)  # ENVIRONMENT_PARAMETERS
STILL = np.zeros(len(ENVIRONMENT_PARAMETERS))  # no water, no gravity, no seabed
ZERO = np.zeros(6)
BLEND = 1e-5  # element_function's default slack blend half-width


def strain_roundoff(X):
    """Bound on the strain's round-off: the length comes from coordinate differences, each
    good to a few ulps of the largest coordinate, so |d eps| <= 10 eps_mach max|X| / L0."""
    return 10 * np.finfo(float).eps * np.abs(X).max() / PE[0]


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


vec = st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3)
axis = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda a: np.linalg.norm(a) > 0.1)


@settings(max_examples=60)  # derandomized by the conftest profile
@given(
    shift=vec,
    ax=axis,
    angle=st.floats(-np.pi, np.pi),
    compression=st.sampled_from(["none", "bilateral"]),
)
def test_rigid_motion_gives_zero_strain_energy_and_force(shift, ax, angle, compression):
    # drag and weight switched off (zero density, gravity), so r is the elastic force only
    f = element_function(DragLaw("crossflow"), compression=compression)
    x1 = np.array([1.0, 2.0, 3.0])
    x2 = x1 + np.array([PE[0], 0, 0])  # unstretched
    R = _rotation(ax, angle)
    X = np.concatenate([R @ x1 + shift, R @ x2 + shift])
    r, tension, energy = (np.array(v).ravel() for v in f(X, ZERO, ZERO, PE, STILL))
    d_eps = strain_roundoff(X)
    t = R @ np.array([1.0, 0, 0])
    if compression == "none":
        # zero strain lies inside the slack blend: T(0) = EA blend / 4 exactly (docs D2),
        # T' = EA / 2 there, so the moved element keeps it to EA d_eps / 2
        T0, U0 = PE[1] * BLEND / 4, PE[1] * PE[0] * BLEND**2 / 12
        assert abs(tension[0] - T0) <= PE[1] * d_eps / 2
        assert abs(energy[0] - U0) <= T0 * PE[0] * d_eps  # U' = L0 T
    else:
        T0 = U0 = 0.0
        assert abs(tension[0]) <= PE[1] * d_eps
        assert abs(energy[0]) <= PE[1] * PE[0] * d_eps**2 / 2
    # the force is T0 along the (rotated) axis, whatever the rigid motion
    expected = np.concatenate([-T0 * t, T0 * t])
    np.testing.assert_allclose(r, expected, atol=PE[1] * d_eps)


@settings(max_examples=40)  # derandomized by the conftest profile
@given(ax=axis, angle=st.floats(-np.pi, np.pi), strain=st.floats(1e-4, 1e-2))
def test_elastic_force_is_axial_EA_strain_and_independent_of_rotation(ax, angle, strain):
    f = element_function(DragLaw("crossflow"))
    R = _rotation(ax, angle)
    t = R @ np.array([1.0, 0, 0])
    X = np.concatenate([np.zeros(3), PE[0] * (1 + strain) * t])
    r, tension, energy = (np.array(v).ravel() for v in f(X, ZERO, ZERO, PE, STILL))
    T = PE[1] * strain
    rel = strain_roundoff(X) / strain  # the strain's relative round-off
    np.testing.assert_allclose(tension, T, rtol=rel)
    np.testing.assert_allclose(r, np.concatenate([-T * t, T * t]), rtol=0, atol=2 * rel * T)
    # taut branch of the blended law: U = EA L0 (eps^2/2 + blend^2/6), eps^2 to 2 rel
    U = PE[1] * PE[0] * (strain**2 / 2 + BLEND**2 / 6)
    np.testing.assert_allclose(energy, U, rtol=2 * rel)


@settings(max_examples=40)  # derandomized by the conftest profile
@given(
    ax=axis,
    strain=st.floats(-3e-5, 1e-2),  # across the slack blend (|eps| < 1e-5) into Hooke
    compression=st.sampled_from(["none", "bilateral"]),
)
@example(ax=[1.0, 0.0, 0.0], strain=0.0, compression="none")  # inside the blend, for sure
@example(ax=[0.3, -1.0, 0.2], strain=-6e-6, compression="none")
@example(ax=[0.0, 0.5, 1.0], strain=1e-5, compression="none")  # at its edge
def test_elastic_force_is_the_gradient_of_the_strain_energy(ax, strain, compression):
    # the element writes its elastic force in closed form, T(eps) [-t; t] (docs/model.md
    # §2.1): it must be CasADi's own derivative of the element's energy output, in and out
    # of the blend; still water and no gravity leave the elastic force alone in r
    import casadi as ca

    f = element_function(DragLaw("crossflow"), compression=compression, blend=BLEND)
    Xs = ca.SX.sym("X", 6)
    r_sym, _, energy = f(Xs, ZERO, ZERO, PE, STILL)
    gradient = ca.Function("g", [Xs], [r_sym, ca.gradient(energy, Xs)])
    t = _rotation(ax, 0.7) @ np.array([1.0, 0, 0])
    X = np.concatenate([np.zeros(3), PE[0] * (1 + strain) * t])
    r, dU = (np.array(w).ravel() for w in gradient(X))
    # both are T t to round-off: T from eps (EA times its round-off) and the blend's slope
    scale = PE[1] * (abs(strain) + BLEND)
    np.testing.assert_allclose(r, dU, rtol=0, atol=10 * strain_roundoff(X) * PE[1] + 1e-12 * scale)


def test_tension_only_element_carries_no_compression_beyond_the_blend():
    f = element_function(DragLaw("crossflow"), compression="none", blend=1e-5)
    for strain in (-1e-5 * 1.01, -1e-3, -0.3):
        X = np.concatenate([np.zeros(3), [PE[0] * (1 + strain), 0, 0]])
        r, tension, _ = f(X, ZERO, ZERO, PE, STILL)
        assert float(tension) == 0.0 and np.abs(np.array(r)).max() == 0.0
    g = element_function(DragLaw("crossflow"), compression="bilateral")
    X = np.concatenate([np.zeros(3), [PE[0] * (1 - 1e-3), 0, 0]])
    assert float(g(X, ZERO, ZERO, PE, STILL)[1]) < 0


def test_normal_drag_is_the_crossflow_law_and_weight_is_wet_weight():
    f = element_function(DragLaw("crossflow"))
    pe = PE.copy()
    pe[5], pe[6] = 1.2, 0.0
    X = np.concatenate([np.zeros(3), [0, 0, PE[0]]])  # vertical, unstretched
    V = np.tile([2.0, 0, 0], 2)  # moving forward at 2 m/s in still water
    r = np.array(f(X, V, ZERO, pe, ENV)[0]).ravel()
    drag = 0.5 * 1025 * 0.04 * 1.2 * 2.0**2 * PE[0]  # N, acting aft
    wet = (5.2 - 1025 * np.pi * 0.04**2 / 4) * 9.81 * PE[0]
    total = -(r[:3] + r[3:])  # external force on the element
    np.testing.assert_allclose(total, [-drag, 0, wet], rtol=1e-6, atol=1e-6)


def test_element_parameters_are_documented():
    assert len(ELEMENT_PARAMETERS) == PE.size
