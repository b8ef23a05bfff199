r"""The smoothed two-phase model's pure pieces: the Heaviside, its integral, the flat layer.

The level-set front (`continuum.fem.twophase`) weights density and μ(I) viscosity by a smoothed
Heaviside H(φ) of half-width w (φ the signed distance, > 0 in the grains):

    H(φ) = 0 (φ < -w),  (1 + φ/w + sin(πφ/w)/π)/2 (|φ| ≤ w),  1 (φ > w);               (H)

H(φ) + H(-φ) = 1, so a flat interface keeps its depth: ∫ H(1 - z) dz = 1 over any interval
containing the band. G(s) = ∫_{-w}^{s} H is the grain depth above a level s below the interface.

A flat layer (interface z = 1, air of density ratio r and viscosity η_a above, bed at rest,
traction-free top) is streamwise invariant; with p measured from the air's hydrostatic state

    p(z) = (1 - r) cos θ G(1 - z),   τ(z) = (1 - r) sin θ G(1 - z),
    τ = ((1 - H) η_a + H μ(I) p₊ / |γ̇|_ε) γ̇,   I = (d/h) |γ̇|_ε / sqrt(φ p₊),                   (L)

with the solver's regularisations |γ̇|_ε = sqrt(γ̇² + ε²), p₊ = (p + sqrt(p² + δ²))/2. (L) is
solved for γ̇(z) ≥ 0 pointwise (the left side increases with γ̇) and u = ∫_0^z γ̇ by Gauss
quadrature: the exact solution of the smoothed model, against which the FEM layer is checked.
For w, r, η_a, ε, δ → 0 it is the Bagnold profile (`continuum.physics.bagnold`).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from continuum.errors import ParameterError


def heaviside(phi, w: float):
    """(H) on numpy arrays."""
    phi = np.asarray(phi, dtype=float)
    s = 0.5 * (1.0 + phi / w + np.sin(np.pi * phi / w) / np.pi)
    return np.where(phi < -w, 0.0, np.where(phi > w, 1.0, s))


def cls_profile(phi, eps: float):
    """The conservative level set's equilibrium profile ψ = 1/(1 + exp(-φ/ε)) of a flat interface
    (φ the signed distance, > 0 in the grains): the steady state of the compression step
    ∂ψ/∂τ + ∇·(ψ(1 - ψ) n) = ∇·(ε (∇ψ·n) n) (Olsson, Kreiss & Zahedi 2007). ψ(φ) + ψ(-φ) = 1,
    so a flat interface keeps its depth, as with (H)."""
    return 0.5 * (1.0 + np.tanh(0.5 * np.asarray(phi, dtype=float) / eps))


def heaviside_integral(s, w: float):
    """G(s) = ∫_{-w}^{s} H(φ) dφ."""
    s = np.asarray(s, dtype=float)
    mid = 0.5 * ((s + w) + (s * s - w * w) / (2.0 * w) - (w / math.pi**2) * (np.cos(math.pi * s / w) + 1.0))
    return np.where(s < -w, 0.0, np.where(s > w, s, mid))


def cls_integral(s, eps: float):
    """G(s) = ∫_{-∞}^{s} ψ(φ) dφ of `cls_profile`: ε log(1 + e^{s/ε}), → s for s ≫ ε."""
    return eps * np.logaddexp(0.0, np.asarray(s, dtype=float) / eps)


#: the interface's shapes of the flat layer (L): H(φ) and G for the level set's (H) of half-width
#: w, or the conservative interface's ψ = `cls_profile` of width ε = w (its band: ±12 ε)
LAYER_SHAPES = {"heaviside": (heaviside, heaviside_integral, 1.0),
                "cls": (cls_profile, cls_integral, 12.0)}


def layer_shear_rate(z, theta: float, rheology, d_over_h: float, phi: float, w: float, r: float,
                     eta_a: float, eps: float, delta_p: float, shape: str = "heaviside"):
    """γ̇(z) of the smoothed flat layer (L), nondimensional (units sqrt(g/h)); ``shape``: the
    interface's profile (`LAYER_SHAPES`; "cls": ψ of the conservative interface, width w)."""
    z = np.atleast_1d(np.asarray(z, dtype=float))
    out = np.zeros(z.shape)
    prof, integral, _ = LAYER_SHAPES[shape]
    G = integral(1.0 - z, w)
    Hz = prof(1.0 - z, w)
    for i, (g, hz) in enumerate(zip(G, Hz)):
        tau = (1.0 - r) * math.sin(theta) * g
        if tau <= 0.0:
            continue
        p = (1.0 - r) * math.cos(theta) * g
        pp = 0.5 * (p + math.sqrt(p * p + delta_p * delta_p))

        def f(gd):
            ge = math.sqrt(gd * gd + eps * eps)
            I = d_over_h * ge / math.sqrt(phi * pp)
            return ((1.0 - hz) * eta_a + hz * float(rheology.mu(I)) * pp / ge) * gd - tau

        hi = 1.0
        while f(hi) < 0.0:
            hi *= 2.0
        out[i] = optimize.brentq(f, 0.0, hi, xtol=1e-15, rtol=1e-14)
    return out


