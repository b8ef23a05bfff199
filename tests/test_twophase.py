"""The two-phase model's pure pieces: Heaviside, its integral, the smoothed flat layer, and the
level-set geometry (zero contour, distance), each against an independent route."""
import math

import numpy as np
import pytest
from scipy import integrate

from continuum.physics import bagnold
from continuum.physics.rheology import make_rheology
from continuum.errors import ParameterError
from continuum.physics.twophase import (capsule_distance, capsule_flow, contact_points, distance_to_segments,
                                        contour_gain, packet_flow, packet_height, packet_surface,
                                        front_tip, graded_nodes, wedge_flow, wedge_height, graded_rows, top_rows, detached_patches, mist_return_shifts, heaviside, heaviside_integral,
                                        layer_shear_rate, layer_velocity, profile_differences,
                                        profile_stations, refine_window, zero_contour)

RHEO = make_rheology("fractional", 0.41, 0.35, 0.38)
THETA = math.radians(27.0)


def test_heaviside_symmetric_and_its_integral_by_quadrature():
    w = 0.1
    phi = np.linspace(-0.3, 0.3, 61)
    assert np.allclose(heaviside(phi, w) + heaviside(-phi, w), 1.0, atol=1e-15)
    for s in (-0.2, -0.07, 0.0, 0.03, 0.1, 0.5):
        G, _ = integrate.quad(lambda p: float(heaviside(p, w)), -w, max(s, -w), points=[0.0, w], epsabs=1e-14)
        assert heaviside_integral(s, w) == pytest.approx(G, abs=1e-13)
    # a flat interface keeps its depth
    assert heaviside_integral(1.0, w) == pytest.approx(1.0, abs=1e-15)


def _assert_layer_balances_the_stress(z, w, r, eta_a, eps, dp, shape, G, H):
    # (L) at each z: the stress of γ̇ = layer_shear_rate is the weight above, G the grain depth
    gd = layer_shear_rate(z, THETA, RHEO, 0.0234, 0.6, w, r, eta_a, eps, dp, shape=shape)
    p = (1 - r) * math.cos(THETA) * G
    pp = 0.5 * (p + np.sqrt(p * p + dp * dp))
    ge = np.sqrt(gd * gd + eps * eps)
    I = 0.0234 * ge / np.sqrt(0.6 * pp)
    tau = ((1 - H) * eta_a + H * RHEO.mu(I) * pp / ge) * gd
    assert np.allclose(tau, (1 - r) * math.sin(THETA) * G, rtol=1e-10, atol=1e-14)


def test_smoothed_layer_balances_the_stress_pointwise():
    w = 0.05
    z = np.array([0.1, 0.5, 0.9, 0.96, 1.0, 1.03])
    _assert_layer_balances_the_stress(z, w, 1e-3, 1e-3, 1e-3, 1e-3, "heaviside",
                                      heaviside_integral(1 - z, w), heaviside(1 - z, w))


def test_smoothed_layer_tends_to_bagnold():
    """w -> 0 at the solver's air (r = η_a = 1e-3): the Bagnold profile of the grains' weight
    in the light fluid (g (1 - r)), at rate ~2 in w. (At fixed w and η_a -> 0 the limit does
    not exist: where H < tan θ / μ_max the grains cannot carry the weight above them and the
    light fluid's viscosity must: a slip ~ w³/η_a.)"""
    d, r = 0.0234, 1e-3
    z = np.linspace(0.0, 1.0, 21)
    ub = bagnold.velocity_profile(z, 1.0, THETA, d, RHEO, 0.6, g=1.0 - r)
    errs = [np.abs(layer_velocity(z, THETA, RHEO, d, 0.6, w, r, 1e-3, 1e-5, 1e-4) - ub).max() / ub.max()
            for w in (0.04, 0.02, 0.01)]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))     # measured 1.81, 1.83
    assert np.all(rates > 1.5)
    assert errs[2] < 1e-3                                          # measured 8.0e-4


def test_cls_layer_integral_and_stress_balance_and_its_bagnold_limit():
    """The flat layer with the conservative interface's ψ = 1/(1 + e^{-φ/ε}): G = ∫ψ by
    quadrature, the stress balance (L) pointwise with ψ for H, and ε -> 0 towards the Bagnold
    profile of the grains' weight in the light fluid (the tanh's tails decay as e^{-|φ|/ε})."""
    from continuum.physics.twophase import cls_integral, cls_profile
    eps = 0.04
    for s_ in (-0.3, -0.05, 0.0, 0.02, 0.2, 1.0):
        G, _ = integrate.quad(lambda p: float(cls_profile(p, eps)), -2.0, s_, points=[0.0], epsabs=1e-14)
        assert cls_integral(s_, eps) == pytest.approx(G, abs=1e-12)
    assert cls_integral(1.0, eps) == pytest.approx(1.0, abs=1e-10)     # a flat interface keeps its depth
    z = np.array([0.1, 0.5, 0.9, 0.96, 1.0, 1.03, 1.2])
    _assert_layer_balances_the_stress(z, eps, 1e-3, 1e-2, 1e-2, 1e-3, "cls",
                                      cls_integral(1 - z, eps), cls_profile(1 - z, eps))
    d, r = 0.0234, 1e-3
    zz = np.linspace(0.0, 1.0, 21)
    ub = bagnold.velocity_profile(zz, 1.0, THETA, d, RHEO, 0.6, g=1.0 - r)
    errs = [np.abs(layer_velocity(zz, THETA, RHEO, d, 0.6, e, r, 1e-3, 1e-5, 1e-4, shape="cls") - ub).max()
            / ub.max() for e in (0.01, 0.005, 0.0025)]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))     # measured 1.77, 1.79
    assert np.all(rates > 1.5) and errs[2] < 1.2e-3                # measured 1.11e-3


