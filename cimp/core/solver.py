"""Solver: NLP -> SolveResult.

Contract
--------
:meth:`Solver.solve` (public, validates) calls :meth:`Solver._solve` (the backend).
It receives the :class:`~cimp.core.nlp.NLP`, an initial point, the parameter vector
and, for warm starts, the dual values and a :class:`WarmStart` level; each backend
translates the level into its own options (IPOPT: ``warm_start_init_point``, a small
``mu_init``, small bound pushes). What a backend builds for an NLP (a casadi ``nlpsol``
instance per option set) lives in a :class:`SolverData` made by
:meth:`Solver.create_data` and kept by the caller: pass the same ``data`` to later solves
of the same NLP to reuse it; without ``data`` a solve builds afresh. The solver object
itself stays immutable. :meth:`Solver.available` reports whether the backend runs here.
``cimp.solvers.nlpsol.NlpsolSolver`` is the public base of casadi-backed solvers.

Configs are data
----------------
A solver's ``options`` (and any config field that names a backend plugin or library) reach
casadi and the solver library, and some of their options compile code (casadi's ``jit``,
``compiler``), load a shared library (IPOPT's ``hsllib``, a ``linear_solver`` other than
``mumps``) or write files (IPOPT's ``output_file``, casadi's ``dump``). A config is shared
like data, so each ``Config`` declares an allow-list, :attr:`Solver.Config.safe_options`,
of the options known to do none of this, and validating the config refuses every other
option with a :class:`~cimp.core.errors.ConfigError` naming it and its location. Rules of
an allow-list (:func:`check_options`): :data:`SCALAR` (any finite number, string or
boolean), a ``frozenset`` of allowed string values, or a nested mapping of rules for a
dictionary-valued option. The only way past the allow-list is the process-wide switch
:func:`allow_unsafe_solver_options` (set by ``cimp plan --allow-unsafe-solver-options``;
a config cannot set it): while it is on, ``options`` are validated for structure only.
"""

from __future__ import annotations

import contextlib
import difflib
import enum
import math
import threading
import time
from abc import abstractmethod
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from pydantic import Field, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from cimp.core.component import Component, Params

#: held while casadi builds symbolic expressions or a solver instance (an NLP's
#: transcription, ``casadi.nlpsol``): casadi releases Python's lock during its calls and its
#: symbolic layer is not thread-safe, so two threads building at once can crash the
#: process. Numeric solves run outside it, in parallel.
BUILD_LOCK = threading.RLock()

#: allow-list rule: any finite number, string or boolean
SCALAR = "scalar"

#: what the options that no allow-list holds do, by name (casadi's Function and nlpsol
#: options, and the solver libraries' own); used to word the refusal
UNSAFE_OPTIONS: dict[str, str] = {
    "jit": "compiles generated code",
    "compiler": "runs a compiler command",
    "jit_options": "configures the compiler command",
    "jit_name": "names the files the compiler writes",
    "jit_temp_suffix": "names the files the compiler writes",
    "jit_cleanup": "keeps or removes the compiler's files",
    "jit_serialize": "embeds compiled code",
    "codegen_options": "configures code generation",
    "monitor": "traces the problem functions",
    "dump": "writes files",
    "dump_in": "writes files",
    "dump_out": "writes files",
    "dump_dir": "writes files",
    "dump_format": "writes files",
    "record_time": "is managed by cimp",
    "iteration_callback": "runs a callback function",
    "oracle_options": "passes options (jit included) to the problem functions",
    "common_options": "passes options (jit included) to generated functions",
    "specific_options": "passes options (jit included) to generated functions",
    "der_options": "passes options (jit included) to derivative functions",
    "forward_options": "passes options (jit included) to derivative functions",
    "reverse_options": "passes options (jit included) to derivative functions",
    "jacobian_options": "passes options (jit included) to derivative functions",
    "fd_options": "passes options (jit included) to derivative functions",
    "post_expand_options": "passes options (jit included) to generated functions",
    "external_transform": "runs external transformations",
    "cache": "injects functions",
    "custom_jacobian": "injects a function",
    "derivative_of": "injects a function",
    "user_data": "passes a raw pointer",
    "sens_linsol": "can load a linear solver library",
    "sens_linsol_options": "configures a linear solver plugin",
    "hess_lag": "injects a function",
    "jac_fg": "injects a function",
    "jac_g": "injects a function",
    "grad_f": "injects a function",
    "hsllib": "can load a library",
    "pardisolib": "can load a library",
    "libhsl_path": "can load a library",
    "linsol_plugin": "can load a library",
    "output_file": "writes a file",
    "file_print_level": "writes a file",
    "file_append": "writes a file",
    "option_file_name": "reads an options file",
    "print_options_documentation": "prints the option documentation",
    "write_solution_to_file": "writes a file",
    "solution_file": "writes a file",
    "log_file": "writes a file",
    "write_model_file": "writes a file",
    "write_model_to_file": "writes a file",
    "write_solution_style": "writes a file",
    "read_solution_file": "reads a file",
    "read_basis_file": "reads a file",
    "write_basis_file": "writes a file",
    "write_presolved_model_file": "writes a file",
    "write_presolved_model_to_file": "writes a file",
    "write_iis_model_file": "writes a file",
}

