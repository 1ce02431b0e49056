"""Structure-exploiting solvers for the fastest U-turn (issue: usable optimal control, speed):
what the shipped transcription costs with IPOPT, its derivatives structured (as shipped),
by CasADi's AD of its MX graph or expanded to SX, and the
same manoeuvre in stage form (x_{k+1} = F(x_k, u_k)) with IPOPT and with Fatrop, CasADi's
Riccati-based interior-point solver.

The stage form: the state of node k is (q, v, a, ship X, Y, heading, speed U, turn rate r,
the tow point's horizontal acceleration W, T); its control is (a_{k+1}, dU/dt, dr/dt), so
Newmark (average acceleration, docs/model.md §10.3), the trapezoidal ship kinematics and
the tow point's Newmark update give x_{k+1} explicitly; T is a state with identity dynamics;
R(q, v, a, tow) = 0 is a path constraint of each node after the first. Its end set is
simpler than the shipped one (§10.4): the last interval straight at constant speed, the
heading reversed, every position row moving within 0.05 m/s of the ship's translation and
accelerating within 0.01 m/s^2 (no unknown steady tow), so its optimum differs.

Run: python studies/optimization/stage_form.py   (about 10 minutes)
Writes studies/optimization/STAGE_FORM.md.
"""

import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from reporting import towopt_source  # noqa: E402
from timing import machine  # noqa: E402

from towopt import build_system, load_problem, load_scenario  # noqa: E402
from towopt.ocp import ipopt_solver, transcribe  # noqa: E402

HERE = Path(__file__).parent
PROBLEM = HERE.parents[1] / "scenarios" / "optimization" / "fastest_uturn.toml"
FATROP_ITERATIONS = 100
FATROP_WALL = 150.0
"""[s] a Fatrop solve is stopped after this (in a child process): its restoration phase can
stall without counting iterations."""
IPOPT = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.mumps_pivot_order": 5,
    "ipopt.mumps_permuting_scaling": 0,
    "ipopt.mumps_scaling": 0,
    "ipopt.tol": 1e-8,
}


def timers(stats: dict) -> str:
    """IPOPT's Hessian and constraint-Jacobian wall times [s] from its stats."""
    return f"{stats.get('t_wall_nlp_hess_l', 0):.1f} / {stats.get('t_wall_nlp_jac_g', 0):.1f}"


SHIPPED = (
    ("structured derivatives (as `optimize` runs it)", {}),
    ("MX graph, CasADi's AD of it", {"structured": False}),
    ("expanded to SX, CasADi's AD of it", {"expand": True}),
)
"""The shipped transcription's derivative paths (`ocp.ipopt_solver`'s options)."""


def shipped(system, problem, options: dict) -> dict:
    """The shipped transcription (`ocp.transcribe`) with IPOPT, its derivatives as
    `options` to `ocp.ipopt_solver` say."""
    nlp = transcribe(system, problem, system.parameters)
    t0 = time.perf_counter()
    solver = ipopt_solver(nlp, **options)
    t1 = time.perf_counter()
    sol = solver(x0=nlp.x.x0, **nlp.bounds)
    t2 = time.perf_counter()
    st = solver.stats()
    return {
        "build": t1 - t0,
        "solve": t2 - t1,
        "iterations": st["iter_count"],
        "status": st["return_status"],
        "T": float(nlp.x.unpack(sol["x"])["T"]),
        "timers": timers(st),
    }


