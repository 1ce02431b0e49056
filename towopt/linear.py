"""Linear state-space model about a steady tow (what depth and heading controllers are
designed on): x_dot = A x + B u, with the ship's speed and heading rate as inputs.

State z = [q_rel; w; psi]: generalized coordinates relative to the tow point (cable nodes and
body CG minus the tow point; Euler angles as they are), their rates w, and the ship heading
psi [rad]. Inputs u = [U (m/s), r (rad/s)]. The ship is kinematic: its tow point moves at
U (cos psi, sin psi, 0) and accelerates at U r (-sin psi, cos psi, 0) (inputs held constant).
By horizontal translation invariance (the current varies with depth at most) the ship's
position drops out, so the steady tow is an equilibrium of these equations; A and B are
their exact Jacobians there.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .steady import SteadyResult, solve_steady
from .system import System


@dataclass
class LinearModel:
    A: np.ndarray  # [n, n]
    B: np.ndarray  # [n, 2]
    state_names: list[str]
    equilibrium: np.ndarray  # z at the steady tow
    inputs: np.ndarray  # [U, r] at the steady tow
    steady: SteadyResult
    dynamics: ca.Function  # (z, u) -> z_dot, the nonlinear model linearized

    @property
    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def modes(self) -> list[tuple[float, float, float]]:
        """(natural frequency [rad/s], damping ratio, eigenvalue real part) of each
        oscillatory pair, and (0, 1, real part) for real eigenvalues, by frequency."""
        out = []
        for lam in self.eigenvalues:
            if lam.imag < -1e-12:
                continue
            wn = abs(lam)
            out.append((float(wn), float(-lam.real / wn) if wn > 0 else 1.0, float(lam.real)))
        return sorted(out)


def linearize(system: System, velocity=None, *, p: np.ndarray | None = None) -> LinearModel:
    """Linear model about the steady straight tow at `velocity` [m/s] (default the
    scenario's initial tow velocity)."""
    steady = solve_steady(system, velocity, p=p)
    p = system.parameters if p is None else np.asarray(p, float)
    lay = system.layout
    n = system.nq
    F, S = system.symbolic_residual()
    z, u, a_rel = S.sym("z", 2 * n + 1), S.sym("u", 2), S.sym("a_rel", n)
    q_rel, w, psi = z[:n], z[n : 2 * n], z[2 * n]
    U, r = u[0], u[1]
    v0 = ca.vertcat(U * ca.cos(psi), U * ca.sin(psi), 0)
    a0 = ca.vertcat(-U * r * ca.sin(psi), U * r * ca.cos(psi), 0)
    E = ca.DM(lay.translation_matrix())  # positions translate; angles, winch length do not
    V, A0 = E @ v0, E @ a0
    R = F(q_rel, w + V, a_rel + A0, ca.vertcat(0, 0, 0, v0, a0), p)
    # z_dot = [w; a_rel(z, u); r] with R(z, u, a_rel) = 0. At the equilibrium R = 0, so
    # d a_rel = -M^-1 (dR/dz dz + dR/du du): only Jacobians of R are needed.
    blocks = [ca.jacobian(R, a_rel), ca.jacobian(R, z), ca.jacobian(R, u), R]
    parts = ca.Function("linear_parts", [z, u, a_rel], blocks)
    Zm, Um = ca.MX.sym("z", 2 * n + 1), ca.MX.sym("u", 2)
    M_, _, _, R_ = parts(Zm, Um, ca.MX.zeros(n))
    f = ca.Function(
        "towed_dynamics",
        [Zm, Um],
        [ca.vertcat(Zm[n : 2 * n], -ca.solve(M_, R_, "csparse"), Um[1])],
        ["z", "u"],
        ["z_dot"],
    )
    x0 = steady.tow_point
    q_eq = steady.q - lay.translated(x0)
    speed = float(np.linalg.norm(steady.velocity))
    heading = float(np.arctan2(steady.velocity[1], steady.velocity[0])) if speed > 0 else 0.0
    z_eq = np.concatenate([q_eq, np.zeros(n), [heading]])
    u_eq = np.array([speed, 0.0])
    M, Rz, Ru, _ = (np.array(m) for m in parts(z_eq, u_eq, np.zeros(n)))
    A = np.zeros((2 * n + 1, 2 * n + 1))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n] = -np.linalg.solve(M, Rz)
    B = np.zeros((2 * n + 1, 2))
    B[n : 2 * n] = -np.linalg.solve(M, Ru)
    B[2 * n, 1] = 1.0
    names = [f"q[{i}]" for i in range(n)] + [f"qdot[{i}]" for i in range(n)] + ["ship_heading"]
    return LinearModel(A, B, names, z_eq, u_eq, steady, f)