_unsafe_allowed = False


@contextlib.contextmanager
def allow_unsafe_solver_options(allow: bool = True) -> Iterator[None]:
    """Lift the solver-option allow-lists for configs validated inside the ``with`` block.

    The switch is process-wide (not per thread) and is restored on exit. ``cimp plan
    --allow-unsafe-solver-options`` sets it around loading the config; a config file
    cannot. With the lists lifted, a config can make casadi compile and run code, load
    shared libraries and write files: use it only for configs you wrote yourself.

    Examples
    --------
    >>> from cimp.core.solver import allow_unsafe_solver_options
    >>> with allow_unsafe_solver_options():
    ...     pass  # load configs here
    """
    global _unsafe_allowed
    before = _unsafe_allowed
    _unsafe_allowed = bool(allow)
    try:
        yield
    finally:
        _unsafe_allowed = before


def unsafe_solver_options_allowed() -> bool:
    """Whether :func:`allow_unsafe_solver_options` is on."""
    return _unsafe_allowed


def _refusal(path: tuple, message: str) -> ValidationError:
    err = PydanticCustomError("unsafe_solver_option", "{message}", {"message": message})
    return ValidationError.from_exception_data(
        "solver options", [InitErrorDetails(type=err, loc=path, input=None)]
    )


_HINT = "pass --allow-unsafe-solver-options to `cimp plan` to lift the allow-list"


def refuse_unsafe(path: tuple, message: str) -> None:
    """Raise the refusal of an unsafe setting at ``path`` (a tuple of keys below the
    solver's ``params``) unless :func:`allow_unsafe_solver_options` is on. For use in a
    ``Config`` validator (it raises a pydantic ``ValidationError``, which config loading
    turns into a one-line :class:`~cimp.core.errors.ConfigError`)."""
    if not _unsafe_allowed:
        raise _refusal(path, f"{message}; {_HINT}")


def check_options(options: Any, rules: Mapping[str, Any], path: tuple = ("options",)) -> None:
    """Refuse every entry of ``options`` that ``rules`` does not allow (see the module
    docstring); does nothing while :func:`allow_unsafe_solver_options` is on.

    Raises a pydantic ``ValidationError`` located at the offending key, e.g.
    ``options.hsllib: option 'hsllib' can load a library; allowed options: ...``.
    """
    if _unsafe_allowed:
        return
    if not isinstance(options, Mapping):
        raise _refusal(path, f"expected a mapping of option names to values, got {options!r}")
    allowed = ", ".join(sorted(rules)) or "(none)"
    for name, value in options.items():
        where = (*path, str(name))
        if name not in rules:
            what = UNSAFE_OPTIONS.get(str(name))
            if what is None:
                close = difflib.get_close_matches(str(name), list(rules), n=1)
                what = "is not on the allow-list of options known to be safe" + (
                    f" (did you mean {close[0]!r}?)" if close else ""
                )
            raise _refusal(where, f"option {name!r} {what}; {_HINT}; allowed options: {allowed}")
        rule = rules[name]
        if isinstance(rule, Mapping):
            check_options(value, rule, where)
        elif isinstance(rule, frozenset):
            if not isinstance(value, str) or value not in rule:
                raise _refusal(
                    where,
                    f"option {name!r} = {value!r} is not one of the values known to be safe "
                    f"({', '.join(sorted(rule))}); {_HINT}",
                )
        elif not _is_scalar(value):
            raise _refusal(
                where,
                f"option {name!r} must be a finite number, a string or a boolean (got {value!r})",
            )


def _is_scalar(value) -> bool:
    if isinstance(value, bool | str):
        return True
    if isinstance(value, int | float):
        return math.isfinite(value)
    return False


class Status(enum.Enum):
    """Solver outcome, backend-independent (the raw status is kept beside it)."""

    SUCCESS = "success"
    ACCEPTABLE = "acceptable"
    MAX_ITER = "max_iter"
    INFEASIBLE = "infeasible"
    ERROR = "error"

    @property
    def ok(self) -> bool:
        """True for ``SUCCESS`` and ``ACCEPTABLE``: the iterate is a usable plan."""
        return self in (Status.SUCCESS, Status.ACCEPTABLE)


class WarmStart(enum.Enum):
    """How much of an earlier iterate the solve starts from."""

    COLD = "cold"  #: primal guess only, default barrier start
    PRIMAL = "primal"  #: a good primal guess: start close to it
    PRIMAL_DUAL = "primal_dual"  #: primal and dual values of the same NLP


