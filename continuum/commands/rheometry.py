"""Front-profile rheometry: mu(I) points from a measured steady front (seed, Discussion).

PROFILE.csv has columns xi (m, growing downslope) and h (m), and optionally alpha (local shape
factor, used with --alpha local). Each sample gives mu = tan(theta) - [(alpha - 1) Fr^2
h_inf/h + 1] dh/dxi with I = (5/2) u0 d / (h sqrt(phi g h cos theta)) (Eq. defI), written as
CSV columns xi, h, I, mu.
"""
from __future__ import annotations

import math

from continuum.errors import InputFileError, ParameterError

NAME = "rheometry"
HELP = "mu(I) points from a front profile h(xi)"


def add_arguments(p):
    p.add_argument("profile", metavar="PROFILE.csv", help="CSV with columns xi, h (m) [, alpha]")
    p.add_argument("--theta", type=float, required=True, help="slope angle (degrees)")
    p.add_argument("--h-inf", type=float, required=True, help="upstream depth (m)")
    p.add_argument("--u0", type=float, required=True, help="front speed (m/s)")
    p.add_argument("--d", type=float, required=True, help="grain diameter (m)")
    p.add_argument("--phi", type=float, default=0.6, help="solid fraction (default 0.6)")
    p.add_argument("--alpha", default="1.25", help="shape factor: a number >= 1, or 'local' (column alpha)")
    p.add_argument("--out", default="mu_I.csv", help="output CSV (default mu_I.csv)")


def run(args):
    from continuum.io.tables import read_columns, write_columns
    from continuum.physics.rheometry import front_rheometry

    local = args.alpha == "local"
    data = read_columns(args.profile, ["xi", "h"] + (["alpha"] if local else []))
    if local:
        alpha = data["alpha"]
    else:
        try:
            alpha = float(args.alpha)
        except ValueError:
            raise ParameterError("alpha", args.alpha, "[1, inf) or 'local'") from None
    if not (0.0 < args.theta < 90.0):
        raise ParameterError("theta", args.theta, "(0°, 90°)")
    try:
        I, mu = front_rheometry(data["xi"], data["h"], theta=math.radians(args.theta),
                                h_inf=args.h_inf, u0=args.u0, d=args.d, phi=args.phi, alpha=alpha)
    except ParameterError as e:
        if e.name in ("xi", "h", "profile length"):
            raise InputFileError(f"{args.profile}: {e}") from None
        raise
    write_columns(args.out, {"xi": data["xi"], "h": data["h"], "I": I, "mu": mu})
    print(f"{args.out}: {I.size} points, I in [{I.min():.4g}, {I.max():.4g}], "
          f"mu in [{mu.min():.4g}, {mu.max():.4g}]")
    return 0