class StageForm:
    """The fastest U-turn in stage form on an Opti stack (see the module docstring)."""

    def __init__(self, system, problem):
        nlp = transcribe(system, problem, system.parameters)  # the start and the warm start
        self.guess = nlp.x.unpack(nlp.x.x0)
        n, N, lim = system.nq, problem.intervals, problem.limits
        self.n, self.N = n, N
        p, R = system.parameters, system.residual_sx
        translation = system.layout.translation_matrix()
        rows = np.flatnonzero(translation.any(axis=1))
        nx, nu = 3 * n + 8, n + 2
        x, u = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
        step = ca.Function("F", [x, u], [self._step(x, u)])
        residual = ca.Function("R", [x], [R(x[:n], x[n : 2 * n], x[2 * n : 3 * n], _tow(x, n), p)])
        opti = self.opti = ca.Opti()
        X, U = [], []
        for k in range(N + 1):  # in stage order, as Fatrop's structure detection requires
            X.append(opti.variable(nx))
            if k < N:
                U.append(opti.variable(nu))
        start = np.concatenate(
            [self.guess[b][0] for b in ("q", "v", "a")]
            + [[0, 0, 0, self.guess["controls"][0][0], 0, 0, 0]]
        )

        def stage(k):
            s = X[k]
            if k == 0:
                opti.subject_to(s[: 3 * n + 7] == start)
            else:
                opti.subject_to(residual(s) == 0)
                opti.subject_to(
                    opti.bounded(
                        -problem.depth_band, s[nlp.depth_index] - nlp.z0, problem.depth_band
                    )
                )
                opti.subject_to(opti.bounded(lim.speed_min, s[3 * n + 3], lim.speed_max))
                opti.subject_to(opti.bounded(-lim.turn_rate_max, s[3 * n + 4], lim.turn_rate_max))
            if k < N:
                du, dr = U[k][n], U[k][n + 1]
                opti.subject_to(opti.bounded(-lim.acceleration_max, du, lim.acceleration_max))
                opti.subject_to(
                    opti.bounded(-lim.turn_acceleration_max, dr, lim.turn_acceleration_max)
                )
                if k == N - 1:  # the last interval straight at constant speed
                    opti.subject_to(U[k][n:] == 0)
                    opti.subject_to(s[3 * n + 4] == 0)  # (so r_N = 0: not stated again)
                return
            psi, speed = s[3 * n + 2], s[3 * n + 3]
            still = translation @ ca.vertcat(speed * ca.cos(psi), speed * ca.sin(psi), 0)
            opti.subject_to(psi == problem.heading_change)
            opti.subject_to(opti.bounded(-0.05, (s[n : 2 * n] - still)[rows], 0.05))
            opti.subject_to(opti.bounded(-0.01, s[2 * n : 3 * n][rows], 0.01))
            opti.subject_to(opti.bounded(10.0, s[3 * n + 7], 20000.0))

        for k in range(N):
            opti.subject_to(X[k + 1] == step(X[k], U[k]))
            stage(k)
        stage(N)
        opti.minimize(X[N][3 * n + 7])
        self.X, self.U = X, U

    def _step(self, x, u):
        n, N = self.n, self.N
        q, v, a = x[:n], x[n : 2 * n], x[2 * n : 3 * n]
        X, Y, psi, U, r, Wx, Wy, T = (x[3 * n + i] for i in range(8))
        a1, du, dr = u[:n], u[n], u[n + 1]
        h = T / N
        U1, r1 = U + h * du, r + h * dr
        psi1 = psi + h / 2 * (r + r1)
        c, s, c1, s1 = ca.cos(psi), ca.sin(psi), ca.cos(psi1), ca.sin(psi1)
        return ca.vertcat(
            q + h * v + h**2 / 4 * (a + a1),
            v + h / 2 * (a + a1),
            a1,
            X + h / 2 * (U * c + U1 * c1),
            Y + h / 2 * (U * s + U1 * s1),
            psi1,
            U1,
            r1,
            2 * (U1 * c1 - U * c) / h - Wx,  # the tow point's Newmark update, for W_{k+1}
            2 * (U1 * s1 - U * s) / h - Wy,
            T,
        )

    def warm_start(self):
        g, N = self.guess, self.N
        h = g["T"] / N
        for k in range(N + 1):
            blocks = [g["q"][k], g["v"][k], g["a"][k], g["ship"][k], g["controls"][k]]
            self.opti.set_initial(
                self.X[k], np.concatenate([*blocks, g["tow_acceleration"][k], [g["T"]]])
            )
            if k < N:
                rates = (g["controls"][k + 1] - g["controls"][k]) / h
                self.opti.set_initial(self.U[k], np.concatenate([g["a"][k + 1], rates]))

    def solve(self, solver: str, options: dict) -> dict:
        t0 = time.perf_counter()
        self.opti.solver(solver, {"expand": True, "print_time": False} | options)
        try:
            sol = self.opti.solve()
            st, ok = sol.stats(), True
        except RuntimeError as exc:  # failed or out of iterations: what it reported
            sol, ok = None, False
            try:
                st = self.opti.stats()
            except RuntimeError:  # (refused before iterating)
                st = {}
            reason = str(exc).strip().splitlines()[-1][-120:]
        wall = time.perf_counter() - t0
        return {
            "sol": sol,
            "wall": wall,
            "iterations": st.get("iter_count", "-"),
            "status": st.get("return_status", "")
            if ok
            else f"failed: {st.get('return_status', reason)}",
            "T": float(sol.value(self.X[-1][-1])) if ok else float("nan"),
            "timers": timers(st) if solver == "ipopt" else "-",
        }