def test_layer_grain_flux_tends_to_bagnolds_and_reads_the_production_layer():
    """The smoothed layer's grain flux ∫H u dz: w, η_a, ε -> 0 at r = 1e-3 towards the Bagnold
    flux of the grains' weight in the light fluid (g (1 - r)), at rate ~2 in w; at the fronts'
    settings (w = 1/nz = 0.1, η_a = 0.01, r = 1e-3, ε_γ = 1e-2, δ_p = 1e-3) it differs from
    the exact ū (g = 1, the inflow's and c) by less than 2e-3 at Fr 0.5-3 (docs/front.md)."""
    from continuum.physics.twophase import layer_grain_flux
    from continuum.front_case import FrontCase
    d, r = 0.0234, 1e-3
    qb = bagnold.mean_velocity(1.0, THETA, d, RHEO, 0.6, g=1.0 - r)
    errs = [abs(layer_grain_flux(THETA, RHEO, d, 0.6, w, r, 1e-3, 1e-5, 1e-4) / qb - 1.0)
            for w in (0.04, 0.02, 0.01)]
    assert np.all(np.log2(np.array(errs[:-1]) / np.array(errs[1:])) > 1.5) and errs[2] < 5e-4
    for fr, bound in ((0.5, 2e-3), (1.0, 1e-3), (2.0, 3e-4), (3.0, 2e-4)):
        case = FrontCase(froude=fr, eps_gamma=1e-2, delta_p=1e-3)
        dh = case.d / case.h
        ub = bagnold.mean_velocity(1.0, case.theta, dh, case.rheo, case.phi, g=1.0)
        q = layer_grain_flux(case.theta, case.rheo, dh, case.phi, 0.1, 1e-3, 1e-2, 1e-2, 1e-3)
        assert abs(q / ub - 1.0) < bound, fr


def test_zero_contour_and_distance_are_exact_for_a_linear_field():
    xs, zs = np.linspace(0, 2, 9), np.linspace(0, 1, 6)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    a, b, c = 0.3, 1.0, -0.55                       # f = a x + b z + c
    f = a * X + b * Z + c
    cells_xy, cells_f = [], []
    for i in range(len(xs) - 1):
        for j in range(len(zs) - 1):
            idx = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)]   # basix quadrilateral order
            cells_xy.append([[X[k], Z[k]] for k in idx])
            cells_f.append([f[k] for k in idx])
    segs = zero_contour(np.array(cells_xy), np.array(cells_f))
    assert len(segs) > 0
    ends = segs.reshape(-1, 2)
    assert np.abs(a * ends[:, 0] + b * ends[:, 1] + c).max() < 1e-14
    # points whose foot on the line lies inside the contour's span: distance |f|/|grad f|
    pts = np.c_[X.ravel(), Z.ravel()]
    n = np.array([a, b]) / math.hypot(a, b)
    foot = pts - (pts @ np.array([a, b]) + c)[:, None] / (a * a + b * b) * np.array([a, b])
    inside = (foot[:, 0] > ends[:, 0].min() + 1e-9) & (foot[:, 0] < ends[:, 0].max() - 1e-9)
    d = distance_to_segments(pts[inside], segs)
    assert np.allclose(d, np.abs(pts[inside] @ n + c / math.hypot(a, b)), atol=1e-13)


def test_graded_nodes():
    x = graded_nodes(-30.0, -8.0, 12.0, 0.25, 1.5)
    assert x[0] == -30.0 and x[-1] == 12.0 and np.all(np.diff(x) > 0)
    fine = x >= -8.0 - 1e-12
    assert np.allclose(np.diff(x[fine]), 0.25)
    assert np.diff(x).max() <= 1.5 * 1.5 + 1e-12


@pytest.mark.parametrize("x_fine", [-8.0, -7.9, -7.6, -9.0])
def test_graded_nodes_whose_uniform_part_reaches_x0_end_there(x_fine):
    # x_fine at (or beyond) x0 once gave a zero-width first cell, or nodes beyond x0
    x = graded_nodes(-8.0, x_fine, 6.0, 0.25, 1.0)
    d = np.diff(x)
    assert x[0] == -8.0 and x[-1] == 6.0 and np.all(x >= -8.0)
    assert 0.5 * 0.25 < d[0] <= 1.5 * 0.25 + 1e-12 and np.allclose(d[1:], 0.25)


@pytest.mark.parametrize("growth", [1.05, 1.1, 1.5])
def test_graded_rows_grow_by_at_most_the_factor_up_to_the_uniform_rows(growth):
    z = graded_rows(0.3, 1.5, 0.05, 0.1, growth)
    d = np.diff(z)
    assert z[0] == 0.3 and z[-1] == 1.5 and np.all(d > 0)
    r = np.concatenate([[d[0] / 0.05], d[1:] / d[:-1]])      # from the fine rows below z0
    assert np.all(r <= growth * (1 + 1e-9)) and np.all(r >= 1 - 1e-12)
    # then the uniform mesh's rows, exactly: nodes on the lattice 1.5 - 0.1 j
    k = int(np.argmax(np.isclose(d, 0.1, rtol=1e-12, atol=0)))
    assert np.allclose(d[k:], 0.1, rtol=1e-12, atol=0) and k < len(d)
    assert np.allclose((1.5 - z[k:]) / 0.1, np.round((1.5 - z[k:]) / 0.1), atol=1e-9)