@dataclass
class FrequencyResponse:
    """The linear response of the steady tow to a harmonic motion of the tow point
    (docs/model.md §10.2): per unit tow-point displacement along global X, Y, Z (complex
    amplitudes, response = Re(H X e^{i w t})) at the frequencies `omega` [rad/s], of the
    body's depth [m/m] and of the tow-point tension |tow_point_force| [N/m]."""

    omega: np.ndarray  # [n] rad/s
    body_heave: np.ndarray  # [n, 3] complex, m/m
    tension: np.ndarray  # [n, 3] complex, N/m
    steady: SteadyResult

    def variance(self, omega, displacement) -> tuple[float, float]:
        """(body-heave variance [m^2], tension variance [N^2]) of a sum of harmonics of the
        tow point: Re(displacement_i e^{i omega_i t}), displacement [n, 3] complex [m], by
        superposition (each frequency interpolated linearly on this response's grid)."""
        w = np.abs(np.asarray(omega, float))
        d = np.asarray(displacement, complex)
        d = np.where((np.asarray(omega) < 0)[:, None], np.conj(d), d)  # cos is even

        def at(h):
            return np.column_stack(
                [
                    np.interp(w, self.omega, h[:, j].real)
                    + 1j * np.interp(w, self.omega, h[:, j].imag)
                    for j in range(3)
                ]
            )

        heave = np.sum(at(self.body_heave) * d, axis=1)
        tension = np.sum(at(self.tension) * d, axis=1)
        return float(np.sum(np.abs(heave) ** 2) / 2), float(np.sum(np.abs(tension) ** 2) / 2)


def frequency_response(
    system: System,
    omega,
    velocity=None,
    *,
    p: np.ndarray | None = None,
    steady: SteadyResult | None = None,
) -> FrequencyResponse:
    """The steady straight tow's linear response to a harmonic tow-point displacement
    (docs/model.md §10.2): R(q, v, a, tow) linearized about the steady state (the cable
    translating rigidly with the tow point, which R does not see: the current varies with
    depth at most), (K + i w C - w^2 M) Q = -(K_t + i w C_t - w^2 M_t) X, with K, C, M the
    Jacobians of R in q, v, a and K_t, C_t, M_t those in the tow point's position, velocity
    and acceleration; outputs through the Jacobians of `System.observe`. Drag is linearized
    about the steady flow: valid for motions small against the tow's own speed. steady:
    the steady tow at `velocity`, if already solved (else solved here)."""
    steady = solve_steady(system, velocity, p=p) if steady is None else steady
    p = system.parameters if p is None else np.asarray(p, float)
    n = system.nq
    q, v, a = (ca.MX.sym(s, n) for s in "qva")
    tow, P = ca.MX.sym("tow", 9), ca.MX.sym("p", p.size)
    R = system.residual(q, v, a, tow, P)
    obs = system.observe(q=q, v=v, a=a, tow=tow, p=P)
    depth = obs["body_position"][2]
    tension = ca.norm_2(obs["tow_point_force"])
    parts = ca.Function(
        "frequency_parts",
        [q, v, a, tow, P],
        [ca.jacobian(e, x) for e in (R, depth, tension) for x in (q, v, a, tow)],
    )
    v_s = system.translation_velocity(steady.velocity)
    tow_s = np.concatenate([steady.tow_point, steady.velocity, np.zeros(3)])
    J = [np.array(m) for m in parts(steady.q, v_s, np.zeros(n), tow_s, p)]
    omega = np.atleast_1d(np.asarray(omega, float))
    heave, pull = np.zeros((len(omega), 3), complex), np.zeros((len(omega), 3), complex)
    for i, w in enumerate(omega):
        s = np.array([1.0, 1j * w, -(w**2)])  # d/dt of a harmonic: position, rate, acceleration

        def state(Jq, Jv, Ja, s=s):
            return s[0] * Jq + s[1] * Jv + s[2] * Ja

        def tow_part(Jt, s=s):
            return s[0] * Jt[:, :3] + s[1] * Jt[:, 3:6] + s[2] * Jt[:, 6:9]

        Q = -np.linalg.solve(state(*J[0:3]), tow_part(J[3]))  # [n, 3]
        heave[i] = state(*J[4:7]) @ Q + tow_part(J[7])
        pull[i] = state(*J[8:11]) @ Q + tow_part(J[11])
    return FrequencyResponse(
        omega, heave.reshape(len(omega), 3), pull.reshape(len(omega), 3), steady
    )


def sea_state_response(
    system: System, motion, velocity=None, *, p=None, points: int = 400, steady=None
) -> dict:
    """Linear (frequency-domain) statistics of the steady straight tow in the scenario's
    waves (docs/model.md §10.2): the standard deviations of the tow point's heave [m], the
    body's depth [m] and the tow-point tension [N], superposing the response to each wave
    component at its encounter frequency (`ShipMotion.harmonics`) on a grid of `points`
    frequencies. A screening estimate: exact for small motions, while the time domain keeps
    the drag's nonlinearity, slack and snap. velocity [m/s]: default the scenario's;
    steady: that steady tow, if already solved."""
    steady = solve_steady(system, velocity, p=p) if steady is None else steady
    omega, displacement = motion.harmonics(steady.velocity)
    top = float(np.sqrt(np.sum(np.abs(displacement[:, 2]) ** 2) / 2))
    w = np.abs(omega)
    grid = np.linspace(max(w.min() * 0.9, 1e-3), w.max() * 1.1, points)
    response = frequency_response(system, grid, p=p, steady=steady)
    heave, tension = response.variance(omega, displacement)
    return {
        "tow_point_heave_std": top,
        "body_heave_std": float(np.sqrt(heave)),
        "tension_std": float(np.sqrt(tension)),
        "heave_ratio": float(np.sqrt(heave)) / top if top > 0 else None,
        "response": response,
    }
