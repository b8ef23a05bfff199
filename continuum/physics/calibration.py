r"""Calibration of μ(I) from h_stop(θ) data and the flow rule (seed, Fig. rheology_hstop).

Pouliquen's flow rule Fr = β h / h_stop(θ), with the Bagnold Froude number of a uniform layer
Fr = (2/5) sqrt(φ) I_θ h / d (`continuum.physics.bagnold`, Eq. 2), gives
I_θ = 5 β d / (2 sqrt(φ) h_stop(θ)), and tan θ = μ(I_θ) then reads

    h_stop(θ) = 5 β d / (2 sqrt(φ) I(tan θ)),        I(μ) the inverse law:

    fractional   h_stop = L (μ0 + Δμ - tan θ) / (tan θ - μ0),     L = 5βd/(2 sqrt(φ) I0)
    exponential  h_stop = L ln(Δμ / (tan θ - μ0))            (for tan θ < μ0 + Δμ)
    linear       h_stop = L / (tan θ - μ0),                  L = 5βd I0 / (2 sqrt(φ))  [μ = μ0 + I/I0]

The fit is least squares in log h_stop (relative errors), or in h_stop weighted by 1/σ when
uncertainties are given. The parameters are mapped so that every data slope stays admissible
(μ0 = tan θ_min - e^{q0}, μ0 + Δμ = tan θ_max + e^{q1}, I0 = e^{q2}): the fit never leaves the
range where the model exists; standard errors come from the covariance by the delta method.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from continuum.errors import ParameterError, require_positive
from continuum.physics.bagnold import check_phi
from continuum.physics.rheology import LAWS, Rheology, make_rheology


def h_stop(theta, rheology: Rheology, *, beta: float, d: float, phi: float = 0.6):
    """h_stop(θ) (m) predicted by a law and the flow rule; θ in radians (array)."""
    beta, d = require_positive("beta", beta), require_positive("d", d)
    phi = check_phi(phi)
    t = np.tan(np.asarray(theta, dtype=float))
    return 5.0 * beta * d / (2.0 * math.sqrt(phi) * rheology.inverse(t))


@dataclass(frozen=True)
class Fit:
    law: str
    rheology: Rheology
    stderr: dict          # parameter -> standard error
    rms_log_residual: float
    n_points: int

    def as_dict(self) -> dict:
        r = self.rheology
        params = {"mu0": r.mu0, "I0": r.I0}
        if self.law != "linear":
            params["delta_mu"] = r.delta_mu
        return {"law": self.law, "params": params, "stderr": self.stderr,
                "rms_log_residual": self.rms_log_residual, "n_points": self.n_points}


def _unpack(law, q, tmin, tmax):
    mu0 = tmin - math.exp(q[0])
    if law == "linear":
        return mu0, 0.0, math.exp(q[1])
    return mu0, tmax + math.exp(q[1]) - mu0, math.exp(q[2])


def fit_hstop(theta, hstop, law: str, *, beta: float, d: float, phi: float = 0.6,
              sigma=None) -> Fit:
    """Fit one law to h_stop(θ) data (θ radians, h_stop metres, optional σ metres)."""
    if law not in LAWS:
        raise ParameterError("law", law, ", ".join(LAWS))
    theta = np.asarray(theta, dtype=float)
    hstop = np.asarray(hstop, dtype=float)
    nparam = 2 if law == "linear" else 3
    if theta.size < nparam + 1:
        raise ParameterError("number of data points", int(theta.size), f">= {nparam + 1} for the {law} law")
    if np.any(~((theta > 0) & (theta < math.pi / 2))):
        raise ParameterError("theta", float(np.degrees(theta).max()), "(0°, 90°)")
    if np.any(~(hstop > 0)):
        raise ParameterError("h_stop", float(hstop.min()), "(0, inf) m")
    beta, d = require_positive("beta", beta), require_positive("d", d)
    phi = check_phi(phi)
    t = np.tan(theta)
    tmin, tmax = float(t.min()), float(t.max())
    span = tmax - tmin if tmax > tmin else 0.05

    def model(q):
        mu0, dmu, I0 = _unpack(law, q, tmin, tmax)
        return h_stop(theta, Rheology(law, mu0, dmu, I0), beta=beta, d=d, phi=phi)

    if sigma is None:
        resid = lambda q: np.log(model(q)) - np.log(hstop)
    else:
        sigma = np.asarray(sigma, dtype=float)
        if np.any(~(sigma > 0)):
            raise ParameterError("sigma", float(sigma.min()), "(0, inf) m")
        resid = lambda q: (model(q) - hstop) / sigma

    best = None
    # a few starts: the log-barrier parameters make the problem smooth but not convex
    for e0 in (0.1, 0.3, 1.0):
        for e1 in (0.3, 1.0, 3.0):
            qs = [math.log(e0 * span)] + ([] if law == "linear" else [math.log(e1 * span)]) + [0.0]
            # the amplitude is ∝ 1/I0 (∝ I0 for the linear law): start from its LSQ value
            scale = math.exp(np.mean(np.log(hstop) - np.log(model(qs))))
            qs[-1] = math.log(scale) if law == "linear" else -math.log(scale)
            try:
                sol = optimize.least_squares(resid, qs, method="lm", xtol=1e-15, ftol=1e-15,
                                             gtol=1e-15, max_nfev=20000)
            except (ValueError, FloatingPointError):
                continue
            if np.all(np.isfinite(sol.fun)) and (best is None or sol.cost < best.cost):
                best = sol
    if best is None:
        raise ParameterError("h_stop data", "not fitted", f"data the {law} law can represent")
    q = best.x
    mu0, dmu, I0 = _unpack(law, q, tmin, tmax)
    # covariance in q, then the delta method to (mu0, delta_mu, I0)
    J = best.jac
    dof = max(theta.size - nparam, 1)
    s2 = 1.0 if sigma is not None else 2.0 * best.cost / dof
    cov_q = np.linalg.pinv(J.T @ J) * s2
    if law == "linear":
        T = np.array([[-math.exp(q[0]), 0.0], [0.0, I0]])
        names = ("mu0", "I0")
    else:
        T = np.array([[-math.exp(q[0]), 0.0, 0.0],
                      [math.exp(q[0]), math.exp(q[1]), 0.0],
                      [0.0, 0.0, I0]])
        names = ("mu0", "delta_mu", "I0")
    cov = T @ cov_q @ T.T
    stderr = {n: float(math.sqrt(max(cov[i, i], 0.0))) for i, n in enumerate(names)}
    rheo = make_rheology(law, mu0, dmu, I0)
    rms = float(np.sqrt(np.mean((np.log(model(q)) - np.log(hstop)) ** 2)))
    return Fit(law, rheo, stderr, rms, int(theta.size))