@pytest.mark.parametrize("z1, growth, rows", [(2.5, 1.2, 6), (3.0, 1.2, 7), (1.62, 1.5, 1), (2.0, 1.1, 4)])
def test_top_rows_grow_from_the_uniform_rows_to_the_height(z1, growth, rows):
    z = top_rows(1.5, z1, 0.1, growth)
    d = np.diff(z)
    assert z[0] == 1.5 and z[-1] == z1 and len(d) == rows
    r = np.concatenate([[d[0] / 0.1], d[1:] / d[:-1]])       # from the uniform rows below
    assert np.all(r <= growth * (1 + 1e-9)) and np.all(r >= 1 - 1e-12)
    # the fewest rows: one less at the full factor does not reach z1
    assert 0.1 * sum(growth ** k for k in range(1, rows)) < z1 - 1.5
    with pytest.raises(ValueError, match="growth"):
        top_rows(1.5, 1.55, 0.1, growth)


def test_top_rows_are_uniform_where_even_no_growth_overshoots():
    # 0.25 needs 3 rows at 1.05 (0.215 in 2), and 3 rows of 0.1 already overshoot: 3 of 0.25/3
    assert np.allclose(np.diff(top_rows(1.5, 1.75, 0.1, 1.05)), 0.25 / 3)


def test_detached_patches_are_the_grains_touching_neither_the_inflow_nor_the_bed():
    g = np.zeros((30, 12))            # i along ξ from the inflow, j up from the bed
    g[:20, :6] = 1.0                  # the body, from the inflow column
    g[20, 6], g[21, 7], g[22, 8] = 0.6, 0.7, 0.9   # a filament off its corner, diagonal steps
    g[25:27, 0:2] = 0.8               # a blob resting on the bed ahead
    g[24:26, 9:11] = 0.5              # a droplet in the light fluid (ψ = 1/2 counts as grains)
    g[10, 10] = 0.49                  # mist: below 1/2, not a patch
    d = detached_patches(g)
    assert d.shape == g.shape and d.sum() == 4 and np.all(d[24:26, 9:11])
    g[23, 9] = 0.6                    # the filament now reaches the droplet: one body
    assert not detached_patches(g).any()


def test_mist_return_shifts_put_each_columns_mist_back_within_reach():
    x = np.concatenate([np.linspace(-5.0, 0.0, 11), np.linspace(0.1, 6.0, 60)])   # graded columns
    G = np.where(x < 4.0, 0.1 + 0.01 * x ** 2, 0.0)        # the band ends at the nose, x = 4
    M = np.zeros_like(x)
    i_nose, i_far = np.argmin(np.abs(x - 4.2)), np.argmin(np.abs(x - 6.0))
    M[i_nose], M[i_far] = 0.3, 0.05          # mist over the nose, and 2 h∞ ahead of it
    d = mist_return_shifts(M, G, x, 0.5)
    assert np.dot(d, G) == pytest.approx(M.sum(), rel=1e-14)
    # the nose's mist on the band within 0.5 of x = 4.2 (3.7-4.0), in proportion to G; the far
    # mist, with no band within reach, spread over the whole band
    near = (x >= 4.2 - 0.5) & (x < 4.0)
    glob = 0.05 / G.sum()
    assert np.allclose(d[near], 0.3 / G[near].sum() + glob, rtol=1e-13)
    assert np.allclose(d[~near & (G > 0)], glob, rtol=1e-13)
    # an infinite reach is the uniform return M / ∫g
    assert np.allclose(mist_return_shifts(M, G, x, 1e9), M.sum() / G.sum(), rtol=1e-13)
    # ψ's undershoots make a column's mist negative: it is returned (taken back) all the same
    # (dropping it left a Fr 2 run's transport closure at 1.8e-5 after 8 time units)
    M[10] = -0.02
    d = mist_return_shifts(M, G, x, 0.5)
    assert np.dot(d, G) == pytest.approx(M.sum(), rel=1e-14) and d[10] < 0


def test_refine_window_grades_into_the_base_spacing():
    x = graded_nodes(-40.0, -8.0, 25.0, 0.25, 1.5)
    y = refine_window(x, 3.5, 6.5, 0.0625)
    d = np.diff(y)
    assert np.all(d > 0) and y[0] == x[0] and y[-1] == x[-1]
    inside = (y[:-1] >= 3.5) & (y[1:] <= 6.5)
    assert inside.sum() >= 47 and np.allclose(d[inside], 0.0625, rtol=0.02)
    # the grading: neighbouring cells differ by at most the rate (8%) within the new zone
    zone = (y[:-1] > -2.0) & (y[1:] < 12.0)
    r = d[1:][zone[1:] & zone[:-1]] / d[:-1][zone[1:] & zone[:-1]]
    assert np.all(r < 1.08 * 1.01) and np.all(1.0 / r < 1.08 * 1.01)
    # x's nodes away from the window are kept
    far = (x < -1.0) | (x > 10.0)
    assert np.all(np.isin(x[far], y))
    with pytest.raises(ValueError, match="window"):
        refine_window(x, 24.0, 30.0, 0.0625)


def test_profile_differences_of_two_shifted_fronts():
    # two tanh fronts shifted by s: |ΔH| peaks at the half-height, max = tanh(s/2) exactly
    # (H_a - H_b = (tanh(x) - tanh(x - s))/2 is largest at x = s/2); tips from the 0.02 level
    xi = np.linspace(-20.0, 20.0, 40001)
    s = 0.4
    Ha = 0.5 * (1.0 - np.tanh(xi))
    Hb = 0.5 * (1.0 - np.tanh(xi - s))
    al_a, al_b = np.full_like(xi, 1.25), np.where(xi > 0, 1.2, 1.25)
    r = profile_differences(xi, Ha, al_a, Hb, al_b)
    assert r["max_dH"] == pytest.approx(math.tanh(s / 2.0), abs=1e-6)
    assert r["max_dalpha"] == pytest.approx(0.05, abs=1e-12)
    x_tip = math.atanh(1.0 - 2 * 0.02)        # where H_a = 0.02
    assert r["tip_a"] == pytest.approx(x_tip, abs=1e-3)
    assert r["tip_b"] - r["tip_a"] == pytest.approx(s, abs=2e-3)
    assert math.isnan(front_tip(xi, np.zeros_like(xi)))