def _limited(stage: "StageForm", solver: str, options: dict) -> dict:
    """`stage.solve` in a forked child, stopped after FATROP_WALL seconds."""
    import multiprocessing as mp

    def child(pipe):
        r = stage.solve(solver, options)
        r.pop("sol")
        pipe.send(r)

    here, there = mp.get_context("fork").Pipe()
    worker = mp.get_context("fork").Process(target=child, args=(there,))
    t0 = time.perf_counter()
    worker.start()
    if here.poll(FATROP_WALL):
        r = here.recv()
    else:
        r = {
            "wall": time.perf_counter() - t0,
            "iterations": "-",
            "T": float("nan"),
            "timers": "-",
            "status": f"stopped after {FATROP_WALL:.0f} s without an answer",
        }
    worker.kill()
    worker.join()
    return r


def _tow(x, n):
    X, Y, psi, U, _, Wx, Wy = (x[3 * n + i] for i in range(7))
    return ca.vertcat(X, Y, 0, U * ca.cos(psi), U * ca.sin(psi), 0, Wx, Wy, 0)


def main():
    t_start = time.perf_counter()
    spec, problem = load_problem(PROBLEM)
    system = build_system(load_scenario((PROBLEM.parent / spec.scenario).resolve()))
    rows = []
    for label, options in SHIPPED:
        r = shipped(system, problem, options)
        rows.append(
            (
                f"shipped transcription, {label}",
                "IPOPT",
                f"{r['build']:.1f}",
                f"{r['solve']:.1f}",
                r["iterations"],
                r["status"],
                f"{r['T']:.2f}",
                r["timers"],
            )
        )
        print(rows[-1], flush=True)
    stage = StageForm(system, problem)
    stage.warm_start()
    fatrop = {
        "structure_detection": "auto",
        "fatrop.print_level": 0,
        "fatrop.max_iter": FATROP_ITERATIONS,
    }
    runs = [
        ("stage form, from the simulation", "IPOPT", "ipopt", IPOPT),
        ("stage form, from the simulation", "Fatrop", "fatrop", fatrop),
        (
            "stage form, from IPOPT's optimum (primal and dual)",
            "Fatrop",
            "fatrop",
            fatrop | {"fatrop.mu_init": 1e-5},
        ),
    ]
    optimum = None
    for what, name, solver, options in runs:
        if optimum is not None and "optimum" in what:
            stage.opti.set_initial(optimum.value_variables())
            stage.opti.set_initial(stage.opti.lam_g, optimum.value(stage.opti.lam_g))
        r = stage.solve(solver, options) if solver == "ipopt" else _limited(stage, solver, options)
        if solver == "ipopt":
            optimum = r["sol"]
        rows.append(
            (
                what,
                name,
                "in the wall",
                f"{r['wall']:.1f}",
                r["iterations"],
                r["status"],
                f"{r['T']:.2f}",
                r["timers"],
            )
        )
        print(rows[-1], flush=True)
    lines = [
        "# Structure-exploiting solvers for the fastest U-turn",
        "",
        f"Machine: {machine()}. Generated by `python studies/optimization/stage_form.py` in one "
        f"run ({time.perf_counter() - t_start:.0f} s), {towopt_source()}. Problem: "
        f"`scenarios/optimization/fastest_uturn.toml`, {problem.intervals} intervals, "
        f"{system.nq} coordinates. Fatrop: at most {FATROP_ITERATIONS} iterations.",
        "",
        "The shipped transcription's rows: `ocp.transcribe` and `ocp.ipopt_solver` (build = "
        "`nlpsol`, including the structured derivatives' Functions; solve = the call), "
        "`towopt optimize` as the first. The stage form "
        "(the module docstring: a_{k+1} the control, T a state, a simpler settled end, so "
        "another optimum) on an `Opti` stack, expanded to SX; its wall time includes "
        "building the solver. One run each; timers: IPOPT's Hessian / constraint-Jacobian "
        "wall time [s].",
        "",
        "| formulation | solver | build [s] | solve [s] | iterations | status | T [s] | "
        "Hessian / Jacobian [s] |",
        "|---|---|---:|---:|---:|---|---:|---:|",
        *("| " + " | ".join(str(c) for c in row) + " |" for row in rows),
        "",
        "*Interpretation:* IPOPT's time beyond its Hessian and Jacobian is its own "
        "(the KKT factorization with MUMPS, the line search); a solver that factorizes stage by "
        "stage (Fatrop) would cut that part if it converged. A Fatrop row that failed or ran "
        "out of iterations says it does not, on this problem, from that start.",
    ]
    (HERE / "STAGE_FORM.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
