"""Calibrate mu(I) from h_stop(theta) data with the flow rule Fr = beta h / h_stop.

HSTOP.csv has columns theta (degrees) and either h_stop (m, needs --d) or h_stop_over_d, and
optionally sigma (standard error of h_stop, same unit). Each law is fitted (fractional,
exponential, linear); the fits, with standard errors, are printed and written as JSON.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np

from continuum.errors import InputFileError, ParameterError

NAME = "calibrate"
HELP = "fit the three mu(I) laws to h_stop(theta) data"


def add_arguments(p):
    p.add_argument("data", metavar="HSTOP.csv", help="CSV: theta (deg), h_stop (m) or h_stop_over_d [, sigma]")
    p.add_argument("--beta", type=float, required=True, help="flow-rule coefficient beta of Fr = beta h/h_stop")
    p.add_argument("--d", type=float, help="grain diameter (m), needed when h_stop is in metres")
    p.add_argument("--phi", type=float, default=0.6, help="solid fraction (default 0.6)")
    p.add_argument("--law", choices=["all", "fractional", "exponential", "linear"], default="all")
    p.add_argument("--json", default="calibration.json", help="output JSON (default calibration.json)")
    p.add_argument("--plot", help="output PNG: fitted h_stop(theta) and mu(I)")


def run(args):
    from continuum.io.tables import read_columns
    from continuum.physics.calibration import fit_hstop

    with open(args.data, encoding="utf-8") if os.path.isfile(args.data) else _missing(args.data) as f:
        header = next((ln for ln in f if ln.strip() and not ln.startswith("#")), "")
    in_d = "h_stop_over_d" in [c.strip() for c in header.split(",")]
    col = "h_stop_over_d" if in_d else "h_stop"
    data = read_columns(args.data, ["theta", col], optional=["sigma"])
    if in_d:
        d = 1.0  # h_stop/d depends on d only through this ratio
    else:
        if args.d is None:
            raise ParameterError("--d", "missing", "(0, inf) m, needed for a column h_stop in metres")
        d = args.d
    theta = np.radians(data["theta"])
    if np.any(~((data["theta"] > 0) & (data["theta"] < 90))):
        raise InputFileError(f"{args.data}: theta must be in (0, 90) degrees")
    laws = ["fractional", "exponential", "linear"] if args.law == "all" else [args.law]
    fits = {}
    for law in laws:
        fit = fit_hstop(theta, data[col], law, beta=args.beta, d=d, phi=args.phi,
                        sigma=data.get("sigma"))
        fits[law] = fit
    out = {"beta": args.beta, "d": args.d, "phi": args.phi, "data": args.data,
           "units": "h_stop/d" if in_d else "m", "fits": {k: v.as_dict() for k, v in fits.items()}}
    for law, fit in fits.items():
        p = fit.as_dict()
        s = ", ".join(f"{k} = {v:.4g} ± {p['stderr'][k]:.2g}" for k, v in p["params"].items())
        print(f"{law:12s} {s}  (rms log residual {fit.rms_log_residual:.3g})")
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w", encoding="utf-8") as f:
        json.dump(out, f, indent=1)
    if args.plot:
        from continuum.io.figures import plot_calibration
        plot_calibration(args.plot, theta, data[col] * (1.0 if in_d else 1.0 / d),
                         {k: v.rheology for k, v in fits.items()}, beta=args.beta, phi=args.phi)
    return 0


def _missing(path):
    raise InputFileError(f"{path}: no such file")