def test_profile_stations_of_a_tanh_front():
    # H = (1 - tanh(ξ))/2 on columns 0.5 apart from -40: H = 1/2 at 0, the tip (H = 0.02) at
    # atanh(0.96) = 1.946, the head halfway; each station the nearest column
    xi = np.arange(-39.75, 10.0, 0.5)
    H = 0.5 * (1.0 - np.tanh(xi))
    st = profile_stations(xi, H)
    assert [n for n, _ in st] == ["upstream", "behind_10", "behind_4", "behind_2", "half", "head"]
    x = [xi[i] for _, i in st]
    assert x[0] == -39.75 and np.allclose(np.abs(np.array(x[1:5]) - [-10.0, -4.0, -2.0, 0.0]), 0.25)
    assert abs(x[5] - 0.5 * 1.75) <= 0.25         # the tip column: 1.75 (H = 0.0293)
    # a short domain: the stations upstream of the first column are left out; no H = 1/2
    # crossing: the upstream one alone
    assert [n for n, _ in profile_stations(xi[xi > -5], H[xi > -5])] == ["upstream", "behind_4", "behind_2",
                                                                        "half", "head"]
    assert profile_stations(xi, 0.4 * H) == [("upstream", 0)]


def test_contact_points_are_the_zeros_of_the_piecewise_linear_bed_values():
    x = np.linspace(0.0, 10.0, 11)
    # one front: φ = 3.3 - x is linear, so the zero is exact
    assert contact_points(x, 3.3 - x) == pytest.approx([3.3], abs=1e-14)
    # a blob ahead of the front: wet up to 2.5, dry, wet on (6.5, 8), dry; shuffled nodes
    # and duplicates (the ranks' shared nodes) change nothing; φ = 0 counts as wet
    f = np.array([1, 1, 0.5, -0.5, -1, -1, -0.5, 0.5, 0.0, -1, -1])
    pts = contact_points(x, f)
    assert pts == pytest.approx([2.5, 6.5, 8.0], abs=1e-14)
    o = np.r_[np.random.default_rng(1).permutation(11), 3, 7]
    assert contact_points(x[o], f[o]) == pytest.approx(pts, abs=1e-14)
    assert contact_points(x, np.ones(11)).size == 0


def test_time_average_of_snapshots():
    from continuum.physics.twophase import time_average
    x = np.linspace(-5.0, 5.0, 11)
    ts = [10.0, 20.0, 30.0, 40.0]
    # h = tanh profile + a wave of amplitude 0.1 at 4 phases: the mean is the profile exactly,
    # the std 0.1/sqrt(2)
    rows = [(t, xx, 0.5 * (1 - np.tanh(xx)) + 0.1 * np.sin(xx + k * np.pi / 2), 1.25)
            for k, t in enumerate(ts) for xx in x]
    t, xi, h, al = map(np.array, zip(*rows))
    r = time_average(t, xi, h, al, t_min=10.0)
    assert np.array_equal(r["times"], ts) and np.array_equal(r["xi"], x)
    assert np.max(np.abs(r["h_mean"] - 0.5 * (1 - np.tanh(x)))) < 1e-15
    assert np.max(np.abs(r["h_std"] - 0.1 / np.sqrt(2))) < 1e-15
    assert np.all(r["alpha_mean"] == 1.25)
    assert time_average(t, xi, h, al, t_min=25.0)["times"].tolist() == [30.0, 40.0]
    with pytest.raises(ValueError):
        time_average(t, xi, h, al, t_min=50.0)


def test_settling_of_a_front_relaxing_exponentially():
    # H = tanh front whose head moves towards its end state as e^{-t/τ} over ξ > 0 only: the
    # pairs' max |ΔH| is the exact amplitude change, at the head, and the body (ξ < 0) is still
    from continuum.physics.twophase import settling
    x = np.linspace(-10.0, 10.0, 401)
    ts = np.array([0.0, 10.0, 20.0, 40.0])
    tau, a = 10.0, 0.2
    bump = np.where(x > 0, np.exp(-((x - 3.0) ** 2)), 0.0)    # peak 1 at ξ = 3, a grid node

    def H(t):
        return 0.5 * (1 - np.tanh(x - 5.0)) + a * np.exp(-t / tau) * bump
    t, xi, h = (np.concatenate(v) for v in zip(*[(np.full(x.size, tt), x, H(tt)) for tt in ts]))
    r = settling(t, xi, h, regions=[("body", -10.0, 0.0), ("head", 0.0, 10.0)])
    assert [(p["t_a"], p["t_b"]) for p in r] == [(0, 10), (10, 20), (20, 40)]
    for p in r:
        exact = a * (np.exp(-p["t_a"] / tau) - np.exp(-p["t_b"] / tau))
        assert p["max_dH"] == pytest.approx(exact, rel=1e-12)
        assert p["xi"] == pytest.approx(3.0, abs=1e-12)
        assert p["rate"] == pytest.approx(exact / (p["t_b"] - p["t_a"]), rel=1e-12)
        assert p["body"] == 0.0 and p["head"] == pytest.approx(exact, rel=1e-12)
    assert r[0]["rate"] > r[1]["rate"] > r[2]["rate"]
    with pytest.raises(ValueError, match="at least 2"):
        settling(t[:x.size], xi[:x.size], h[:x.size])
    with pytest.raises(ValueError, match="other columns"):
        settling(t, np.where(t == 20.0, xi + 0.01, xi), h)


