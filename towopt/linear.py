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
    translating = lay.position_mask  # Euler angles do not translate
    V = ca.DM(translating) * ca.repmat(v0, n // 3, 1)
    A0 = ca.DM(translating) * ca.repmat(a0, n // 3, 1)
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
    q_eq = steady.q - translating * np.tile(x0, n // 3)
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