def layer_velocity(z, theta: float, rheology, d_over_h: float, phi: float, w: float, r: float,
                   eta_a: float, eps: float, delta_p: float, n_gauss: int = 8, n_sub: int = 64,
                   shape: str = "heaviside"):
    """u(z) = ∫_0^z γ̇ of (L): composite Gauss quadrature with breakpoints at 1 ± the band's
    half-width (w for the level set's H, 12 w for the conservative interface's ψ)."""
    z = np.atleast_1d(np.asarray(z, dtype=float))
    xg, wg = np.polynomial.legendre.leggauss(n_gauss)
    band = LAYER_SHAPES[shape][2] * w
    brk = np.unique(np.clip([0.0, 1.0 - band, 1.0, 1.0 + band, max(z.max(), 1.0 + band)], 0.0, None))
    edges = np.unique(np.concatenate([np.linspace(a, b, n_sub + 1) for a, b in zip(brk[:-1], brk[1:])]))
    a, b = edges[:-1, None], edges[1:, None]
    zq = (0.5 * (a + b) + 0.5 * (b - a) * xg).ravel()
    wq = (0.5 * (b - a) * wg).ravel()
    gq = layer_shear_rate(zq, theta, rheology, d_over_h, phi, w, r, eta_a, eps, delta_p, shape)
    # cumulative integral at the edges, then the partial last interval for each z
    cell = (gq * wq).reshape(-1, n_gauss).sum(axis=1)
    cum = np.concatenate([[0.0], np.cumsum(cell)])
    out = np.empty(z.shape)
    for i, zi in enumerate(z):
        k = int(np.searchsorted(edges, zi, side="right") - 1)
        k = min(max(k, 0), len(edges) - 2)
        lo = edges[k]
        if zi > lo:
            zz = 0.5 * (lo + zi) + 0.5 * (zi - lo) * xg
            out[i] = cum[k] + 0.5 * (zi - lo) * np.dot(wg, layer_shear_rate(
                zz, theta, rheology, d_over_h, phi, w, r, eta_a, eps, delta_p, shape))
        else:
            out[i] = cum[k]
    return out


def layer_grain_flux(theta: float, rheology, d_over_h: float, phi: float, w: float, r: float,
                     eta_a: float, eps: float, delta_p: float, shape: str = "heaviside",
                     n_gauss: int = 12) -> float:
    """q = ∫ H(1 - z) u(z) dz of the smoothed flat layer (L): the grain flux its uniform flow
    carries per unit width (units h∞ sqrt(g h∞)), by Gauss quadrature on u = `layer_velocity`
    over [0, 1 + band] (H = 0 above). Against Bagnold's ū (the inflow's, and c) it says by how
    much the smoothed model's uniform flow differs from the one the front is fed with."""
    prof = LAYER_SHAPES[shape][0]
    band = LAYER_SHAPES[shape][2] * w
    edges = np.unique(np.concatenate([np.linspace(0.0, max(1.0 - band, 0.0), 65),
                                      np.linspace(max(1.0 - band, 0.0), 1.0 + band, 129)]))
    xg, wg = np.polynomial.legendre.leggauss(n_gauss)
    a, b = edges[:-1, None], edges[1:, None]
    zq = (0.5 * (a + b) + 0.5 * (b - a) * xg).ravel()
    wq = (0.5 * (b - a) * wg).ravel()
    u = layer_velocity(zq, theta, rheology, d_over_h, phi, w, r, eta_a, eps, delta_p, shape=shape)
    return float(np.sum(wq * prof(1.0 - zq, w) * u))


# ---------------------------------------------------------------- level-set geometry
def graded_nodes(x0: float, x_fine: float, x1: float, dx: float, dx_max: float,
                 growth: float = 1.08) -> np.ndarray:
    """Nodes from x0 to x1: uniform dx on [x_fine, x1], growing by ``growth`` towards x0. Where
    the uniform part reaches x0 (x_fine within dx of x0, or beyond it) it ends at x0, its first
    cell between 0.5 and 1.5 dx wide (before, x0 was added to the uniform nodes: a cell of zero
    width, or nodes beyond x0, and NaN in every form: found with x_fine = x0)."""
    n = max(int(math.ceil((x1 - x_fine) / dx)), 1)
    fine = x1 - dx * np.arange(n + 1)[::-1]
    fine = fine[fine > x0 + 0.5 * dx]
    out, step, x = [], dx, fine[0]
    while x - step > x0 + 0.5 * min(step * growth, dx_max):
        step = min(step * growth, dx_max)
        x -= step
        out.append(x)
    return np.concatenate([[x0], out[::-1], fine])


def graded_rows(z0: float, z1: float, dz0: float, dz: float, growth: float) -> np.ndarray:
    """Nodes from z0 to z1: m rows dz0 g, ..., dz0 g^m with 1 < g <= growth and
    dz/growth <= dz0 g^m <= dz (each row at most ``growth`` times the one below, up to dz), then
    uniform rows of exactly dz to z1 (z1 - z0 a multiple of dz, as the layer's rows are: the upper
    rows stay the uniform mesh's), for the smallest such m."""
    from scipy.optimize import brentq
    n_up = int(round((z1 - z0) / dz))
    for m in range(1, 200):
        for j in range(n_up - 1, 0, -1):        # the graded part ends at z1 - j dz
            span = z1 - j * dz - z0
            def total(g):
                return dz0 * sum(g ** k for k in range(1, m + 1)) - span
            if total(1.0) >= -1e-12:
                continue                        # needs a larger span (a smaller j)
            if total(growth) < 0.0:
                break                           # the span is too large for m rows
            g = brentq(total, 1.0, growth, xtol=1e-15)
            if dz / growth <= dz0 * g ** m * (1.0 + 1e-12) and dz0 * g ** m <= dz * (1.0 + 1e-12):
                graded = z0 + np.concatenate([[0.0], np.cumsum(dz0 * g ** np.arange(1, m + 1))])
                graded[-1] = z1 - j * dz
                return np.concatenate([graded, z1 - dz * np.arange(j - 1, -1, -1)])
    raise ValueError(f"no grading from {dz0} to {dz} at <= {growth} in [{z0}, {z1}]")