def test_time_average_aligned_at_half_removes_a_drift():
    # a front H = (1 - tanh(ξ - x0 - v t))/2 drifting at v = 0.1 through the frame, sampled on
    # fixed columns: the fixed-ξ mean smears it, the aligned mean is the shape itself (to the
    # linear interpolation's error, dx²/8 |H''| < 2e-3 at dx = 0.1), and the drift is v
    from continuum.physics.twophase import time_average
    x = np.linspace(-10.0, 10.0, 201)
    ts = np.array([10.0, 15.0, 20.0, 25.0, 30.0])
    v, x0 = 0.1, -1.0
    rows = [(t, xx, 0.5 * (1 - np.tanh(xx - x0 - v * t)), 1.2 + 0.1 * np.tanh(xx - x0 - v * t))
            for t in ts for xx in x]
    t, xi, h, al = map(np.array, zip(*rows))
    fixed = time_average(t, xi, h, al, t_min=10.0)
    r = time_average(t, xi, h, al, t_min=10.0, align=True)
    assert r["drift"] == pytest.approx(v, rel=1e-3)
    assert np.allclose(r["xi_half"], x0 + v * ts, atol=2e-3)
    shape = 0.5 * (1 - np.tanh(r["xi"]))
    inner = np.abs(r["xi"]) < 8.0
    assert np.max(np.abs(r["h_mean"] - shape)[inner]) < 2e-3
    assert np.max(r["h_std"][inner]) < 2e-3
    assert np.max(np.abs(fixed["h_mean"] - 0.5 * (1 - np.tanh(x - x0 - v * 20.0)))) > 0.02
    ok = inner & np.isfinite(r["alpha_mean"])
    assert ok.sum() > 100
    assert np.max(np.abs(r["alpha_mean"] - (1.2 + 0.1 * np.tanh(r["xi"])))[ok]) < 2e-3


def test_grid_mode_amplitude_of_a_sawtooth():
    from continuum.physics.twophase import grid_mode_amplitude
    x = np.linspace(-90.0, 0.0, 61)                 # cells of 1.5
    smooth = 1.0 - 0.05 * np.exp(x / 20.0)
    # the smooth part alone: its curvature times dx²/4 (0.05/400 * 2.25/4 at x = 0 at most)
    assert grid_mode_amplitude(x, smooth, -20.0) < 0.05 / 400 * 2.25 / 4 * 1.01
    saw = smooth + 0.03 * (-1.0) ** np.arange(x.size)
    assert grid_mode_amplitude(x[::-1], saw[::-1], -20.0) == pytest.approx(0.03, abs=1e-4)
    assert grid_mode_amplitude(x, saw, -89.0) == 0.0      # fewer than 3 columns


def test_windowed_normal_flux_cancels_a_staircase_and_keeps_a_net_crossing():
    from continuum.physics.twophase import windowed_normal_flux
    # a contour of segments 0.05 long along ξ ∈ (0, 4): a staircase error alternating ±0.1 c
    # cancels in every bin of width 1; a net crossing of 0.003 c in ξ ∈ (2, 3) is kept as such
    xi = np.arange(0.025, 4.0, 0.05)
    ds = np.full(len(xi), 0.05)
    un = 0.1 * (-1.0) ** np.arange(len(xi)) + np.where((xi > 2) & (xi < 3), 0.003, 0.0)
    out = windowed_normal_flux(xi, un, ds, width=1.0)
    assert out["bins"].shape == (4, 3)
    assert np.allclose(out["bins"][:, 2], 1.0)
    assert out["max"] == pytest.approx(0.003, abs=1e-12) and out["xi"] == pytest.approx(2.525)
    # the length weighting: one long segment of 0.01 and four short ones of -0.04 balance
    w = windowed_normal_flux([0.1, 0.2, 0.3, 0.4, 0.5], [0.01, -0.04, -0.04, -0.04, -0.04],
                             [0.4, 0.025, 0.025, 0.025, 0.025])
    assert w["max"] == pytest.approx(0.0, abs=1e-15)
    # a contact point's zone is left out (the segments within the radius of (ξc, 0))
    e = windowed_normal_flux([0.0, 3.9, 3.95], [0.001, 0.5, 0.5], [0.1, 0.05, 0.05],
                             z=[0.9, 0.01, 0.02], exclude=[4.0], radius=0.2)
    assert e["max"] == pytest.approx(0.001) and len(e["bins"]) == 1


