"""The compiled time stepper (docs/model.md §7.4, §11.2): the step equation generated as C by
CasADi, driven by hand-written C (templates/stepper.c) that solves it by Newton with a banded
factorization of the Jacobian, kept across iterations and steps while it still contracts
(modified Newton), each step's Newton started from a predictor of its end acceleration, and
loaded with ctypes.

The simulator's compiled backend steps through `CompiledStepper.block`: (q, v, a, t0, dt, p,
chunks) -> the state after each chunk, and each step's residual and pitch.
"""

import ctypes
import weakref
from pathlib import Path

import casadi as ca
import numpy as np

from .compile import cached_library, generate_source, library_for, package_digest
from .evaluation import evaluate_samples
from .integrators import (
    NEGLIGIBLE_STEP,
    NEWTON_ITERATIONS,
    Integrator,
    step_residual,
    stiff_ratio,
)
from .system import SymbolClass, System, structure_key
from .towpath import states_at

TEMPLATES = Path(__file__).parent / "templates"
THETA = 0.5
"""The factorized Jacobian is refreshed when an iteration contracts |R|_inf by less than
this factor (a fresh one then restarts the iteration, exact Newton)."""

_double = ctypes.POINTER(ctypes.c_double)


def band_of(sparsity: ca.Sparsity, border: int) -> tuple[int, int]:
    """(lower, upper) bandwidth of the leading block of a square sparsity, the last
    `border` rows and columns left out."""
    rows, cols = (np.array(x) for x in sparsity.get_triplet())
    nb = sparsity.size1() - border
    inside = (rows < nb) & (cols < nb)
    d = rows[inside] - cols[inside]
    return int(max(d.max(initial=0), 0)), int(max(-d.min(initial=0), 0))


def jacobian_places(sparsity: ca.Sparsity, border: int, kl: int, ku: int) -> np.ndarray:
    """Where each structural nonzero of the Jacobian (CasADi's order) goes in stepper.c's
    matrix: the band in LAPACK's layout, then the border's blocks B, C, D."""
    rows, cols = (np.array(x) for x in sparsity.get_triplet())
    nb, m = sparsity.size1() - border, border
    ldab = 2 * kl + ku + 1
    band, b0 = kl + ku + rows - cols + cols * ldab, ldab * nb
    places = np.where(
        cols < nb,
        np.where(rows < nb, band, b0 + nb * m + (rows - nb) * nb + cols),
        np.where(
            rows < nb, b0 + (cols - nb) * nb + rows, b0 + 2 * nb * m + (rows - nb) * m + cols - nb
        ),
    )
    return places.astype(int)


def stepper_model(
    system: System, integrator: Integrator, sx: bool
) -> tuple[list[ca.Function], str]:
    """The step equation towopt_g (a1, params) -> R and towopt_jg -> (dR/da1, R), params =
    [q0; v0; a0; tow (9); dt; p], and the C constants stepper.c takes them with."""
    g = step_residual(system, None, integrator, sx)
    S: SymbolClass = ca.SX if sx else ca.MX
    a1, params = S.sym("a1", g.size1_in(0)), S.sym("params", g.size1_in(1))
    R = g(a1, params)
    J = ca.jacobian(R, a1)
    functions = [
        ca.Function("towopt_g", [a1, params], [R]),
        ca.Function("towopt_jg", [a1, params], [J, R]),
    ]
    border = int(system.layout.winch)
    kl, ku = band_of(J.sparsity(), border)
    places = jacobian_places(J.sparsity(), border, kl, ku)
    pitch = system.layout.pitch_index
    _, _, beta, gamma = integrator.coefficients
    constants = [
        f"#define TOWOPT_NQ {system.nq}",
        f"#define TOWOPT_NP {system.parameters.size}",
        f"#define TOWOPT_BORDER {border}",
        f"#define TOWOPT_KL {kl}",
        f"#define TOWOPT_KU {ku}",
        f"#define TOWOPT_BETA {beta!r}",
        f"#define TOWOPT_GAMMA {gamma!r}",
        f"#define TOWOPT_STIFF_RATIO {stiff_ratio(integrator)!r}",
        f"#define TOWOPT_PITCH_INDEX {-1 if pitch is None else pitch}",
        f"#define TOWOPT_JAC_NNZ {len(places)}",
        f"static const int TOWOPT_JAC_PLACE[] = {{{', '.join(map(str, places))}, 0}};",
    ]
    return functions, "\n".join(constants) + "\n"