def top_rows(z0: float, z1: float, dz: float, growth: float) -> np.ndarray:
    """Nodes from z0 to z1 (> z0 + dz) in m rows dz g, dz g², ..., dz g^m with 1 < g <= growth,
    for the smallest m that reaches z1 at ``growth`` (a light-fluid layer coarsened upward from
    the uniform rows of size dz below z0); rows of (z1 - z0)/m if even g = 1 overshoots."""
    from scipy.optimize import brentq
    span = z1 - z0
    if not (span > dz > 0.0 and 1.0 < growth):
        raise ValueError(f"top rows from {z0} to {z1} at dz {dz}, growth {growth}: need z1 - z0 > dz > 0, growth > 1")
    m = 1
    while dz * sum(growth ** k for k in range(1, m + 1)) < span:
        m += 1
    if m * dz >= span:
        return np.linspace(z0, z1, m + 1)
    g = brentq(lambda g: dz * sum(g ** k for k in range(1, m + 1)) - span, 1.0, growth, xtol=1e-15)
    nodes = z0 + np.concatenate([[0.0], np.cumsum(dz * g ** np.arange(1, m + 1))])
    nodes[-1] = z1
    return nodes


def refine_window(x: np.ndarray, a: float, b: float, dx_w: float, growth: float = 1.08) -> np.ndarray:
    """The nodes ``x`` with the window [a, b] at the spacing ``dx_w``, graded into x's own spacing.

    The spacing is s(y) = min(s_x(y), dx_w + (growth - 1) dist(y, [a, b])) (a geometric grading
    at the rate ``growth`` per cell on each side), s_x the spacing of ``x``; the nodes are
    equidistributed in ∫ dy / s between the nodes of x that bound the graded zone, and x's nodes
    outside it are kept. The window's spacing is dx_w to within a factor 1 + 1/N (N the zone's
    cells).
    """
    x = np.asarray(x, dtype=float)
    if not (x[0] < a < b < x[-1] and 0.0 < dx_w and growth > 1.0):
        raise ValueError(f"window [{a}, {b}] with dx {dx_w} must lie in ({x[0]}, {x[-1]}), dx > 0")
    mid, size = 0.5 * (x[1:] + x[:-1]), np.diff(x)
    s0 = size[(x[1:] > a) & (x[:-1] < b)].max()
    reach = max(s0 - dx_w, 0.0) / (growth - 1.0)
    lo = x[x <= a - reach][-1] if np.any(x <= a - reach) else x[0]
    hi = x[x >= b + reach][0] if np.any(x >= b + reach) else x[-1]
    y = np.linspace(lo, hi, 200001)
    s = np.minimum(np.interp(y, mid, size), dx_w + (growth - 1.0) * np.maximum(np.maximum(a - y, y - b), 0.0))
    F = np.concatenate([[0.0], np.cumsum(0.5 * (1.0 / s[1:] + 1.0 / s[:-1]) * np.diff(y))])
    n = max(int(math.ceil(F[-1] - 1e-9)), 1)
    inner = np.interp(np.linspace(0.0, F[-1], n + 1), F, y)
    inner[0], inner[-1] = lo, hi
    return np.concatenate([x[x < lo], inner, x[x > hi]])


def detached_patches(psi_grid: np.ndarray) -> np.ndarray:
    """On a nodal grid ψ[i, j] (i along ξ from the inflow, j up from the bed): the nodes of the
    patches of ψ ≥ 1/2 (8-connected, so that a filament one node wide along a diagonal is one
    patch) that touch neither the inflow column i = 0 nor the bed j = 0: grains detached from the
    body, in the light fluid. A boolean array of ψ's shape."""
    from scipy import ndimage
    lab, n = ndimage.label(psi_grid >= 0.5, structure=np.ones((3, 3), dtype=int))
    attached = np.union1d(lab[0, :], lab[:, 0])
    return (lab > 0) & ~np.isin(lab, attached)


def mist_return_shifts(M_col, G_col, x, reach: float) -> np.ndarray:
    """The mist's return, column by column: the mist M_i taken from column i (at x_i, sorted)
    goes to the band's columns within ``reach`` of it in proportion to their band weight G_k
    (∫4ψ(1 - ψ) over the column), so that each column's ψ gains δ_k 4ψ(1 - ψ) with
    δ_k = Σ_{i: |x_k - x_i| ≤ reach} M_i / S_i, S_i = Σ_{|x_k - x_i| ≤ reach} G_k; where S_i = 0
    (no band within reach) M_i goes to the whole band. Σ δ_k G_k = Σ M_i exactly: the
    grains shed at the nose are put back on the nose."""
    M, G, x = (np.asarray(v, dtype=float) for v in (M_col, G_col, x))
    lo = np.searchsorted(x, x - reach, side="left")
    hi = np.searchsorted(x, x + reach, side="right")          # window [lo, hi)
    cG = np.concatenate([[0.0], np.cumsum(G)])
    S = cG[hi] - cG[lo]
    local = (M != 0) & (S > 0)    # (M < 0 too: ψ's undershoots in the light fluid are mist)
    c = np.where(local, M / np.where(S > 0, S, 1.0), 0.0)
    d = np.zeros(len(x) + 1)
    np.add.at(d, lo, c)
    np.add.at(d, hi, -c)
    cover = np.zeros(len(x) + 1, dtype=int)      # the windows over each column (exact zeros
    np.add.at(cover, lo[local], 1)               # outside them, not the cumsum's round-off)
    np.add.at(cover, hi[local], -1)
    delta = np.where(np.cumsum(cover)[:-1] > 0, np.cumsum(d)[:-1], 0.0)
    rest = M[(M != 0) & ~local].sum()
    if rest != 0:
        delta = delta + rest / G.sum()
    return delta