def test_capsule_flow_is_divergence_free_and_tangent_to_every_level_set_of_the_distance():
    geo, U = (-5.0, 2.0, 0.75, 0.4), 0.47
    # (off the lines x = x1, x2, where the second derivatives jump and a difference across reads it)
    x, z = np.meshgrid(np.linspace(-7.013, 4.01, 221), np.linspace(0.01, 1.49, 75))
    h = 1e-6
    u, w = capsule_flow(x, z, *geo, U)
    div = (capsule_flow(x + h, z, *geo, U)[0] - capsule_flow(x - h, z, *geo, U)[0]
           + capsule_flow(x, z + h, *geo, U)[1] - capsule_flow(x, z - h, *geo, U)[1]) / (2 * h)
    gx = (capsule_distance(x + h, z, *geo) - capsule_distance(x - h, z, *geo)) / (2 * h)
    gz = (capsule_distance(x, z + h, *geo) - capsule_distance(x, z - h, *geo)) / (2 * h)
    assert np.abs(div).max() < 1e-7 * U and np.abs(u * gx + w * gz).max() < 1e-7 * U
    # on the boundary (d = 0): speed U, the top towards +x and the bottom towards -x
    th = np.linspace(-np.pi / 2, np.pi / 2, 9)
    xb = np.r_[2.0 + 0.4 * np.cos(th), -5.0 - 0.4 * np.cos(th), -1.0, -1.0]
    zb = np.r_[0.75 + 0.4 * np.sin(th), 0.75 + 0.4 * np.sin(th), 1.15, 0.35]
    assert np.allclose(capsule_distance(xb, zb, *geo), 0.0, atol=1e-12)
    ub, wb = capsule_flow(xb, zb, *geo, U)
    assert np.allclose(np.hypot(ub, wb), U, rtol=1e-12)
    assert ub[-2] == pytest.approx(U) and ub[-1] == pytest.approx(-U)
    # at rest on the axis; far outside, decayed below 1e-3 U
    assert np.hypot(*capsule_flow(np.array([0.0]), np.array([0.75]), *geo, U)) < 1e-15
    assert np.hypot(*capsule_flow(np.array([-5.0 - 1.6]), np.array([0.75]), *geo, U)) < 1e-3 * U


def test_zero_contour_segments_have_the_positive_region_on_their_right():
    # random bilinear fields on rectangles, saddles included. Each segment is a chord of the
    # bilinear zero set, so the check is on the vertices: those right of the chord's line all
    # have f > 0, or those left of it all f < 0 (a saddle's segment cuts off one corner)
    rng = np.random.default_rng(3)
    x0, y0 = rng.uniform(-1, 1, (400, 2)).T
    hx, hy = rng.uniform(0.1, 0.5, (2, 400))
    xy = np.stack([np.c_[x0, y0], np.c_[x0 + hx, y0], np.c_[x0, y0 + hy], np.c_[x0 + hx, y0 + hy]], axis=1)
    f = rng.normal(size=(400, 4))
    n_checked = n_saddle = 0
    for k in range(400):
        segs = zero_contour(xy[k:k + 1], f[k:k + 1])
        n_saddle += len(segs) == 2
        for a, b in segs:
            d = b - a
            side = d[0] * (xy[k, :, 1] - a[1]) - d[1] * (xy[k, :, 0] - a[0])   # > 0: left
            right, left = side < 0.0, side > 0.0
            assert np.all(f[k][right] > 0.0) or np.all(f[k][left] < 0.0)
            n_checked += 1
    assert n_checked > 300 and n_saddle > 10


def test_wedge_flow_is_divergence_free_with_the_bed_and_the_surface_streamlines():
    a, xc, U = -2.0, 1.0, 0.47
    x, z = np.meshgrid(np.linspace(-3.013, 2.99, 151), np.linspace(0.0, 1.5, 61))
    h = 1e-6
    div = (wedge_flow(x + h, z, a, xc, U)[0] - wedge_flow(x - h, z, a, xc, U)[0]
           + wedge_flow(x, z + h, a, xc, U)[1] - wedge_flow(x, z - h, a, xc, U)[1]) / (2 * h)
    assert np.abs(div).max() < 1e-7
    xs = np.linspace(-2.99, 0.99, 200)
    H = wedge_height(xs, a, xc)
    u, w = wedge_flow(xs, H, a, xc, U)
    dH = (wedge_height(xs + h, a, xc) - wedge_height(xs - h, a, xc)) / (2 * h)
    assert np.abs(w - u * dH).max() < 1e-7           # tangent to z = H
    assert np.allclose(u, U * H) and np.all(wedge_flow(xs, 0.0 * xs, a, xc, U)[1] == 0.0)
    # the contact point is a stagnation point; ahead the air moves at 2 U z along the dry bed
    assert np.hypot(*wedge_flow(np.array([xc]), np.array([0.0]), a, xc, U)) == 0.0
    assert wedge_height(np.array([xc + 0.5]), a, xc)[0] == 0.0


def test_aligned_mean_shifts_each_snapshot_by_its_crossing():
    # two snapshots of f(ξ) = ξ² on the same columns, the second's H = 1/2 crossing 0.5 further
    # on: aligned, the second contributes f(ξ + 0.5), and the mean is exact where the shifted
    # columns overlap (linear interpolation of a quadratic: exact at the columns for a shift of
    # whole columns); at the ends the end values are extended
    from continuum.physics.twophase import aligned_mean
    xi = np.arange(-5.0, 5.01, 0.5)
    t = np.repeat([1.0, 2.0], xi.size)
    x2 = np.tile(xi, 2)
    f = np.concatenate([xi ** 2, (xi - 0.5) ** 2])
    m = aligned_mean(t, x2, f, [1.0, 2.0], [0.0, 0.5])
    assert np.allclose(m[:-1], xi[:-1] ** 2, atol=1e-14)
    assert m[-1] == pytest.approx(0.5 * (25.0 + 4.5 ** 2))
    with pytest.raises(ValueError, match="one crossing per time"):
        aligned_mean(t, x2, f, [1.0, 2.0], [0.0])


