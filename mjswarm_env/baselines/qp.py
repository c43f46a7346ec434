"""Small dense QP back-ends for SBC: min ||u - u_nom||^2 s.t. A u <= b, |u_k| <= a_max.

Every back-end is a function ``solve(u_nom[3], A[R, 3], b[R], a_max) -> u[3] | None``
(None: infeasible or solver failure; the caller falls back). The libraries are optional
(the ``baselines`` extra); they are imported when a back-end is made, with a clear error.

- ``daqp`` (default): dual active-set, MIT, no dependencies, native box bounds.
- ``quadprog``: Goldfarb-Idnani dual active set (GPL-2.0+).
- ``osqp``, ``clarabel``, ... : anything ``qpsolvers`` knows, through ``qpsolvers.solve_qp``.
"""
from __future__ import annotations

import importlib
from typing import Callable

import numpy as np

QPSolve = Callable[[np.ndarray, np.ndarray, np.ndarray, float], "np.ndarray | None"]
_EYE = np.eye(3)
_HINT = "install the optional extra: pip install 'mjswarm[baselines]' (or pip install {pkg})"


def _require(module: str, pkg: str | None = None):
    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(f"the SBC QP solver needs the package {pkg or module!r}; "
                          + _HINT.format(pkg=pkg or module)) from exc


def _daqp() -> QPSolve:
    daqp = _require("daqp")
    ctypes_inf = 1e30

    def solve(u_nom, a, b, a_max):
        upper = np.concatenate([np.full(3, a_max), b])
        lower = np.concatenate([np.full(3, -a_max), np.full(len(b), -ctypes_inf)])
        x, _, flag, _ = daqp.solve(_EYE, -u_nom, np.ascontiguousarray(a), upper, lower,
                                   np.zeros(3 + len(b), dtype=np.intc))
        return np.asarray(x) if flag == 1 else None
    return solve


def _quadprog() -> QPSolve:
    quadprog = _require("quadprog")
    box = np.vstack([np.eye(3), -np.eye(3)])

    def solve(u_nom, a, b, a_max):
        # quadprog: min 1/2 x'Gx - a'x  s.t.  C'x >= b
        c = -np.vstack([a, box]).T
        rhs = -np.concatenate([b, np.full(6, a_max)])
        try:
            return quadprog.solve_qp(_EYE, u_nom, np.ascontiguousarray(c), rhs)[0]
        except ValueError:          # "constraints are inconsistent, no solution"
            return None
    return solve


def _qpsolvers(name: str) -> QPSolve:
    qpsolvers = _require("qpsolvers")
    if name not in qpsolvers.available_solvers:
        raise ImportError(f"qpsolvers has no working back-end {name!r} here (available: "
                          f"{qpsolvers.available_solvers}); " + _HINT.format(pkg=name))

    def solve(u_nom, a, b, a_max):
        lim = np.full(3, a_max)
        try:
            x = qpsolvers.solve_qp(_EYE, -u_nom, a, b, lb=-lim, ub=lim, solver=name)
        except Exception:           # a back-end's own failure mode: treat as infeasible
            return None
        return None if x is None or not np.isfinite(x).all() else np.asarray(x)
    return solve


def make_solver(name: str) -> QPSolve:
    """The QP back-end called ``name`` (``daqp``, ``quadprog`` or a qpsolvers name)."""
    if name == "daqp":
        return _daqp()
    if name == "quadprog":
        return _quadprog()
    return _qpsolvers(name)