def zero_contour(xy: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Segments (M, 2, 2) of the zero contour of the bilinear fields of quadrilateral cells.

    ``xy`` (N, 4, 2) and ``f`` (N, 4): vertex coordinates and values in basix order
    (v0 (0,0), v1 (1,0), v2 (0,1), v3 (1,1)). Crossings are linear along the edges; a saddle
    cell (four crossings) is split by the sign of its centre value. Each segment a → b has the
    region f > 0 on its right, so that (-(b - a)_y, (b - a)_x) / |b - a| is the normal out of
    f > 0 (out of the grains, for φ or ψ - 1/2). The order in which the edges are met does not
    give that: it left 6 of a circle's 44 segments the other way round, and a sum of signed u·n
    over segments mixed the two orientations (found by the frozen-flow check,
    `continuum.fem.frozen_flow`).
    """
    edges = ((0, 1), (1, 3), (3, 2), (2, 0))      # around the cell
    segs = []
    for k in range(len(f)):
        v = f[k]
        pts, pos = [], []
        for a, b in edges:
            fa, fb = v[a], v[b]
            if (fa < 0.0) != (fb < 0.0):
                t = fa / (fa - fb)
                pts.append(xy[k, a] + t * (xy[k, b] - xy[k, a]))
                pos.append(xy[k, b] if fa < 0.0 else xy[k, a])   # the edge's f >= 0 end
        if len(pts) == 2:
            pairs = [(0, 1)]
        elif len(pts) == 4:
            centre = v.mean()
            pairs = [(0, 1), (2, 3)] if (centre < 0.0) == (v[0] < 0.0) else [(3, 0), (1, 2)]
        else:
            continue
        for i, j in pairs:
            p, q = pts[i], pts[j]
            # a convex cell cut by the segment's line: each vertex lies on its own part's side
            d, w = q - p, pos[i] - p
            if d[0] * w[1] - d[1] * w[0] > 0.0:      # the f >= 0 vertex on the left: reverse
                p, q = q, p
            segs.append([p, q])
    return np.asarray(segs, dtype=float).reshape(-1, 2, 2)


def distance_to_segments(p: np.ndarray, segs: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """Euclidean distance of points (N, 2) to the union of segments (M, 2, 2)."""
    out = np.full(len(p), np.inf)
    if len(segs) == 0:
        return out
    a, b = segs[:, 0], segs[:, 1]
    ab = b - a
    L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    for s in range(0, len(p), chunk):
        q = p[s:s + chunk, None, :]
        t = np.clip(np.einsum("nmj,mj->nm", q - a[None], ab) / L2[None], 0.0, 1.0)
        d = q - (a[None] + t[..., None] * ab[None])
        out[s:s + chunk] = np.sqrt(np.einsum("nmj,nmj->nm", d, d).min(axis=1))
    return out


def front_tip(xi: np.ndarray, h: np.ndarray, level: float = 0.02) -> float:
    """The last column (largest ξ) whose depth exceeds ``level`` (h∞); NaN if none."""
    wet = np.nonzero(np.asarray(h) > level)[0]
    return float(np.asarray(xi)[wet.max()]) if wet.size else float("nan")


#: the stations of a front's u(z) profiles: name -> offset from the H = 1/2 point (h∞); besides
#: "upstream" (the first column) and "head" (halfway from H = 1/2 to the tip)
PROFILE_OFFSETS = {"behind_10": -10.0, "behind_4": -4.0, "behind_2": -2.0, "half": 0.0}


def profile_stations(xi: np.ndarray, h: np.ndarray) -> list:
    """The columns (ξ ascending, ``xi`` the column midpoints) where a front's depth profiles are
    sampled: [(name, index into xi)], each column once: "upstream" (the first, half a column
    from the inflow: its Bagnold profile), "behind_10", "behind_4", "behind_2" and "half"
    (nearest the H = 1/2 point plus the offsets of `PROFILE_OFFSETS`, those downstream of
    "upstream") and "head" (halfway from H = 1/2 to the tip, `front_tip`). Without an H = 1/2
    crossing (a front that never rises from below 1/2) only "upstream"."""
    from continuum.physics.travelling import _crossing
    xi, h = np.asarray(xi, dtype=float), np.asarray(h, dtype=float)
    near = lambda x: int(np.argmin(np.abs(xi - x)))       # noqa: E731
    out = [("upstream", 0)]
    try:
        x_half = _crossing(xi, h, 0.5)
    except ParameterError:
        return out
    targets = [(k, x_half + d) for k, d in PROFILE_OFFSETS.items()]
    tip = front_tip(xi, h)
    if math.isfinite(tip) and tip > x_half:
        targets.append(("head", 0.5 * (x_half + tip)))
    for name, x in targets:
        i = near(x)
        if i > out[-1][1]:
            out.append((name, i))
    return out


def profile_differences(xi: np.ndarray, h_a, alpha_a, h_b, alpha_b,
                        h_min: float = 0.1, h_alpha: float = 0.2) -> dict:
    """Two fronts on the same columns ξ: max |h_a - h_b| where either exceeds ``h_min``, max
    |α_a - α_b| where both exceed ``h_alpha`` (α is meaningless in the nearly dry columns), and
    both tips (`front_tip`). For convergence checks of transients at a common time."""
    h_a, h_b = np.asarray(h_a, dtype=float), np.asarray(h_b, dtype=float)
    alpha_a, alpha_b = np.asarray(alpha_a, dtype=float), np.asarray(alpha_b, dtype=float)
    m = np.maximum(h_a, h_b) > h_min
    m2 = np.minimum(h_a, h_b) > h_alpha
    return {"max_dH": float(np.abs(h_a - h_b)[m].max()) if m.any() else float("nan"),
            "max_dalpha": float(np.abs(alpha_a - alpha_b)[m2].max()) if m2.any() else float("nan"),
            "tip_a": front_tip(xi, h_a), "tip_b": front_tip(xi, h_b)}


def binned_differences(xi: np.ndarray, h_a, h_b, width: float) -> list:
    """Two fronts on the same columns ξ: max |h_a - h_b| in bins of ξ of ``width``, their edges at
    multiples of it, as [lo, hi, max |Δh|, columns] for each bin that holds a column. Where along
    ξ two runs differ, and how that moves from one snapshot to the next (a disturbance travelling
    down the layer: the domain-length checks)."""
    if not width > 0:
        raise ValueError(f"bins = {width:g}: valid range is (0, inf) h_inf")
    xi, d = np.asarray(xi, dtype=float), np.abs(np.asarray(h_a, dtype=float) - np.asarray(h_b, dtype=float))
    k = np.floor(xi / width + 1e-9).astype(int)
    return [[float(j * width), float((j + 1) * width), float(d[k == j].max()), int((k == j).sum())]
            for j in np.unique(k)]


def shape_differences(x_a, h_a, x_b, h_b, bands=(("H_gt_0.1", 0.1, 2.0), ("toe", 0.1, 0.3),
                                                  ("body", 0.3, 0.95), ("H_gt_0.5", 0.5, 2.0))) -> dict:
    """Two front shapes on their own columns (two time means, or two settled fronts), B shifted
    so that its H = 1/2 crossing is A's and interpolated linearly onto A's columns within B's
    range: per band (name, lo, hi) of max(H_a, H_b) in [lo, hi), the largest |ΔH|, the ξ, H_a
    (``H``) and H_b where it is, and the RMS of ΔH over the band's columns; ``shift`` is the shift applied. The
    issue's sensitivity checks (h_f halved, the domain lengthened) on fronts that are
    statistically steady only (Fr > Fr_c): their means' shapes are compared, as --compare --align
    compares two settled fronts."""
    from continuum.physics.travelling import _crossing
    x_a, h_a, x_b, h_b = (np.asarray(v, dtype=float) for v in (x_a, h_a, x_b, h_b))
    oa, ob = np.argsort(x_a), np.argsort(x_b)
    x_a, h_a, x_b, h_b = x_a[oa], h_a[oa], x_b[ob], h_b[ob]
    shift = _crossing(x_a, h_a, 0.5) - _crossing(x_b, h_b, 0.5)
    xb = x_b + shift
    k = (x_a >= xb.min()) & (x_a <= xb.max())
    xa, ha = x_a[k], h_a[k]
    hb = np.interp(xa, xb, h_b)
    d = ha - hb
    hm = np.maximum(ha, hb)
    out = {"shift": float(shift)}
    for name, lo, hi in bands:
        m = (hm >= lo) & (hm < hi)
        if not m.any():
            out[name] = {"max_dH": float("nan"), "xi": float("nan"), "H": float("nan"),
                         "H_b": float("nan"), "rms_dH": float("nan"), "columns": 0}
            continue
        j = np.flatnonzero(m)[np.argmax(np.abs(d[m]))]
        out[name] = {"max_dH": float(abs(d[j])), "xi": float(xa[j]), "H": float(ha[j]),
                     "H_b": float(hb[j]), "rms_dH": float(np.sqrt(np.mean(d[m] ** 2))), "columns": int(m.sum())}
    return out


def contact_points(x: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """The contact points on the bed: the zeros of the piecewise-linear φ through the bed nodes
    (x, φ) (any order, duplicates allowed), in increasing x. A node with φ = 0 exactly counts
    as grain (φ ≥ 0 is wet), so each wet/dry transition gives one point."""
    x, phi = np.asarray(x, dtype=float), np.asarray(phi, dtype=float)
    xu, iu = np.unique(x, return_index=True)
    f = phi[iu]
    wet = f >= 0.0
    j = np.nonzero(wet[1:] != wet[:-1])[0]
    f0, f1 = f[j], f[j + 1]
    # φ is 0 at f0/(f0 - f1) of the way: f0 and f1 differ in sign (one may be 0)
    return xu[j] + (xu[j + 1] - xu[j]) * f0 / (f0 - f1)


def time_average(t, xi, h, alpha, t_min: float, align: bool = False) -> dict:
    """Mean and standard deviation over the snapshots at t ≥ t_min of the column profiles of
    transient_profiles.csv (rows t, ξ, h, α; every snapshot on the same ξ columns): the
    statistically steady front of an unstable layer (docs/theory.md §10). α is averaged where
    it is defined (h > 0).

    ``align``: each snapshot is first shifted so that its H = 1/2 point (the crossing nearest
    the tip) is at ξ = 0, and interpolated linearly onto the first snapshot's columns shifted
    likewise (H = 1 upstream and 0 downstream of a snapshot's own columns). The mean is then the
    mean shape, as the seed compares shapes, and a drift of the front relative to the frame
    does not smear it; ``xi_half`` (the crossings) and ``drift`` (their least-squares slope in
    time, the front's speed minus the frame's) are returned too."""
    from continuum.physics.travelling import _crossing
    t, xi, h, alpha = (np.asarray(a, dtype=float) for a in (t, xi, h, alpha))
    times = np.unique(t[t >= t_min - 1e-9])
    if times.size == 0:
        raise ValueError(f"no snapshot at t >= {t_min}")
    sel = [np.isclose(t, s) for s in times]
    H = np.array([h[m] for m in sel])
    A = np.array([alpha[m] for m in sel])
    x = xi[sel[0]]
    out = {}
    if align:
        o = np.argsort(x)
        x_half = np.array([_crossing(x, Hk, 0.5) for Hk in H])
        x = x - x_half[0]
        Hs, As, Ws = [], [], []
        for Hk, Ak, xh in zip(H, A, x_half):
            xs = x[o] + x_half[0] - xh      # this snapshot's columns, its H = 1/2 at 0
            wet = Hk[o] > 0
            Hs.append(np.interp(x, xs, Hk[o], left=1.0, right=0.0))
            Ws.append(np.interp(x, xs, wet.astype(float), left=1.0, right=0.0))
            As.append(np.interp(x, xs, np.where(wet, Ak[o], 0.0), left=np.nan, right=0.0))
        H, W = np.array(Hs), np.array(Ws)
        # α where the interpolated column is wet on both sides (W = 1), NaN elsewhere
        A = np.where(W > 1.0 - 1e-12, np.array(As), np.nan)
        H = np.where(W > 0, H, 0.0)
        out["xi_half"] = x_half
        out["drift"] = float(np.polyfit(times, x_half, 1)[0]) if times.size > 1 else 0.0
        defined = np.isfinite(A).any(axis=0)
    else:
        A = np.where(H > 0, A, np.nan)
        defined = (H > 0).any(axis=0)
    a_mean = np.full(x.shape, np.nan)    # NaN in the columns dry at every snapshot
    a_mean[defined] = np.nanmean(A[:, defined], axis=0)
    return {"times": times, "xi": x, "h_mean": H.mean(axis=0), "h_std": H.std(axis=0),
            "alpha_mean": a_mean, **out}


def aligned_mean(t, xi, values, times, x_half) -> np.ndarray:
    """The mean over the snapshots at ``times`` of a column quantity (rows t, ξ, value, as
    transient_profiles.csv; every snapshot on the same ξ columns), each snapshot shifted so that
    its H = 1/2 crossing ``x_half[k]`` is at ξ = 0, on the first snapshot's columns shifted
    likewise, as `time_average(align=True)` averages H; outside a snapshot's own columns its end
    values are extended (the domain's ends, far from the front)."""
    t, xi, values = (np.asarray(a, dtype=float) for a in (t, xi, values))
    times, x_half = np.asarray(times, dtype=float), np.asarray(x_half, dtype=float)
    if times.size == 0 or times.size != x_half.size:
        raise ValueError(f"aligned_mean: {times.size} times and {x_half.size} crossings; "
                         f"valid range is one crossing per time, at least one")
    sel = [np.isclose(t, s) for s in times]
    x = xi[sel[0]]
    o = np.argsort(x)
    x = x - x_half[0]
    rows = [np.interp(x, x[o] + x_half[0] - xh, values[m][o]) for m, xh in zip(sel, x_half)]
    return np.mean(rows, axis=0)


def settling(t, xi, h, h_min: float = 0.1, regions=()) -> list:
    """How fast a run's front still changes, snapshot to snapshot: for each consecutive pair of
    the snapshots (rows t, ξ, h of transient_profiles.csv, every snapshot on the same columns),
    the largest |ΔH| where either depth exceeds ``h_min``, its ξ, and |ΔH|/Δt. A front settling
    exponentially shows a falling rate; a drift a constant one. ``regions``: (name, ξ_a, ξ_b)
    triples whose own max |ΔH| is reported too (the body, the toe's step: they settle at very
    different rates, docs/front.md)."""
    t, xi, h = (np.asarray(a, dtype=float) for a in (t, xi, h))
    times = np.unique(t)
    if times.size < 2:
        raise ValueError(f"settling: {times.size} snapshot(s); valid range is at least 2")
    x0 = xi[t == times[0]]
    out = []
    for ta, tb in zip(times[:-1], times[1:]):
        xa, xb = xi[t == ta], xi[t == tb]
        if xa.shape != x0.shape or xb.shape != x0.shape or np.max(np.abs(xb - x0)) > 1e-9:
            raise ValueError(f"settling: the snapshot at t = {tb:g} is on other columns; valid "
                             "input is every snapshot on the first one's columns")
        ha, hb = h[t == ta], h[t == tb]
        dh = np.abs(hb - ha)
        m = np.maximum(ha, hb) > h_min
        k = int(np.argmax(np.where(m, dh, -1.0)))
        r = {"t_a": float(ta), "t_b": float(tb), "max_dH": float(dh[k]) if m.any() else float("nan"),
             "xi": float(x0[k]) if m.any() else float("nan")}
        r["rate"] = r["max_dH"] / (tb - ta)
        for name, a, b in regions:
            mr = m & (x0 >= a) & (x0 <= b)
            r[name] = float(dh[mr].max()) if mr.any() else float("nan")
        out.append(r)
    return out


TRACK_LEVELS = (0.8, 0.5, 0.2)


def front_track(t, xi, h, levels=TRACK_LEVELS, tip_level: float = 0.02) -> list:
    """Where each snapshot's front is (rows t, ξ, h of transient_profiles.csv): for each
    snapshot, ξ where H crosses each of ``levels`` (the crossing nearest the tip), the tip
    (`front_tip` at ``tip_level``), the length between the first and last level, and the tip's
    distance ahead of the H = 1/2 point. Read together they say how a front that has not
    settled is changing: the whole front moving through the frame (every point at one speed),
    its length relaxing (the levels at different speeds), or its toe piling up or receding
    against a still body (the tip alone)."""
    from continuum.physics.travelling import _crossing
    t, xi, h = (np.asarray(a, dtype=float) for a in (t, xi, h))
    def cross(x, hh, lv):
        try:
            return _crossing(x, hh, lv)
        except ParameterError:      # no front in this snapshot
            return float("nan")
    out = []
    for tt in np.unique(t):
        m = t == tt
        x, hh = xi[m], h[m]
        r = {"t": float(tt), **{f"xi_{lv:g}": cross(x, hh, lv) for lv in levels}}
        r["tip"] = front_tip(x, hh, tip_level)
        r["length"] = r[f"xi_{levels[-1]:g}"] - r[f"xi_{levels[0]:g}"]
        r["tip_from_half"] = r["tip"] - (r["xi_0.5"] if "xi_0.5" in r else cross(x, hh, 0.5))
        out.append(r)
    return out


def track_rates(track: list, last: int = 10) -> dict:
    """Least-squares speed (h∞ per unit time) of each quantity of `front_track` over its last
    ``last`` snapshots (NaN entries left out; NaN where fewer than 2 remain), with the window."""
    rows = track[-last:]
    if len(rows) < 2:
        raise ValueError(f"track_rates: {len(rows)} snapshot(s); valid range is at least 2")
    t = np.array([r["t"] for r in rows])
    out = {"t_first": float(t[0]), "t_last": float(t[-1])}
    for k in rows[0]:
        if k == "t":
            continue
        v = np.array([r[k] for r in rows], dtype=float)
        ok = np.isfinite(v)
        out[k] = float(np.polyfit(t[ok], v[ok], 1)[0]) if ok.sum() >= 2 and np.ptp(t[ok]) > 0 else float("nan")
    return out


def column_edges(xi_mid, x_first: float) -> np.ndarray:
    """The cell columns' edges from their midpoints (what the runs' profiles give) and the
    domain's first edge: x_{i+1} = 2 m_i - x_i. Raises ValueError when a width comes out
    non-positive (midpoints that are not of such columns)."""
    m = np.sort(np.asarray(xi_mid, dtype=float))
    e = np.empty(m.size + 1)
    e[0] = x_first
    for i, mi in enumerate(m):
        e[i + 1] = 2.0 * mi - e[i]
    w = np.diff(e)
    if m.size == 0 or w.min() <= 0.0:
        raise ValueError(f"column_edges: x_first = {x_first:g} gives a width {w.min() if m.size else 0:.3g}; "
                         f"valid range is widths > 0 (the domain's first edge and the columns' midpoints)")
    return e


def column_volume(xi_mid, h, x_first: float) -> float:
    """Σ h_i Δξ_i: the grain volume per unit width of depths h at column midpoints. Exact for
    the runs' h (the probe columns integrate a bilinear ψ exactly: the midpoint in ξ, 4 Gauss
    points per row in z), so that its change over snapshots is the grain volume's change."""
    o = np.argsort(np.asarray(xi_mid, dtype=float))
    return float(np.sum(np.asarray(h, dtype=float)[o] * np.diff(column_edges(xi_mid, x_first))))


def volume_track(t, xi, h, x_first: float, last: int = 10) -> dict:
    """`column_volume` of each snapshot of a run's profiles (rows t, ξ, h), and its
    least-squares rate (h∞² per unit time) over all snapshots and over the last ``last``: in the
    front's frame no boundary but the inflow's (net flux zero) carries grains, so a rate is a
    loss (docs/front.md, "Where the Fr 2 and Fr 3 fronts' grains go")."""
    t, xi, h = (np.asarray(a, dtype=float) for a in (t, xi, h))
    ts = np.unique(t)
    V = np.array([column_volume(xi[t == s], h[t == s], x_first) for s in ts])

    def rate(k):
        return float(np.polyfit(ts[-k:], V[-k:], 1)[0]) if min(k, ts.size) >= 2 else float("nan")
    return {"t": ts.tolist(), "volume": V.tolist(), "rate_all": rate(ts.size),
            "rate_last": rate(min(last, ts.size)), "t_first_last": float(ts[-min(last, ts.size)])}


def grid_mode_amplitude(x, h, x_max: float) -> float:
    """Amplitude of the odd-even (grid-scale) mode of column depths h at columns x < x_max:
    a quarter of the largest |second difference| over consecutive columns. A smooth profile
    gives its curvature times dx²/4 (small); h + a(-1)^j gives a exactly plus that. On cells of
    1.5 h∞ the body of an unstable (roll-wave) layer grows such a mode (docs/front.md)."""
    x, h = np.asarray(x, dtype=float), np.asarray(h, dtype=float)
    o = np.argsort(x)
    x, h = x[o], h[o]
    hs = h[x < x_max]
    if hs.size < 3:
        return 0.0
    return float(np.abs(hs[2:] - 2.0 * hs[1:-1] + hs[:-2]).max() / 4.0)


def windowed_normal_flux(xi, un, ds, width: float = 1.0, exclude=(), z=None,
                         radius: float = 0.5) -> dict:
    """The flow through the contour averaged over bins of ξ of ``width`` (h∞): in each bin
    Σ u·n ds / Σ ds over the contour's segments (midpoints ``xi``, ``z``, lengths ``ds``), the
    net crossing per unit length. The contour is piecewise linear cell by cell, so its normal
    turns by O(h) from segment to segment and the pointwise u·n alternates in sign where the
    contour steps across node rows: the bin mean cancels that part and keeps a net crossing.
    Segments within ``radius`` of a point ξ in ``exclude`` (the contact points, on the bed z = 0)
    are left out. Returns the largest |bin mean|, the bin's centre, and every bin's
    (centre, mean, total length) as ``bins``."""
    xi, un, ds = (np.asarray(a, dtype=float) for a in (xi, un, ds))
    keep = np.ones(len(xi), dtype=bool)
    zz = np.zeros(len(xi)) if z is None else np.asarray(z, dtype=float)
    for xc in exclude:
        keep &= np.hypot(xi - xc, zz) > radius
    xi, un, ds = xi[keep], un[keep], ds[keep]
    if len(xi) == 0:
        return {"max": 0.0, "xi": float("nan"), "bins": np.zeros((0, 3))}
    k = np.floor((xi - xi.min()) / width).astype(int)
    L = np.bincount(k, weights=ds)
    F = np.bincount(k, weights=un * ds)
    sel = L > 0
    centres = xi.min() + (np.arange(len(L)) + 0.5) * width
    mean = np.where(sel, F / np.where(sel, L, 1.0), 0.0)
    bins = np.c_[centres, mean, L][sel]
    j = int(np.argmax(np.abs(bins[:, 1])))
    return {"max": float(abs(bins[j, 1])), "xi": float(bins[j, 0]), "bins": bins}


def capsule_distance(x, z, x1: float, x2: float, zc: float, R: float):
    """Signed distance to the capsule {dist((x, z), [x1, x2] × {zc}) ≤ R}, > 0 inside: the grains'
    region of the frozen-flow check of the interface scheme (`continuum.fem.frozen_flow`), a long
    body with a flat top and bottom and half-disc ends of radius R."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    return R - np.hypot(x - np.clip(x, x1, x2), z - zc)


def capsule_flow(x, z, x1: float, x2: float, zc: float, R: float, speed: float):
    """A steady divergence-free flow whose streamlines are the capsule's level sets: u = ∂Ψ/∂z,
    w = -∂Ψ/∂x with Ψ = Ψ(d), d = -`capsule_distance` (> 0 outside) and

        Ψ'(d) = U (1 + d/R) exp(-(d/R)²),

    so that u·∇d = 0 everywhere (every level set of d, the interface d = 0 among them, is a
    streamline), ∇·u = 0, the speed along the interface is U (the top, z > zc, moves towards
    +x, as a front's surface in its frame; the bottom towards -x), the flow vanishes on the
    capsule's axis (d = -R, where ∇d turns) and decays outside. Returns (u, w)."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    dxp = x - np.clip(x, x1, x2)
    dzp = z - zc
    r = np.maximum(np.hypot(dxp, dzp), 1e-300)
    s = (r - R) / R
    g = speed * (1.0 + s) * np.exp(-s * s)
    return g * dzp / r, -g * dxp / r


def wedge_height(x, a: float, xc: float):
    """H(ξ) = 1 upstream of a, 1 - s² with s = (ξ - a)/(xc - a) on [a, xc], 0 beyond: a front
    with a flat top, a finite slope 2/(xc - a) at its contact point xc, and a dry bed ahead."""
    s = np.clip((np.asarray(x, dtype=float) - a) / (xc - a), 0.0, 1.0)
    return 1.0 - s * s


def wedge_flow(x, z, a: float, xc: float, speed: float):
    """The front-like flow of the frozen-flow check: u = ∂Ψ/∂z, w = -∂Ψ/∂ξ with
    Ψ = U z (z - H(ξ)) (`wedge_height`). Divergence-free; the bed z = 0 and the surface z = H are
    streamlines (Ψ = 0); the surface moves at U H towards the tip, the bed under the grains at
    -U H back, and the contact point (xc, 0) is a stagnation point of the flow: a diffuse contact
    point that moves does so by itself. Returns (u, w)."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    s = (x - a) / (xc - a)
    dH = np.where((s > 0.0) & (s < 1.0), -2.0 * s / (xc - a), 0.0)
    return speed * (2.0 * z - wedge_height(x, a, xc)), speed * z * dH


def packet_height(x, t: float, amplitude: float, k: float, speed: float, x0: float, width: float):
    """η(x, t) = a exp(-((x' - x0)/W)²) cos(k (x' - x0)) and ∂η/∂x', x' = x - C t: a Gaussian
    packet of surface waves travelling at C (`packet_flow`). Returns (η, η')."""
    s = (np.asarray(x, dtype=float) - speed * t - x0) / width
    env = amplitude * np.exp(-s * s)
    kx = k * s * width
    return env * np.cos(kx), env * (-2.0 * s / width * np.cos(kx) - k * np.sin(kx))


def packet_surface(x, t: float, amplitude: float, k: float, speed: float, x0: float, width: float,
                   depth: float = 1.0):
    """The exact interface of `packet_flow` for a layer of depth D (its level set Φ = D):
    z_s = D/(1 - η(x, t))."""
    return depth / (1.0 - packet_height(x, t, amplitude, k, speed, x0, width)[0])


def packet_flow(x, z, t: float, amplitude: float, k: float, speed: float, x0: float, width: float,
                profile):
    """A divergence-free flow that carries a layer's surface as a wave packet travelling at C
    relative to the mesh, exactly: in the packet's frame x' = x - C t the flow is steady with
    stream function Ψ = G(Φ), Φ = z (1 - η(x')), so every level set of Φ is a streamline, the
    bed (Φ = 0) among them, and the surface Φ = D (`packet_surface`) is material; in the mesh's
    frame

        u = G'(Φ) (1 - η) + C,    w = G'(Φ) z η',    G'(s) = U(s) - C,

    with U the flat layer's velocity profile relative to the mesh (``profile``, a callable of
    z; it is the flow where η = 0). ∇·u = 0 and D(Φ)/Dt = 0 for every η (tested by finite
    differences). Returns (u, w)."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    eta, deta = packet_height(x, t, amplitude, k, speed, x0, width)
    phi = z * (1.0 - eta)
    g = profile(phi) - speed
    return g * (1.0 - eta) + speed, g * z * deta


def _linear_crossing(eps_over_row: float, centre: float) -> float:
    """The ψ = 1/2 crossing (in rows) of the linear interpolant of ψ = 1/(1 + e^{(z - centre)/ε})
    sampled at z = 0, ±1, ±2, ... rows (the grains below)."""
    j = math.floor(centre)
    a = 1.0 / (1.0 + math.exp((j - centre) / eps_over_row))
    b = 1.0 / (1.0 + math.exp((j + 1 - centre) / eps_over_row))
    return j + (a - 0.5) / (a - b)


def contour_gain(eps_over_row: float, offset: float = 0.0) -> float:
    """How far the ψ = 1/2 crossing of the linear interpolant moves when a logistic profile
    ψ = 1/(1 + e^{-d/ε}) centred ``offset`` rows above a row of nodes (spacing h) is displaced
    by a small δ across the rows. On the row (offset 0): G = (h/(4ε)) / (1/2 - σ(-h/ε)), σ the
    logistic (1.313 at ε = h/2, the fronts' cls_eps; → 1 as ε/h → ∞); elsewhere by a central
    difference of the crossing (0.851 mid-row at ε = h/2). The grain volume moves by δ, the
    contour by G δ, and G averages to 1 over the offsets (the crossing gains a row per row;
    docs/layer_stability.md §12)."""
    r = float(eps_over_row)
    if not (math.isfinite(r) and r > 0.0):
        raise ParameterError("eps_over_row", eps_over_row, "(0, inf)")
    f = float(offset)
    if not (math.isfinite(f) and 0.0 <= f < 1.0):
        raise ParameterError("offset", offset, "[0, 1) rows")
    if f == 0.0:
        return (0.25 / r) / (0.5 - 1.0 / (1.0 + math.exp(1.0 / r)))
    h = 1e-6 * min(f, 1.0 - f, 1e-2)
    return (_linear_crossing(r, f + h) - _linear_crossing(r, f - h)) / (2.0 * h)
