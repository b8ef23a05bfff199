"""Argument helpers shared by the subcommands: the rheology flags and their validation."""
from __future__ import annotations

import math

from continuum.errors import ParameterError
from continuum.physics.rheology import LAWS, make_rheology


def add_rheology_arguments(p, *, I0_default=None):
    g = p.add_argument_group("rheology (defaults: the seed's fractional fit)")
    g.add_argument("--rheology", choices=LAWS, default="fractional", help="friction law (default fractional)")
    g.add_argument("--mu0", type=float, default=0.41, help="static friction mu0 (default 0.41)")
    g.add_argument("--dmu", type=float, default=0.35, help="delta_mu (default 0.35; unused by the linear law)")
    g.add_argument("--I0", type=float, default=I0_default,
                   help="I0 of the law" + (f" (default {I0_default})" if I0_default else ""))


def rheology_from_args(args, *, I0_required: bool):
    I0 = args.I0
    if I0 is None:
        if I0_required:
            raise ParameterError("I0", "missing", "(0, inf)", f"--I0 is required here for the {args.rheology} law")
        I0 = 0.38  # the fractional front at given Fr does not depend on I0 (Eq. I_I0)
    return make_rheology(args.rheology, args.mu0, args.dmu, I0)


def theta_from_args(args, rheology):
    """θ in radians from --theta (degrees), validated against the law."""
    if not (0.0 < args.theta < 90.0):
        raise ParameterError("theta", args.theta, "(0°, 90°)")
    return rheology.check_theta(math.radians(args.theta))