@dataclass
class SolveResult:
    """What a solve returns.

    ``x``, ``lam_x`` (nx,), ``lam_g`` (ng,) are the final primal and dual iterate in
    NLP (scaled) units; ``g`` the constraint values; ``iterations`` the solver's count;
    ``solve_time`` the wall time of the solve and ``build_time`` that of creating the
    backend (both s); ``stats`` the backend's raw statistics.
    """

    status: Status
    raw_status: str
    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    f: float
    g: np.ndarray
    iterations: int
    solve_time: float
    build_time: float
    solver: str = ""
    stats: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-friendly key figures."""
        return {
            "solver": self.solver,
            "status": self.status.value,
            "raw_status": self.raw_status,
            "iterations": self.iterations,
            "solve_time": self.solve_time,
            "build_time": self.build_time,
            "cost": self.f if math.isfinite(self.f) else None,
        }


class SolverData:
    """The workspace of one solver on one NLP: backend instances by option key.

    Not thread-safe: one solve at a time per data object.
    """

    def __init__(self, nlp):
        self.nlp = nlp
        self.instances: dict = {}

    def get(self, key, build):
        """The instance stored under ``key``, built by ``build()`` on first use; returns
        ``(instance, build_time)`` with ``build_time`` 0 on reuse. Builds hold
        :data:`BUILD_LOCK`."""
        if key in self.instances:
            return self.instances[key], 0.0
        with BUILD_LOCK:
            t0 = time.perf_counter()
            self.instances[key] = build()
            return self.instances[key], time.perf_counter() - t0


class Solver(Component):
    """Base class of NLP solvers. See the module docstring."""

    group = "solvers"

    class Config(Params):
        """Solver parameters: backend ``options`` checked against :attr:`safe_options`."""

        #: allow-list of ``options`` (name -> rule; see :func:`check_options`)
        safe_options: ClassVar[Mapping[str, Any]] = {}

        options: dict[str, Any] = Field(default_factory=dict)
        """Further backend options, passed through if the allow-list holds them."""

        def option_rules(self) -> Mapping[str, Any]:
            """The allow-list of ``options`` for this config (default
            :attr:`safe_options`; a subclass may depend on other fields)."""
            return self.safe_options

        @model_validator(mode="after")
        def _options_are_data(self):
            check_options(self.options, self.option_rules())
            return self

    def create_data(self, nlp) -> SolverData:
        """A fresh workspace of this solver for ``nlp``."""
        return SolverData(nlp)

    def failure_hint(self, result) -> str | None:
        """A sentence on how this solver itself may have caused the failed solve
        ``result`` (a :class:`SolveResult` whose status is not ok), appended to the
        diagnosis's hint; None (the default) when it has nothing to add."""
        return None

    def solve(
        self,
        nlp,
        *,
        x0,
        p,
        lam_x0=None,
        lam_g0=None,
        warm: WarmStart = WarmStart.COLD,
        progress=None,
        data: SolverData | None = None,
    ) -> SolveResult:
        """Solve ``nlp`` from ``x0`` with parameters ``p``.

        Parameters
        ----------
        nlp : NLP
        x0 : ndarray (nx,)
            Initial point (scaled units); clipped into the variable bounds
            (:meth:`~cimp.core.nlp.NLP.bounds` of ``p``).
        p : ndarray (np,)
        lam_x0, lam_g0 : ndarray, optional
            Dual values for a primal-dual warm start.
        warm : WarmStart
        progress : callable, optional
            ``progress(iteration, objective, infeasibility)`` called every iteration.
        data : SolverData, optional
            The workspace of earlier solves of ``nlp`` (from :meth:`create_data`).
        """
        ok, why = self.available()
        if not ok:
            from cimp.core.errors import PluginUnavailableError

            raise PluginUnavailableError(f"solver {type(self).__name__} is not available: {why}")
        lbx, ubx = nlp.bounds(p)  # parameterized bounds (e.g. the initial state) from p
        x0 = np.clip(np.asarray(x0, float), lbx, ubx)
        if not np.all(np.isfinite(x0)):
            bad = [nlp.locate_variable(i) for i in np.flatnonzero(~np.isfinite(x0))[:5]]
            raise ValueError(f"initial guess has non-finite entries: {', '.join(bad)}")
        if warm is WarmStart.PRIMAL_DUAL and (lam_x0 is None or lam_g0 is None):
            raise ValueError("a primal-dual warm start needs lam_x0 and lam_g0")
        if data is None:
            data = self.create_data(nlp)
        elif data.nlp is not nlp:
            raise ValueError("the solver data was made for another NLP")
        t0 = time.perf_counter()
        res = self._solve(data, x0, np.asarray(p, float), lam_x0, lam_g0, warm, progress)
        res.solve_time = time.perf_counter() - t0 - res.build_time
        return res

    @abstractmethod
    def _solve(self, data: SolverData, x0, p, lam_x0, lam_g0, warm, progress) -> SolveResult:
        """Backend solve of ``data.nlp``; ``build_time`` must be set to the time spent
        creating the backend (0 when ``data`` already held it)."""
