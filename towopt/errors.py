"""One failure convention for every solve (docs/model.md §8).

Every solve returns a result with a `status` (a `Status`) and a `message`; `result.ok` tells
success, `result.raise_if_failed()` raises the result's own `SolveError` subclass carrying
the result. The solve functions take `throw=True` (the default: raise on failure, as diffrax
does) or `throw=False` (return the failed result for inspection). Bad input is an
`InputError` raised before any computation. The command line maps these classes to exit
codes in one table (`towopt.cli.EXIT_CODES`).
"""

from __future__ import annotations

import enum
from typing import ClassVar, Self


class Status(enum.Enum):
    """How a solve ended. `kind` classifies failures: "numerical" (the solver could not
    converge), "physical" (the state left what the model means), "infeasible" (no answer
    meets the request), "interrupted" (the user stopped it)."""

    SUCCESS = "success"
    NEWTON_FAILED = "newton_failed"
    CONTINUATION_STALLED = "continuation_stalled"
    SPURIOUS_ROOT = "spurious_root"
    STEP_FAILED = "step_failed"
    PITCH_LIMIT = "pitch_limit"
    INTERRUPTED = "interrupted"
    UNREACHABLE = "unreachable"
    LIMIT_EXCEEDED = "limit_exceeded"
    NOT_SOLVED = "not_solved"

    @property
    def kind(self) -> str:
        return _KINDS[self]


_KINDS = {
    Status.SUCCESS: "success",
    Status.NEWTON_FAILED: "numerical",
    Status.CONTINUATION_STALLED: "numerical",
    Status.SPURIOUS_ROOT: "numerical",
    Status.STEP_FAILED: "numerical",
    Status.NOT_SOLVED: "numerical",
    Status.PITCH_LIMIT: "physical",
    Status.UNREACHABLE: "infeasible",
    Status.LIMIT_EXCEEDED: "infeasible",
    Status.INTERRUPTED: "interrupted",
}


class TowoptError(Exception):
    """Base of every error towopt raises on purpose."""


class InputError(TowoptError, ValueError):
    """Input that cannot be used (a file, a field, an argument); the message names it."""


class ScenarioError(InputError):
    """A scenario (or related input file) that cannot be used; the message says why."""


class OutputError(InputError):
    """An output that cannot be written. Checked before any computation where possible;
    a write that fails after one saves the result elsewhere, and `result` holds it."""

    def __init__(self, message: str, result: object | None = None):
        super().__init__(message)
        self.result = result


class CompilerError(TowoptError):
    """No C compiler, or a compile that failed."""


class StrictError(TowoptError):
    """A result that carries warnings, under `--strict` (or `strict=True`)."""


class SolveError(TowoptError):
    """A solve that failed; `result` holds what it reached (its `status` says how it
    ended), or None when nothing was computed."""

    def __init__(self, message: str, result: Solved | None = None):
        super().__init__(message)
        self.result = result

    @property
    def status(self) -> Status | None:
        return None if self.result is None else self.result.status


class SteadyError(SolveError):
    """A steady straight tow or steady turn that did not converge."""


class SimulationError(SolveError):
    """A run that could not go on; `result` holds the samples up to the stop."""


class DesignError(SolveError):
    """A design target that cannot be met; the message says why and what is reachable."""


class OptimizationError(SolveError):
    """An optimal control problem IPOPT did not solve."""


class CalibrationError(SolveError):
    """A calibration that could not start or did not converge."""


class Solved:
    """Mixin of every result: `status`, `message`, `ok`, `raise_if_failed()`."""

    error: ClassVar[type[SolveError]] = SolveError
    status: Status
    message: str

    @property
    def ok(self) -> bool:
        return self.status is Status.SUCCESS

    def raise_if_failed(self) -> Self:
        """The result itself when it succeeded; else raise its SolveError (carrying it)."""
        if not self.ok:
            raise self.error(self.message or f"failed: {self.status.value}", self)
        return self

    def returned(self, throw: bool) -> Self:
        """What a solve hands back: the result, raised first if it failed and `throw`."""
        return self.raise_if_failed() if throw else self
