"""Errors raised for bad input or failed solves.

`ParameterError` carries the parameter's name, its value and the valid range, so that the CLI
can print one line and exit with code 2 (no traceback). Only `continuum.cli` turns these into
exit codes.
"""
from __future__ import annotations


class ParameterError(ValueError):
    """A parameter outside its valid range: ``name = value: valid range is ...``."""

    def __init__(self, name: str, value, valid: str, why: str = ""):
        self.name, self.value, self.valid, self.why = name, value, valid, why
        val = f"{value:.6g}" if isinstance(value, float) else f"{value}"
        msg = f"{name} = {val}: valid range is {valid}"
        if why:
            msg += f" ({why})"
        super().__init__(msg)


class InputFileError(ValueError):
    """A malformed input file (CSV, case file): names the file and what is wrong."""


class SolveError(RuntimeError):
    """A nonlinear solve that did not converge; ``report`` holds iterations and residuals."""

    def __init__(self, message: str, report: dict | None = None):
        self.report = report or {}
        super().__init__(message)


def require_positive(name: str, value: float) -> float:
    """Return ``float(value)`` or raise if it is not a finite positive number."""
    v = float(value)
    if not (v > 0.0 and v < float("inf")):
        raise ParameterError(name, v, "(0, inf)")
    return v


def require_in(name: str, value: float, lo: float, hi: float, *, lo_open=True, hi_open=True,
               unit: str = "") -> float:
    """Return ``float(value)`` or raise if it is outside the interval (lo, hi)."""
    v = float(value)
    ok_lo = v > lo if lo_open else v >= lo
    ok_hi = v < hi if hi_open else v <= hi
    if not (ok_lo and ok_hi) or v != v:
        br = ("(" if lo_open else "[") + f"{lo:.6g}, {hi:.6g}" + (")" if hi_open else "]")
        raise ParameterError(name, v, br + unit)
    return v