def test_shape_differences_of_two_fronts_by_band():
    # A = (1 - tanh ξ)/2; B the same shape shifted by 3 (the alignment takes it out) plus a bump
    # 0.01 e^{-(ξ-1)²/0.1} in B's own aligned frame, on other columns: the max |ΔH| is the bump's
    # height at ξ = 1 (H_a = 0.119, the toe band), the body's is the bump's tail there
    from continuum.physics.twophase import shape_differences
    xa = np.linspace(-10.0, 10.0, 2001)
    xb = np.linspace(-12.0, 12.0, 1601) + 3.0
    Ha = 0.5 * (1.0 - np.tanh(xa))
    bump = lambda x: 0.01 * np.exp(-(x - 1.0) ** 2 / 0.1)   # noqa: E731
    Hb = 0.5 * (1.0 - np.tanh(xb - 3.0)) + bump(xb - 3.0)
    r = shape_differences(xa, Ha, xb, Hb)
    assert r["shift"] == pytest.approx(-3.0, abs=1e-4)
    assert r["toe"]["max_dH"] == pytest.approx(0.01, rel=2e-3)
    assert r["toe"]["xi"] == pytest.approx(1.0, abs=0.02)
    assert r["toe"]["H_b"] - r["toe"]["H"] == pytest.approx(0.01, rel=2e-3)
    assert r["H_gt_0.1"]["max_dH"] == r["toe"]["max_dH"]
    # the body (0.3 <= H < 0.95, ξ <= 0.42) sees the bump's tail: 0.01 e^{-(0.42-1)²/0.1} at its edge
    x_edge = math.atanh(1.0 - 2 * 0.3)
    assert r["body"]["max_dH"] == pytest.approx(bump(x_edge), rel=0.05)
    assert r["H_gt_0.5"]["max_dH"] < 1e-4
    assert r["toe"]["rms_dH"] < r["toe"]["max_dH"]
    # a band no column falls in is reported, not dropped
    r2 = shape_differences(xa, Ha, xb, Hb, bands=(("none", 2.0, 3.0),))
    assert r2["none"]["columns"] == 0 and math.isnan(r2["none"]["max_dH"])


def test_front_track_of_a_ramp_that_moves_and_lengthens():
    # H a linear ramp from 1 to 0 of width w(t) = 10 + 0.2 t centred at x0 + v t: linear
    # interpolation is exact on it, so H = L at x0 + v t + w (1/2 - L) to round-off, the length
    # 0.2-0.8 is 0.6 w, and the speeds are v + 0.2 (1/2 - L) and 0.12
    from continuum.physics.twophase import front_track, track_rates
    x = np.linspace(-40.0, 40.0, 3201)
    ts = np.arange(0.0, 12.0)
    v, x0 = -0.3, 2.0

    def H(tt):
        return np.clip(0.5 - (x - x0 - v * tt) / (10.0 + 0.2 * tt), 0.0, 1.0)
    t, xi, h = (np.concatenate(a) for a in zip(*[(np.full(x.size, tt), x, H(tt)) for tt in ts]))
    tr = front_track(t, xi, h)
    assert [r["t"] for r in tr] == list(ts)
    for r in tr:
        w = 10.0 + 0.2 * r["t"]
        for lv in (0.8, 0.5, 0.2):
            assert r[f"xi_{lv:g}"] == pytest.approx(x0 + v * r["t"] + w * (0.5 - lv), abs=1e-9)
        assert r["length"] == pytest.approx(0.6 * w, abs=1e-9)
        # the tip is the last column with H > 0.02: within one column (0.025) of the exact one
        exact_tip = x0 + v * r["t"] + w * 0.48
        assert exact_tip - 0.025 <= r["tip"] <= exact_tip + 1e-9
    rates = track_rates(tr, last=10)
    assert (rates["t_first"], rates["t_last"]) == (2.0, 11.0)
    assert rates["xi_0.5"] == pytest.approx(v, abs=1e-9)
    assert rates["xi_0.8"] == pytest.approx(v - 0.06, abs=1e-9)
    assert rates["xi_0.2"] == pytest.approx(v + 0.06, abs=1e-9)
    assert rates["length"] == pytest.approx(0.12, abs=1e-9)
    assert rates["tip"] == pytest.approx(v + 0.2 * 0.48, abs=3e-3)
    assert rates["tip_from_half"] == pytest.approx(0.2 * 0.48, abs=3e-3)
    # a snapshot without a front (all wet) gives NaN for it and is left out of the speeds
    h_flat = np.where(t == 11.0, 1.0, h)
    tr2 = front_track(t, xi, h_flat)
    assert np.isnan(tr2[-1]["xi_0.5"]) and np.isnan(tr2[-1]["length"])
    assert track_rates(tr2, last=10)["xi_0.5"] == pytest.approx(v, abs=1e-9)
    with pytest.raises(ValueError, match="at least 2"):
        track_rates(tr[:1])


def test_column_volume_of_cell_averages_on_graded_columns_is_exact():
    # columns graded by 1.1 from -30 to 12; h the cell averages of f = 1 + sin ξ / (2 + ξ²):
    # Σ h Δξ is ∫ f over the domain to round-off, from the midpoints and the first edge alone
    from continuum.physics.twophase import column_edges, column_volume, volume_track
    w = 0.05 * 1.1 ** np.arange(40)
    e = np.concatenate([[-30.0], -30.0 + np.cumsum(w)])
    from scipy.integrate import quad
    f = lambda x: 1.0 + np.sin(x) / (2.0 + x * x)
    avg = np.array([quad(f, a, b, epsabs=1e-14)[0] / (b - a) for a, b in zip(e[:-1], e[1:])])
    mid = 0.5 * (e[1:] + e[:-1])
    np.testing.assert_allclose(column_edges(mid, -30.0), e, rtol=0, atol=1e-12)
    assert column_volume(mid, avg, -30.0) == pytest.approx(quad(f, e[0], e[-1], epsabs=1e-14)[0], rel=1e-13)
    # midpoints in any order
    o = np.random.default_rng(1).permutation(mid.size)
    assert column_volume(mid[o], avg[o], -30.0) == pytest.approx(column_volume(mid, avg, -30.0), rel=1e-14)
    # a first edge past the first midpoint: refused, naming it
    with pytest.raises(ValueError, match="x_first = -29.9"):
        column_edges(mid, -29.9)
    # the track of a volume falling at 2.5e-3 per unit time (the Fr 2 front's loss)
    t = np.repeat([100.0, 101.0, 103.0], mid.size)
    hh = np.concatenate([avg, avg, avg]) - 2.5e-3 * (t - 100.0) / (e[-1] - e[0])
    vt = volume_track(t, np.tile(mid, 3), hh, -30.0, last=2)
    assert vt["rate_all"] == pytest.approx(-2.5e-3, rel=1e-9) and vt["rate_last"] == pytest.approx(-2.5e-3, rel=1e-9)
    assert vt["t_first_last"] == 101.0