def observe_function(system: System, sx: bool) -> ca.Function:
    """`System.observe` (SX-expanded when `sx`) named towopt_observe, for the stepper's
    library: the run's outputs evaluated in C (`CompiledStepper.observe`)."""
    observe = system.observe_sx if sx else system.observe
    S: SymbolClass = ca.SX if sx else ca.MX
    inputs = [S.sym(name, observe.sparsity_in(name)) for name in observe.name_in()]
    outputs = observe(*inputs)
    return ca.Function("towopt_observe", inputs, outputs, observe.name_in(), observe.name_out())


def stepper_source(system: System, integrator: Integrator, sx: bool) -> str:
    """The C of the stepper for a system's structure, one file: its generated step equation
    (the tow state and the parameters as inputs) and outputs (`observe_function`), the
    constants, the templates."""
    functions, constants = stepper_model(system, integrator, sx)
    functions.append(observe_function(system, sx))
    templates = [(TEMPLATES / name).read_text() for name in ("towopt_work.h", "stepper.c")]
    return "\n".join([generate_source(functions, "towopt_stepper"), constants, *templates])


MODULE = "towopt_stepper"


def stepper_key(system: System, integrator: Integrator, sx: bool) -> list[str]:
    """The compile cache's key of a system's stepper: the model's structure, not its
    numbers (the source is generated only to compile), the integrator and towopt's source."""
    return [
        "stepper",
        structure_key(system.scenario),
        repr((integrator.coefficients, sx)),
        package_digest(),
    ]


def is_cached(system: System, integrator: Integrator, sx: bool) -> bool:
    """Whether the stepper of this structure and integrator is compiled already (cached)."""
    return cached_library(stepper_key(system, integrator, sx), MODULE).exists()


