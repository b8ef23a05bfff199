"""Depth-averaged front profile H(X) (seed, Eqs. eq_gene_Fr to sol_anal_simpl).

Writes a CSV with columns X, H (Eq. adim, the seed's normalisation: tip at X = 0 without a
precursor tail, otherwise the inflection tangent through (0, 0)), plus xi and h in metres
when --h-inf is given. The closed form is used for the fractional law, quadrature otherwise.
Give either --froude, or --h-inf and --d (with --I0 and --phi) from which Fr follows.
"""
from __future__ import annotations

import json
import math

from continuum.commands._common import add_rheology_arguments, rheology_from_args, theta_from_args
from continuum.errors import ParameterError

NAME = "front"
HELP = "depth-averaged travelling-front profile H(X) to CSV/PNG"


def add_arguments(p):
    p.add_argument("--theta", type=float, required=True, help="slope angle (degrees)")
    add_rheology_arguments(p)
    p.add_argument("--alpha", type=float, default=1.25, help="shape factor alpha >= 1 (default 5/4)")
    p.add_argument("--froude", type=float, help="Froude number Fr >= 0 of the uniform flow")
    p.add_argument("--h-inf", type=float, help="upstream depth (m); with --d gives Fr")
    p.add_argument("--d", type=float, help="grain diameter (m)")
    p.add_argument("--phi", type=float, default=0.6, help="solid fraction (default 0.6)")
    p.add_argument("--n", type=int, default=400, help="number of samples (default 400)")
    p.add_argument("--csv", help="output CSV path")
    p.add_argument("--plot", help="output PNG path")


def run(args):
    from continuum.physics import bagnold
    from continuum.physics.front import FrontTheory

    use_depth = args.h_inf is not None or args.d is not None
    if args.froude is not None and use_depth:
        raise ParameterError("--froude", args.froude, "either --froude or --h-inf/--d, not both")
    if args.froude is None and not use_depth:
        raise ParameterError("--froude", "missing", "[0, inf), or give --h-inf and --d")
    if args.n < 10:
        raise ParameterError("n", args.n, "[10, inf)")
    rheo = rheology_from_args(args, I0_required=use_depth or args.rheology != "fractional")
    theta = theta_from_args(args, rheo)
    if use_depth:
        if args.h_inf is None or args.d is None:
            raise ParameterError("--h-inf" if args.h_inf is None else "--d", "missing",
                                 "(0, inf) m: --h-inf and --d go together")
        fr = bagnold.froude(args.h_inf, theta, args.d, rheo, args.phi)
    else:
        fr = args.froude
    front = FrontTheory(rheo, theta, args.alpha, fr)
    H_min = 0.01 if front.has_tail else 0.0
    X, H = front.profile(H_min, 0.99, args.n)
    cols = {"X": X, "H": H}
    if args.h_inf is not None:
        cols["xi"] = X * args.h_inf / front.slope_excess
        cols["h"] = H * args.h_inf
    info = {"theta_deg": args.theta, "rheology": rheo.law, "mu0": rheo.mu0, "delta_mu": rheo.delta_mu,
            "I0": rheo.I0, "alpha": args.alpha, "froude": fr, "I_theta": front.I_theta,
            "a": front.a, "precursor_tail": front.has_tail,
            "front_length_X_0.2_0.8": front.front_length()}
    if rheo.law != "linear":
        info["delta"] = front.delta
    if front.has_tail:
        info["normalisation"] = "inflection tangent through (0,0)"
        info["H_inflection"], _ = front.inflection
        info["X_inflection"] = float(front.X(info["H_inflection"]))
    else:
        info["normalisation"] = "tip H=0 at X=0"
        info["contact_angle_deg"] = math.degrees(front.contact_angle())
    print(json.dumps(info, indent=1))
    if args.csv:
        from continuum.io.tables import write_columns
        write_columns(args.csv, cols)
    if args.plot:
        from continuum.io.plots import plot_fronts
        plot_fronts(args.plot, [(X, H, f"alpha={args.alpha:g}, Fr={fr:.3g}")],
                    title=f"theta={args.theta:g} deg, {rheo.law}")
    return 0