def test_binned_differences_take_the_largest_difference_in_each_bin():
    # bins at multiples of the width; a column on an edge belongs to the bin it opens; empty
    # bins are left out; a width that is not positive is refused in one line
    from continuum.physics.twophase import binned_differences
    xi = np.array([-20.0, -15.0, -10.0, -9.5, 3.0, 9.999])
    ha = np.array([1.0, 1.0, 0.9, 0.8, 0.5, 0.1])
    hb = ha + np.array([1e-3, -4e-3, 2e-3, -1e-2, 0.0, 0.3])
    r = binned_differences(xi, ha, hb, 10.0)
    assert [b[:2] for b in r] == [[-20.0, -10.0], [-10.0, 0.0], [0.0, 10.0]]
    assert [b[3] for b in r] == [2, 2, 2]
    assert r[0][2] == pytest.approx(4e-3) and r[1][2] == pytest.approx(1e-2) and r[2][2] == pytest.approx(0.3)
    with pytest.raises(ValueError, match=r"bins = 0: valid range is \(0, inf\) h_inf"):
        binned_differences(xi, ha, hb, 0.0)


def test_packet_flow_is_divergence_free_carries_its_surface_exactly_and_not_through_the_bed():
    """`packet_flow` (the frozen travelling-wave check): ∇·u = 0, the surface z_s = 1/(1 - η(x - Ct))
    material (∂t z_s + u ∂x z_s = w there), w = 0 on the bed, and where η = 0 the layer's
    profile (measured 3e-11, 1e-11 and 0 by central differences)."""
    P = dict(amplitude=0.05, k=1.3, speed=0.8, x0=-3.0, width=4.0)
    prof = lambda z: np.where(z < 1, (5 / 3) * (1 - np.clip(1 - z, 0, None) ** 1.5), 5 / 3) - 1.0  # noqa: E731
    rng = np.random.default_rng(0)
    x, z, t, h = rng.uniform(-10, 5, 50), rng.uniform(0.05, 1.4, 50), 1.7, 1e-5

    def f(x, z, t):
        return packet_flow(x, z, t, *P.values(), profile=prof)

    div = (f(x + h, z, t)[0] - f(x - h, z, t)[0] + f(x, z + h, t)[1] - f(x, z - h, t)[1]) / (2 * h)
    assert np.abs(div).max() < 1e-9
    zs = packet_surface(x, t, *P.values())
    u, w = f(x, zs, t)
    dzt = (packet_surface(x, t + h, *P.values()) - packet_surface(x, t - h, *P.values())) / (2 * h)
    dzx = (packet_surface(x + h, t, *P.values()) - packet_surface(x - h, t, *P.values())) / (2 * h)
    assert np.abs(dzt + u * dzx - w).max() < 1e-9
    assert np.abs(f(x, 0 * x, t)[1]).max() == 0.0
    far = np.array([-60.0, 40.0])                     # η = 0 there: the flat layer's profile
    assert np.abs(packet_height(far, t, *P.values())[0]).max() < 1e-30
    assert np.allclose(f(far, np.array([0.5, 0.9]), t)[0], prof(np.array([0.5, 0.9])), atol=1e-14)


@pytest.mark.parametrize("r", [0.25, 0.5, 1.0, 2.0])
def test_contour_gain_is_the_linear_crossing_of_a_displaced_sampled_logistic(r):
    """`contour_gain` against the crossing computed directly: nodes at z = j h, the logistic
    of width ε = r h centred at δ = ±1e-6 h, the ψ = 1/2 crossing of the linear interpolant."""
    zs = np.arange(-6, 7, dtype=float)
    for d in (1e-6, -1e-6):
        psi = 1.0 / (1.0 + np.exp((zs - d) / r))
        j = np.nonzero((psi[:-1] - 0.5) * (psi[1:] - 0.5) <= 0)[0][0]
        zc = zs[j] + (psi[j] - 0.5) / (psi[j] - psi[j + 1])
        assert zc / d == pytest.approx(contour_gain(r), rel=1e-5)
    assert contour_gain(0.5) == pytest.approx(1.3130, abs=1e-4)
    assert contour_gain(r) > contour_gain(2 * r) > 1.0
    # off the row: continuous at 0, below 1 mid-row (0.851 at ε = h/2), and 1 on average over
    # the offsets, since the crossing gains one row per row
    offsets = np.linspace(0.0, 1.0, 401)[:-1]
    g = np.array([contour_gain(r, f) for f in offsets])
    assert g.mean() == pytest.approx(1.0, abs=1e-5)
    assert contour_gain(r, 1e-4) == pytest.approx(contour_gain(r), rel=1e-3)
    assert g.min() == pytest.approx(contour_gain(r, 0.5), rel=1e-9)
    assert g.min() < 1.0 < g.max()
    with pytest.raises(ParameterError, match="eps_over_row"):
        contour_gain(0.0)
    with pytest.raises(ParameterError, match="offset"):
        contour_gain(0.5, 1.0)