class CompiledStepper:
    """Chunks of `steps` fixed steps in compiled C (see the module's docstring), run a block
    of chunks per call (`block`). The tow point's states (and, with a parameter_path, the
    parameters) of the steps are evaluated here, for many chunks at once, and passed in.
    `stats` accumulates [Newton iterations, Jacobians, residual-only evaluations, seconds in
    Jacobians, in residuals, in factorizations]. `observe`: the system's outputs
    (`System.observe`) compiled in the same library, for the run's samples. `predictor`:
    each step's Newton starts from a_k + w (a_{k-1} - a_k) (docs/model.md §7.4); False:
    from a_k."""

    BLOCK = 200
    """Chunks whose tow states are evaluated in one call of the tow path."""

    def __init__(
        self,
        system: System,
        tow_path: ca.Function,
        integrator: Integrator,
        tolerance: float,
        accept: float,
        steps: int,
        *,
        sx: bool,
        parameter_path: ca.Function | None = None,
        theta: float = THETA,
        max_iter: int = NEWTON_ITERATIONS,
    ):
        source = lambda: stepper_source(system, integrator, sx)  # noqa: E731
        self.library = library_for(stepper_key(system, integrator, sx), MODULE, source)
        self.observe = ca.external("towopt_observe", str(self.library))
        lib = ctypes.CDLL(str(self.library))
        lib.towopt_stepper_new.restype = ctypes.c_void_p
        lib.towopt_stepper_free.argtypes = [ctypes.c_void_p]
        lib.towopt_stepper_block.restype = ctypes.c_int
        address = ctypes.c_void_p  # of a float64 array: `.ctypes.data` (the quickest to pass)
        lib.towopt_stepper_block.argtypes = [
            ctypes.c_void_p,
            *[address] * 4,
            ctypes.c_double,
            address,
            *[ctypes.c_int] * 3,
            *[ctypes.c_double] * 3,
            ctypes.c_int,
            ctypes.c_double,
            ctypes.c_int,
            *[address] * 6,
        ]
        lib.towopt_stepper_solve.argtypes = [ctypes.c_void_p, _double, _double]
        self._solve = lib.towopt_stepper_solve
        self._state = lib.towopt_stepper_new()
        if not self._state:
            raise MemoryError("the compiled stepper could not allocate its work memory")
        weakref.finalize(self, lib.towopt_stepper_free, self._state)
        self._run = lib.towopt_stepper_block
        self.nq, self.steps = system.nq, steps
        am, af, _, _ = integrator.coefficients
        self._weight = np.array([af] * 6 + [am] * 3)  # of the step's start, as step_residual
        self._alpha_f = af
        self._tow_path, self._parameter_path = tow_path, parameter_path
        self._p = np.zeros(0)  # the parameters the block's parameter path was evaluated with
        self._block: tuple = (None, None, 0, None, None)  # (t0, dt, steps, tow, p)
        self.tolerance = (tolerance, accept)  # [N]: Newton's, and the accepted residual
        self.settings = (NEGLIGIBLE_STEP, max_iter, theta)
        self.predictor = True
        self.stats = np.zeros(6)

    def _inputs(self, t0: float, dt: float, p: np.ndarray, steps: int):
        """The tow states [steps, 9] and parameters [steps, n_p] (or [n_p]) of `steps` steps
        from t0, from the block evaluated last or a new one."""
        start, step, count, tow, params = self._block
        i = 0 if start is None else int(round((t0 - start) / dt))
        if (
            start is None
            or step != dt
            or abs(start + i * dt - t0) > min(1e-9 * max(1.0, abs(t0)), 1e-6 * dt)
            or not 0 <= i <= count - steps
            or (self._parameter_path is not None and not np.array_equal(self._p, p))
        ):
            count, i = max(self.BLOCK * self.steps, steps), 0
            times = t0 + dt * np.arange(count + 1)
            states = states_at(self._tow_path, times)
            tow = np.ascontiguousarray((1 - self._weight) * states[1:] + self._weight * states[:-1])
            params = np.ascontiguousarray(np.ravel(p), float)
            if self._parameter_path is not None:  # averaged with alpha_f, as step_residual
                (path,) = evaluate_samples(
                    self._parameter_path, count + 1, [times[:, None], np.ravel(p)]
                )
                params = np.ascontiguousarray(
                    (1 - self._alpha_f) * path[1:] + self._alpha_f * path[:-1]
                )
                self._p = np.array(p, float)
            self._block = (t0, dt, count, tow, params)
        if params.ndim == 2:
            return tow[i : i + steps], params[i : i + steps]
        return tow[i : i + steps], np.ascontiguousarray(np.ravel(p), float)

    def block(self, q, v, a, t0, dt, p, chunks: int):
        """`chunks` chunks in one call: the states after each [chunks, nq] (q, v, a), the
        residuals and pitch after each step [chunks, steps] (inf and 0 past a failed
        step, after which the block stops)."""
        n, k = self.nq, self.steps
        tow, params = self._inputs(float(t0), float(dt), p, chunks * k)
        x = [np.ascontiguousarray(w, float) for w in (q, v, a)]
        Q, V, A = (np.zeros((chunks, n)) for _ in range(3))
        residual, pitch = np.full((chunks, k), np.inf), np.zeros((chunks, k))
        self._run(
            self._state,
            *(w.ctypes.data for w in (*x, tow)),
            float(dt),
            params.ctypes.data,
            params.shape[1] if params.ndim == 2 else 0,
            chunks,
            k,
            *self.tolerance,
            *self.settings,
            int(self.predictor),
            *(w.ctypes.data for w in (Q, V, A, residual, pitch, self.stats)),
        )
        return Q, V, A, residual, pitch

    def solve(self, jacobian_nonzeros, rhs) -> np.ndarray:
        """J^-1 rhs by the stepper's factorization, J given by its nonzeros (for tests)."""
        jac = np.ascontiguousarray(jacobian_nonzeros, float)
        x = np.array(rhs, float)
        if self._solve(self._state, jac.ctypes.data_as(_double), x.ctypes.data_as(_double)):
            raise ZeroDivisionError("the stepper's factorization met a zero pivot")
        return x
