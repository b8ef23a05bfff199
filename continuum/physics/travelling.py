r"""Travelling-front bookkeeping for the depth-resolved simulation (moving-layer issue).

Pure numpy/scipy: what the FEM front needs from the theory, and what its output is measured
with.

Front speed with a precursor film. Ahead of the front a film of depth h_f flows as a uniform
Bagnold layer (μ(I) has no h_stop: any layer on μ0 < tan θ < μ0 + Δμ flows), with mean speed
ū(h_f) = K h_f^{3/2}. In the frame moving at c the column flux q = h(ū - c) is uniform at the
steady state, so the upstream state (h∞, ū∞) and the film (h_f, ū_f) fix

    c = (h∞ ū∞ - h_f ū_f) / (h∞ - h_f) = K (h∞^{5/2} - h_f^{5/2}) / (h∞ - h_f)        (S)

(the shock condition); c → ū∞ = u0 as h_f → 0 (Eq. u_0, the seed's ū = u0), and
c/ū∞ = (1 - r^{5/2})/(1 - r) with r = h_f/h∞. Since ū∞ < c, in the front's frame the
upstream column moves backwards and the front swallows the film at the rate
h_f (c - ū_f) = h∞ (c - ū∞) per unit width.

Local depth-averaged quantities of a column of depth h with lab-frame velocity u(z):
q = ∫u dz, ū = q/h, α = h ∫u² dz / q² (Eq. alpha), Ī from Eq. defI, Fr = ū/sqrt(g h cos θ).

Comparison with the depth-averaged theory: align two profiles where H = 1/2 (or with the
seed's inflection tangent), then the RMS of H differences over 0.1 < H < 0.95 and the front
length ξ(H = 0.2) - ξ(H = 0.8), in units of h∞.

Variable shape factor. With α = α(H) the momentum flux derivative gains h dα/dξ, and Eq.
eq_gene_Fr becomes [Fr² (h∞/h) d(H(α - 1))/dH + 1] dh/dξ = tan θ - μ(Ī), i.e. (F) of
`continuum.physics.front` with a → Fr² d[H(α(H) - 1)]/dH.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate, optimize

from continuum.errors import ParameterError, require_positive
from continuum.physics import bagnold
from continuum.physics.front import FrontTheory


def front_speed_with_film(h_inf: float, h_film: float, theta: float, d: float, rheology,
                          phi: float = 0.6, g: float = bagnold.G) -> float:
    """Front speed c (m/s) from the flux balance (S) between the upstream flow and the film."""
    h_inf, h_film, u_inf, u_f = _flow_and_film(h_inf, h_film, theta, d, rheology, phi, g)
    return (h_inf * u_inf - h_film * u_f) / (h_inf - h_film)


def _flow_and_film(h_inf, h_film, theta, d, rheology, phi, g):
    """Validated depths and the Bagnold mean velocities of the flow and of the film."""
    h_inf = require_positive("h_inf", h_inf)
    h_film = require_positive("h_film", h_film)
    if not h_film < h_inf:
        raise ParameterError("h_film", h_film, f"(0, h_inf = {h_inf:.6g} m)", "the film must be thinner than the flow")
    return (h_inf, h_film, bagnold.mean_velocity(h_inf, theta, d, rheology, phi, g),
            bagnold.mean_velocity(h_film, theta, d, rheology, phi, g))


def front_speed_comoving_film(h_inf: float, h_film: float, theta: float, d: float, rheology,
                              phi: float = 0.6, g: float = bagnold.G) -> float:
    """Front speed c (m/s) when the film's bed moves with the front (slip at the contact line).

    In the front's frame the film then flows at its own Bagnold velocity u_f relative to a bed
    at rest, so its flux is +h_f u_f, and a uniform column flux h∞(ū∞ - c) = h_f u_f gives
    c = ū∞ - (h_f/h∞) u_f: within (h_f/h∞)^{5/2} of the seed's c = ū∞.
    """
    h_inf, h_film, u_inf, u_f = _flow_and_film(h_inf, h_film, theta, d, rheology, phi, g)
    return u_inf - h_film / h_inf * u_f


def relaxation_length(front: FrontTheory, tol: float = 1e-3) -> float:
    """Distance (in units of h∞) behind H = 1/2 over which 1 - H falls to tol (theory)."""
    if not 0.0 < tol < 0.5:
        raise ParameterError("tol", tol, "(0, 0.5)")
    return float(front.X(0.5) - front.X(1.0 - tol)) / front.slope_excess


def column_moments(z, u):
    """(q, ū, α) of one column: z from the bed (0) to the surface, u lab-frame velocity."""
    z = np.asarray(z, dtype=float)
    u = np.asarray(u, dtype=float)
    h = z[-1] - z[0]
    q = integrate.simpson(u, x=z)
    return float(q), float(q / h), float(h * integrate.simpson(u * u, x=z) / q**2)


#: `_crossing` follows the profile from its tip-most point at this depth or more towards the tip
BODY_LEVEL = 0.9


def _crossing(x, H, level):
    """x where H falls through `level` on the way from the body to the tip; linear interp.

    For a level below BODY_LEVEL the search starts at the tip-most point with H ≥ BODY_LEVEL
    and goes towards the tip, so that a raised toe at the contact point (the mean Fr 2 front's
    rises from 0.08 to 0.22 in its last 0.2 h∞, measured) is not taken for the front's H = 0.2
    point: searched from the tip it was, and the 0.2-0.8 length jumped by 1.2 h∞ between two
    runs whose profiles differ by 0.017 there. Otherwise (and for a profile that never reaches
    BODY_LEVEL) the crossing nearest the tip. Monotone fronts: the same point either way."""
    order = np.argsort(x)[::-1]
    xs, Hs = np.asarray(x, dtype=float)[order], np.asarray(H, dtype=float)[order]
    body = np.nonzero(Hs >= BODY_LEVEL)[0]
    if level < BODY_LEVEL and body.size and body[0] > 0:
        below = np.nonzero(Hs[:body[0]] < level)[0]      # tip-side of the body's tip-most point
        if below.size:
            i = below[-1] + 1                            # the first point below level from the body
            t = (level - Hs[i - 1]) / (Hs[i] - Hs[i - 1])
            return float(xs[i - 1] + t * (xs[i] - xs[i - 1]))
    above = np.nonzero(Hs >= level)[0]
    if above.size == 0 or above[0] == 0:
        raise ParameterError("profile", f"H never crosses {level} from below", "a front with H from < level to > level")
    i = above[0]
    t = (level - Hs[i - 1]) / (Hs[i] - Hs[i - 1])
    return float(xs[i - 1] + t * (xs[i] - xs[i - 1]))


def align_at_half(x, H):
    """x shifted so that H = 1/2 at x = 0 (the crossing nearest the tip)."""
    return np.asarray(x, dtype=float) - _crossing(x, H, 0.5)


def front_length(x, H, lo: float = 0.2, hi: float = 0.8) -> float:
    """x(H = lo) - x(H = hi) of a sampled front (same units as x)."""
    return _crossing(x, H, lo) - _crossing(x, H, hi)


def inflection_tangent_shift(x, H):
    """Shift making the tangent at the steepest point (inflection of H(x)) pass through (0, 0).

    For a sampled profile the inflection point is where |dH/dx| is largest (cubic-spline fit).
    """
    from scipy.interpolate import CubicSpline

    x = np.asarray(x, dtype=float)
    H = np.asarray(H, dtype=float)
    o = np.argsort(x)
    sp = CubicSpline(x[o], H[o])
    xf = np.linspace(x.min(), x.max(), 20001)
    s = sp(xf, 1)
    i = int(np.argmin(s))  # steepest descent towards the tip
    xi = optimize.minimize_scalar(lambda t: float(sp(t, 1)), bounds=(xf[max(i - 1, 0)], xf[min(i + 1, xf.size - 1)]),
                                  method="bounded", options={"xatol": 1e-12}).x
    slope, Hi = float(sp(xi, 1)), float(sp(xi))
    return -(xi - Hi / slope)  # the tangent meets H = 0 at xi - Hi/slope; move that to 0


def compare_with_theory(xi_over_h, H, theory: FrontTheory, h_lo: float = 0.1, h_hi: float = 0.95):
    """RMS of H_sim - H_theory over h_lo < H_sim < h_hi, both aligned at H = 1/2 (ξ/h∞ units).

    Returns dict with rms, front lengths (0.2-0.8) of both, in units of h∞.
    """
    x = align_at_half(xi_over_h, H)
    X_half = float(theory.X(0.5)) / theory.slope_excess
    sel = (np.asarray(H) > h_lo) & (np.asarray(H) < h_hi)
    Ht = theory.H_of_X((x[sel] + X_half) * theory.slope_excess)
    Xt, Htg = theory.profile(0.01 if theory.has_tail else 0.0, 0.99, 2000)
    return {"rms": float(np.sqrt(np.mean((np.asarray(H)[sel] - Ht) ** 2))),
            "front_length_sim": front_length(xi_over_h, H),
            "front_length_theory": front_length(Xt / theory.slope_excess, Htg)}


class VariableAlphaFront:
    """Depth-averaged front with a shape factor α(H) (e.g. measured in a simulation).

    dX/dH = (1 + Fr² [α(H) - 1 + H α'(H)] / H) (tan θ - μ0) / (tan θ - μ(I_θ H^{-3/2})),
    integrated by quadrature from H = 1/2; normalised at H = 1/2 (X(1/2) = 0), since the
    comparison with simulations aligns there.
    """

    def __init__(self, rheology, theta: float, froude: float, alpha, dalpha):
        self.base = FrontTheory(rheology, theta, 1.0, froude)
        self.alpha, self.dalpha = alpha, dalpha

    def dX_dH(self, H):
        H = np.asarray(H, dtype=float)
        fr2 = self.base.froude**2
        a_eff = fr2 * (self.alpha(H) - 1.0 + H * self.dalpha(H))
        g = self.base.dX_dH(H)  # α = 1 front: (tan θ - μ0)/(tan θ - μ)
        return (1.0 + a_eff / H) * g

    def X(self, H):
        H = np.atleast_1d(np.asarray(H, dtype=float))
        out = np.array([integrate.quad(lambda s: float(self.dX_dH(s)), 0.5, h, epsabs=1e-13, epsrel=1e-12,
                                       limit=400)[0] for h in H])
        return out

    def xi_over_h(self, H):
        return self.X(H) / self.base.slope_excess

    def xi_over_h_grid(self, H, n_gauss: int = 10):
        """ξ/h∞ at many depths at once: 10-point Gauss on each interval between consecutive
        depths (and 1/2), summed outward from H = 1/2; `X` (adaptive quadrature per depth) is
        the check (tests). Depths in (0, 1), any order."""
        H = np.asarray(H, dtype=float)
        if np.any(~((H > 0) & (H < 1))):
            raise ParameterError("H", float(H[~((H > 0) & (H < 1))][0]), "(0, 1)")
        nodes = np.unique(np.concatenate([H, [0.5]]))
        xg, wg = np.polynomial.legendre.leggauss(n_gauss)
        a, b = nodes[:-1, None], nodes[1:, None]
        pts = 0.5 * (a + b) + 0.5 * (b - a) * xg[None, :]
        seg = (0.5 * (b - a) * wg[None, :] * self.dX_dH(pts.ravel()).reshape(pts.shape)).sum(axis=1)
        X = np.concatenate([[0.0], np.cumsum(seg)])
        X -= X[np.searchsorted(nodes, 0.5)]
        return np.interp(H, nodes, X) / self.base.slope_excess


# ---------------------------------------------------------------- the film and the toe
def travelling_wave_bracket(h, q, c, alpha, theta):
    r"""B(h) = h cos θ + (α - 1) c² - α q²/h² (units h∞, sqrt(g h∞)).

    The depth-averaged travelling wave of speed c with uniform flux q = h(ū - c) in the
    front's frame obeys B(h) dh/dξ = h cos θ (tan θ - μ(Ī)), with ū = c + q/h (the lab-frame
    mean velocity): eliminate ū from the lab-frame mass and momentum balances (Eqs. of the seed's
    Saint-Venant model with α) with ∂_t = -c ∂_ξ. B = dM/dh with M the momentum invariant of
    `jump_invariant`; B < 0 where the flow relative to the front is supercritical. With q = 0
    (no film, the seed's front) B = h cos θ + (α - 1) c² > 0 and Eq. eq_gene_Fr is recovered.
    """
    h = np.asarray(h, dtype=float)
    return h * math.cos(theta) + (alpha - 1.0) * c * c - alpha * q * q / (h * h)


def critical_depth(q, c, alpha, theta) -> float:
    """The depth where `travelling_wave_bracket` vanishes (0 if q = 0): the unique positive
    root of cos θ h³ + (α - 1) c² h² - α q² = 0 (its left side increases with h for α ≥ 1)."""
    if alpha < 1.0:
        raise ParameterError("alpha", alpha, "[1, inf)")
    if q == 0.0:
        return 0.0
    f = lambda h: math.cos(theta) * h**3 + (alpha - 1.0) * c * c * h * h - alpha * q * q  # noqa: E731
    hi = 1.0
    while f(hi) < 0.0:
        hi *= 2.0
    return float(optimize.brentq(f, 0.0, hi, xtol=1e-15, rtol=1e-14))


def jump_invariant(h, q, c, alpha, theta):
    """M(h) = α q²/h + (α - 1) c² h + cos θ h²/2: the front-frame momentum flux (plus a
    constant) that a hydraulic jump standing in the front's frame conserves together with q
    (Rankine–Hugoniot for the Saint-Venant system with α; the friction source is bounded)."""
    h = np.asarray(h, dtype=float)
    return alpha * q * q / h + (alpha - 1.0) * c * c * h + 0.5 * math.cos(theta) * h * h


def conjugate_depth(h1, q, c, alpha, theta) -> float:
    """Depth h2 > h_c behind (upstream of) a jump standing in the front frame, fed by the supercritical depth
    h1 < h_c: M(h2) = M(h1) (`jump_invariant`). Raises if h1 is not supercritical."""
    hc = critical_depth(q, c, alpha, theta)
    if not (0.0 < h1 < hc):
        raise ParameterError("h1", h1, f"(0, h_c = {hc:.6g})", "the inflow to a jump must be supercritical")
    M1 = float(jump_invariant(h1, q, c, alpha, theta))
    g = lambda h: float(jump_invariant(h, q, c, alpha, theta)) - M1  # noqa: E731
    hi = 2.0 * hc
    while g(hi) < 0.0:
        hi *= 2.0
    return float(optimize.brentq(g, hc, hi, xtol=1e-15, rtol=1e-14))


def film_toe(h_film: float, theta: float, rheology, froude: float, alpha: float = 1.25,
             film_bed: str = "lab", d_over_h: float | None = None, phi: float = 0.6) -> dict:
    """Where the film meets the front, in the depth-averaged travelling wave (units h∞):
    flux q, speed c, critical depth h_c, the film's Froude number relative to the front,
    and, for a supercritical film, the conjugate depth of the jump and the friction balance
    tan θ - μ(Ī) at h_c (a smooth wave through h_c needs it to vanish there).

    ``film_bed = "lab"``: the film lies on the no-slip bed, ū_f = ū∞ h_f^{3/2}, q = h_f(ū_f - c);
    ``"front"``: its bed moves with the front, q = +h_f ū_f (relative to that bed).
    """
    h_f = require_positive("h_film", h_film)
    if not h_f < 1.0:
        raise ParameterError("h_film", h_f, "(0, 1) h_inf")
    u_inf = froude * math.sqrt(math.cos(theta))        # ū∞ / sqrt(g h∞)
    u_f = u_inf * h_f**1.5
    if film_bed == "lab":
        c = (u_inf - h_f * u_f) / (1.0 - h_f)
        q, u_rel = h_f * (u_f - c), u_f - c
    elif film_bed == "front":
        c = u_inf - h_f * u_f
        q, u_rel = h_f * u_f, u_f
    else:
        raise ParameterError("film_bed", film_bed, "lab or front")
    hc = critical_depth(q, c, alpha, theta)
    out = {"q": q, "c": c, "h_c": hc, "film_froude": abs(u_rel) / math.sqrt(h_f * math.cos(theta)),
           "supercritical": bool(travelling_wave_bracket(h_f, q, c, alpha, theta) < 0.0)}
    if out["supercritical"]:
        out["h_jump"] = conjugate_depth(h_f, q, c, alpha, theta)
        if d_over_h is not None:
            # Ī of the column at h_c moving at ū = c + q/h_c (Eq. defI with the Bagnold factor 5/2)
            U = c + q / hc
            I = 2.5 * U * d_over_h / (hc * math.sqrt(phi * hc * math.cos(theta)))
            out["friction_at_h_c"] = float(math.tan(theta) - rheology.mu(I))
    return out


class FilmFront:
    r"""The depth-averaged travelling wave of speed c over a film on the lab bed (units h∞,
    sqrt(g h∞)): the set-up of the depth-resolved simulation, in Saint-Venant form.

    B(h) dh/dξ = h cos θ (tan θ - μ(Ī)),  B = `travelling_wave_bracket`,  ū = c + q/h,
    Ī = (5/2) ū (d/h∞) / (h sqrt(φ h cos θ)) (Eq. defI with the Bagnold mean),
    q = h_f(ū_f - c), c from (S). Both ends are uniform flows (μ(Ī) = tan θ at h = 1 and at
    h = h_f); for q → 0 it is Eq. eq_gene_Fr (the seed's front). It exists as a smooth profile
    only if the film is subcritical relative to the front (B(h_f) > 0); otherwise the wave has a
    jump at the toe (`film_toe`) and this raises. ξ(h) by quadrature, ξ = 0 at h = 1/2.
    """

    def __init__(self, rheology, theta: float, froude: float, h_film: float, d_over_h: float,
                 alpha: float = 1.25, phi: float = 0.6, alpha_of_h=None, dalpha_of_h=None):
        if alpha < 1.0:
            raise ParameterError("alpha", alpha, "[1, inf)")
        # a variable shape factor α(h) (e.g. measured in a simulation): the momentum flux
        # (α h ū²)' gains α'(h) h ū² h', so B → B(h; α(h)) + α'(h) h ū² (case 4 of the issue)
        self.alpha_of_h, self.dalpha_of_h = alpha_of_h, dalpha_of_h
        if (alpha_of_h is None) != (dalpha_of_h is None):
            raise ParameterError("dalpha_of_h", dalpha_of_h, "given together with alpha_of_h")
        toe = film_toe(h_film, theta, rheology, froude, alpha, "lab", d_over_h, phi)
        if toe["supercritical"]:
            raise ParameterError("h_film", h_film, "a film subcritical relative to the front",
                                 f"its Froude number relative to the front is {toe['film_froude']:.3g}: "
                                 f"the depth-averaged wave has a jump at the toe (h_c = {toe['h_c']:.3g})")
        if not h_film < 0.5:
            raise ParameterError("h_film", h_film, "(0, 0.5) h_inf", "the profile is aligned at H = 1/2")
        self.rheo, self.theta, self.alpha, self.phi = rheology, theta, alpha, phi
        self.h_f, self.d_over_h = h_film, d_over_h
        self.q, self.c = toe["q"], toe["c"]
        self.froude = froude

    def mean_velocity(self, h):
        return self.c + self.q / np.asarray(h, dtype=float)

    def inertial_number(self, h):
        h = np.asarray(h, dtype=float)
        return 2.5 * self.mean_velocity(h) * self.d_over_h / (h * np.sqrt(self.phi * h * math.cos(self.theta)))

    def dxi_dh(self, h):
        h = np.asarray(h, dtype=float)
        ct = math.cos(self.theta)
        num = h * ct * (math.tan(self.theta) - self.rheo.mu(self.inertial_number(h)))
        if self.alpha_of_h is None:
            return travelling_wave_bracket(h, self.q, self.c, self.alpha, self.theta) / num
        U = self.mean_velocity(h)
        B = travelling_wave_bracket(h, self.q, self.c, self.alpha_of_h(h), self.theta) \
            + self.dalpha_of_h(h) * h * U * U
        return B / num

    def profile(self, n: int = 600, margin: float = 1e-6):
        """(ξ, h) with h from h_f (1 + margin) to 1 - margin, ξ increasing (h decreasing)."""
        s = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, n))
        lo, hi = self.h_f * (1.0 + margin), 1.0 - margin
        h = np.unique(np.concatenate([lo + (hi - lo) * s, [0.5]]))
        f = lambda x: float(self.dxi_dh(x))  # noqa: E731
        seg = np.array([integrate.quad(f, a, b, epsabs=1e-13, epsrel=1e-11, limit=200)[0]
                        for a, b in zip(h[:-1], h[1:])])
        xi = np.concatenate([[0.0], np.cumsum(seg)])
        xi -= xi[np.searchsorted(h, 0.5)]
        return xi[::-1], h[::-1]

    def h_of_xi(self, xi, n: int = 600):
        """h at ξ (ξ = 0 at h = 1/2); the end depths beyond the tabulated range."""
        X, Hh = self.profile(n)
        return np.interp(xi, X, Hh, left=Hh[0], right=Hh[-1])


def compare_with_profile(xi_sim, H_sim, xi_th, H_th, h_lo: float = 0.1, h_hi: float = 0.95,
                         levels=(0.2, 0.8)) -> dict:
    """`compare_with_theory` for a tabulated theory (ξ increasing, H decreasing), both aligned
    at H = 1/2: RMS of H differences over h_lo < H_sim < h_hi and the two front lengths
    ξ(levels[0]) - ξ(levels[1]) (over a thick film, levels above the film)."""
    x = align_at_half(xi_sim, H_sim)
    xt = align_at_half(xi_th, H_th)
    H_sim = np.asarray(H_sim)
    sel = (H_sim > h_lo) & (H_sim < h_hi)
    Ht = np.interp(x[sel], xt, H_th)
    # the seed's convention: both shifted so that the tangent at the inflection point passes
    # through (0, 0)
    xs_i = np.asarray(xi_sim, dtype=float) + inflection_tangent_shift(xi_sim, H_sim)
    xt_i = np.asarray(xi_th, dtype=float) + inflection_tangent_shift(xi_th, H_th)
    o = np.argsort(xt_i)
    Ht_i = np.interp(xs_i[sel], xt_i[o], np.asarray(H_th)[o])
    lo, hi = levels
    return {"rms": float(np.sqrt(np.mean((H_sim[sel] - Ht) ** 2))),
            "rms_inflection_tangent": float(np.sqrt(np.mean((H_sim[sel] - Ht_i) ** 2))),
            "levels": [float(lo), float(hi)],
            "front_length_sim": front_length(xi_sim, H_sim, lo, hi),
            "front_length_theory": front_length(xi_th, H_th, lo, hi)}


def front_rheometry(xi, h, alpha, q: float, c: float, theta: float, d_over_h: float, phi: float = 0.6):
    """Friction read off a steady travelling front over a film (units h∞, sqrt(g h∞)), the
    Discussion's front rheometry generalised to the film and to a local α:

    μ = tan θ - [(α h ū²)' - c² h' + cos θ h h'] / (h cos θ),  ū = c + q/h,
    Ī = (5/2) ū (d/h∞)/(h sqrt(φ h cos θ)),

    from the lab-frame Saint-Venant momentum balance with ∂_t = -c ∂_ξ (with α constant and
    q = 0 it is the seed's μ = tan θ - [(α - 1) Fr² h∞/h + 1] dh/dx). ``alpha``: a number or
    an array α(ξ) (then α' enters). Central differences on the (non-uniform) ξ grid.
    Returns (Ī, μ) at the interior points.
    """
    xi = np.asarray(xi, dtype=float)
    h = np.asarray(h, dtype=float)
    a = np.broadcast_to(np.asarray(alpha, dtype=float), h.shape)
    U = c + q / h
    M = a * h * U * U                         # the momentum flux α h ū² (lab frame)
    ct = math.cos(theta)
    dM = np.gradient(M, xi)
    dh = np.gradient(h, xi)
    mu = math.tan(theta) - (dM - c * c * dh + ct * h * dh) / (h * ct)
    I = 2.5 * U * d_over_h / (h * np.sqrt(phi * h * ct))
    return I[1:-1], mu[1:-1]


def alpha_of_h_from_columns(h, alpha, h_lo: float, h_hi: float = 0.999):
    """α(h) and α'(h) (monotone cubic interpolation, PCHIP) from the columns of a steady front
    with h_lo < h < h_hi, ordered by depth; outside, the end values (α' = 0)."""
    from scipy.interpolate import PchipInterpolator

    h = np.asarray(h, dtype=float)
    a = np.asarray(alpha, dtype=float)
    sel = (h > h_lo) & (h < h_hi) & np.isfinite(a)
    if sel.sum() < 4:
        raise ParameterError("h", f"{int(sel.sum())} columns in ({h_lo:.3g}, {h_hi:.3g})", "at least 4")
    o = np.argsort(h[sel])
    hs, as_ = h[sel][o], a[sel][o]
    keep = np.concatenate([[True], np.diff(hs) > 1e-12])
    p = PchipInterpolator(hs[keep], as_[keep], extrapolate=False)
    dp = p.derivative()
    lo, hi = hs[keep][0], hs[keep][-1]

    def alpha_of_h(x):
        x = np.asarray(x, dtype=float)
        return np.where(x < lo, as_[keep][0], np.where(x > hi, as_[keep][-1], p(np.clip(x, lo, hi))))

    def dalpha_of_h(x):
        x = np.asarray(x, dtype=float)
        return np.where((x < lo) | (x > hi), 0.0, dp(np.clip(x, lo, hi)))

    return alpha_of_h, dalpha_of_h
