r"""Two-phase μ(I) front on a fixed mesh in the front's frame: grains under a light fluid, level set.

The alternative the moving-layer issue names for the seed's regime (Fr ≳ 1), where a surface
mesh cannot carry the nose and where a precursor film forces a hydraulic jump at the toe
(docs/front.md): the bed ahead of the front is dry, and the grain region is {φ > 0} for a level
set φ advected by the flow.

Nondimensional (scales of `FrontCase.scales`: h∞, sqrt(g h∞), ρ_b g h∞). In the frame
ξ = x - c t, on the rectangle Ω = (ξ0, ξ1) × (0, Z):

    ρ(φ) (∂u/∂t + (u·∇)u) = -∇p + ∇·(2 η D) + ρ(φ) ĝ,   ∇·u = 0,
    ρ(φ) = r + (1 - r) H(φ),   η = (1 - H) η_a + H(φ) μ(I) p₊ / |γ̇|_ε,                  (1)
    ∂φ/∂t + u·∇φ = 0,                                                             (2)

with H the smoothed Heaviside of half-width w cells (``ls_width``), r = ρ_a/ρ_b and η_a the
light fluid's density ratio and viscosity (``rho_ratio``, ``eta_air``): the light fluid stands
for the air and its effect on the grains is measured (Bagnold under air, tests). The μ(I) part
is `flow.rheofields`, the same expressions as the single-phase solver. Velocity Q2; pressure
P1 discontinuous on each quadrilateral (Q2–P1disc, ``pressure``, the default: ∫_K ∇·u = 0 on
every cell) or Q1 (Taylor–Hood, whose cells the interface crosses, where η jumps by 1e3, keep
cell means of ∇·u up to 0.8 c/h∞, which set the body's flow through the contour: docs/front.md,
"Mass cell by cell").

Boundaries: the rough bed moves at -c (no slip in the lab frame), the top z = Z is open,
ahead (ξ1) the air enters at -c (at rest in the lab); upstream (ξ0) the grains (z ≤ 1) bring the
Bagnold profile minus c (depth h∞), the air above leaves through an open boundary loaded with
its hydrostatic pressure. With a dry bed the steady front needs zero net grain flux, so
c = ū (the Bagnold mean velocity of the regularised law at h∞): no parameter to choose.

Level set: Q1, SUPG, Crank–Nicolson, weak inflow values (h∞ - z upstream, air ahead);
geometric re-initialisation every ``reinit_every`` steps (distance to the zero contour,
marching squares on the quadrilaterals, segments gathered on every rank), then a global volume
correction (a uniform shift of φ to the grain volume the boundary fluxes give; the shift is
reported). The contact line: with no slip and a material interface the contact point would
move with the bed (at -c), so the bed is free-slip within ``slip_zone`` = ℓ of the interface
(φ < ℓ on the bed) and no-slip (a penalty) beyond; ℓ is a model parameter, a few grain
diameters (docs/front.md, "A slip zone at the contact line"). In the zone the grains may instead
slide with Coulomb friction μ_b p₊ (``slip_friction``): with μ_b > tan θ a thin sheet there
cannot run away (it creeps at u_s = ε s/sqrt(1 - s²), s = tan θ/μ_b, tested on a flat layer).
With friction, the nose overruns light fluid and rides on it (measured); ``air_escape`` = k lets
light fluid lying under grains leave, ∇·u = -k (1 - H) there (the air escaping through the
pores; the grains' volume is untouched).

Conservative interface (``interface = "conservative"``, Olsson & Kreiss 2005, Olsson, Kreiss &
Zahedi 2007): the transported field is the grain fraction ψ ∈ [0, 1] (Q1), advected in
conservation form

    ∂ψ/∂t + ∇·(ψ u) = 0,                                                          (2c)

Crank–Nicolson, SUPG, upwind boundary fluxes (ψ out where u·n > 0, the inflow value where
u·n < 0: upstream 1 below z = 1 and 0 above, so that the grains carried in are the Bagnold
inflow's exactly, ``inflow_psi``; the level set's volume bookkeeping counts the same, ∫u·n below
z = 1 there, instead of H(φ)'s tails). Summed over the test functions (a partition of unity) the discrete (2c) is
d/dt ∫ψ = -∮ ψ̂ u·n exactly, whatever ∇·u is: the grain volume changes by the boundary fluxes
only, to round-off, with no correction. After each step ψ is sharpened by ``cls_steps``
pseudo-time steps Δτ of

    ∂ψ/∂τ + ∇·(ψ (1 - ψ) n) = ∇·(ε (∇ψ·n) n),   n = ∇φ/|∇φ|,                      (C)

backward Euler with ψ(1 - ψ) ≈ ψ^{k+1} (1 - ψ^k), zero flux through ∂Ω: also conservative to
round-off. Its steady state across a flat interface is ψ = 1/(1 + exp(-φ/ε))
(`physics.twophase.cls_profile`). ε = ``cls_eps`` × the cell's size along n,
sqrt((n_x Δx)² + (n_z Δz)²), so that the profile spans the same number of cells whatever the
interface's orientation (cells are 0.25 × 0.1 h∞ in the front); or, with ``cls_eps_abs``, one
ε in h∞ everywhere. A cell-based ε jumps where the cells do (at z = bed_layer the rows halve),
and there the contour of the balanced (2c)–(C) moves through the flow: |u·n| = 0.13 c at
z = 0.31 in the settled Fr = 0.5 front (measured, docs/front.md); a fixed ε has no such jump but
must span ~0.5 cell along n wherever the interface lies. φ is then only geometry: the
signed distance to the ψ = 1/2 contour (the same marching squares), recomputed after each step,
for n, the slip zone, the contact points and H(φ) in ρ and η (`grain_fraction`); it is never fed
back into ψ. The grain volume the flow sees, ∫H(φ), differs from the conserved ∫ψ by the
contour's curvature terms and by ψ shed into the light fluid beyond cls_band (`mist`); both
are reported.

The column budget (`column_budget`): χ_i = 1 on the Q1 nodes up to ξ_i and 0 beyond is a test
function, so the step's equations tested with it are the exact balance of the grains upstream of
column i: storage + boundary fluxes + the column means of ψ̂u_ξ (the grains' flux), of SUPG's and
of the compression's fluxes = 0 (to round-off). The column-flux criterion is on the grains' flux.

Depth-averaged quantities of the simulation: column depth h(ξ) = ∫ H(φ) dz, flux
q(ξ) = ∫ H(φ) u dz, lab-frame shape factor α(ξ) = h ∫H (u + c)² dz / (∫H (u + c) dz)².
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

from continuum.errors import ParameterError, SolveError, require_positive
from continuum.fem import compat, flow
from continuum.fem.probes import Probe, gauss_line
from continuum.fem.solver import NewtonSolver, SolverOptions
from continuum.front_case import FrontCase
from continuum.physics import bagnold
from continuum.physics.twophase import (cls_profile, contact_points, distance_to_segments, graded_nodes,
                                        graded_rows, mist_return_shifts, refine_window, top_rows, zero_contour)
from continuum.physics.twophase import heaviside as heaviside_np


# the largest inflow forcing amplitude (`TwoPhaseSettings.inflow_wave`): the check is linear
INFLOW_WAVE_MAX = 0.1

# the default height: with `TwoPhaseSettings.top_growth` the rows above it are graded, those
# below are the default mesh's (the stored runs')
TOP_GRADED_FROM = 1.5


@dataclass(frozen=True)
class TwoPhaseSettings:
    """Numerical settings of the two-phase front (lengths in h∞, times in h∞/sqrt(g h∞))."""

    length_up: float = 40.0     # upstream of the initial H = 1/2 point
    length_down: float = 6.0    # downstream of it
    height: float = 1.5         # Z
    top_growth: float | None = None   # rows above z = TOP_GRADED_FROM grow by this factor per row
                                # up to Z (`top_rows`; None: uniform 1/nz to Z): a taller light-fluid
                                # layer at a few rows' cost, the mesh below kept (so that a remap
                                # keeps the old nodes)
    dx_front: float = 0.25
    dx_max: float = 1.0
    refine_up: float = 8.0      # the uniform dx_front region extends this far behind H = 1/2
    refine_window: tuple | None = None   # (ξ_a, ξ_b): a window of columns dx_window wide (the
                                # contact point's), graded into dx_front at 8% per cell; None: off
    dx_window: float = 0.0625
    nz: int = 10                # cells per h∞ vertically
    rho_ratio: float = 0.01
    eta_air: float = 1e-3
    ls_width: float = 1.0       # half-width of H in cells (dz units)
    reinit_every: int = 5
    reinit_keep_contact: float = 0.0   # r (h∞): the re-initialisation leaves φ unchanged within r
                                # of the bed's contact points (0: everywhere re-initialised); the
                                # re-initialisation at the contact corner is the measured source of
                                # the grain sink and of the pinned tip (docs/front.md)
    phi_cap: float = 0.5        # the level set is the distance truncated at ±phi_cap (h∞)
    contact_slip: float = 0.0   # δ_cl in bed rows: the level set moves with u(ξ, δ_cl) below δ_cl
                                # (the earlier level-set-only contact line; 0: the flow's u)
    slip_zone: float = 0.125    # ℓ (h∞): the bed is free-slip where it lies within ℓ of the
                                # interface (φ < ℓ at the bed), no-slip beyond; 0: no slip everywhere
    slip_friction: float | None = 0.0    # μ_b: in the zone the grains slide with Coulomb
                                # friction μ_b p₊ (0: free slip, which lets a sheet thinner than ℓ
                                # run away; None: μ0 + Δμ, the law's bound, which lets air be
                                # trapped under the nose at Fr = 2: both measured, docs/front.md)
    slip_ramp: bool = False     # the bed's speed is prescribed instead: -c R(φ), R = 0 in the air
                                # and at the contact point, 1 from φ = ℓ on (a penalty), so that
                                # the contact point is a stagnation point of the front-frame flow
                                # (measured at Fr 0.5: a foot then spreads ahead at 0.2 c, moved
                                # by (C) alone; rejected, docs/front.md)
    slip_eps: float = 0.05      # regularisation of the sliding direction |u + c|_ε (sqrt(g h∞));
                                # 0.01 stalls Newton at μ_b = 0.76 (measured)
    bed_penalty: float = 1e4    # β of the no-slip penalty (u + c) where slip_zone > 0 (slip ~
                                # τ/β ≈ 5e-5; 1e6 puts the residual's round-off floor above atol)
    air_escape: float = 0.0     # k: the light fluid lying under grains (same column, below
                                # escape_height) leaves at the rate k (∇·u = -k there): the air
                                # escapes through the pores instead of lubricating the nose
    escape_height: float = 0.3
    bed_refine: int = 2         # split the rows below bed_layer into this many (1: uniform)
    bed_layer: float = 0.3
    bed_growth: float | None = None   # the rows above bed_layer grow by this factor per row up
                                # to 1/nz (None: they jump from 1/(nz bed_refine) to 1/nz, and a
                                # cell-based ε with them; measured: |u·n| = 0.13–0.19 c there)
    volume_correction: bool = True   # shift φ at each re-initialisation to the grain volume
                                     # the boundary fluxes give (the defect is reported)
    initial_alpha: float = 1.0  # initial shape: the seed's front with this α (1: finite tip)
    initial_cut: float = 0.0    # the initial front cut to a dry bed where H < this (a step of
                                # that height at its tip): α > 1 fronts have an exponential
                                # tail thinner than any cell, the settled dry-bed fronts a
                                # raised toe (0: the whole shape, the tip where H = 1e-3)
    quadrature_degree: int = 4
    interface: str = "levelset"  # "conservative": the grain fraction ψ transported in
                                 # conservation form and sharpened by (C) (module docstring)
    cls_eps: float = 0.5         # ε of (C) in cells along the normal
    cls_eps_abs: float | None = None   # ε of (C) in h∞, the same everywhere (None: cls_eps cells)
    inflow_psi: str = "sharp"    # the grain fraction of the inflow, in the conservative
                                 # transport's inflow value and in the level set's volume
                                 # bookkeeping: "sharp", 1 below z = 1 and 0 above, so that the
                                 # grains' inflow is the Bagnold flux whatever the light fluid does
                                 # there; "tanh", the interface's own profile (ψ's tanh, H(φ)) on
                                 # the whole inflow, whose tails the light fluid's and the grains'
                                 # velocities carry (a grain source of 1.35e-3 h∞ sqrt(g h∞) at
                                 # Fr 0.5, a sink of 4.3e-3 at Fr 2: measured)
    cls_rate: float = 1.0        # pseudo-time of (C) per unit time: Δτ = cls_rate dt per step
    cls_steps: int = 1           # compression steps after each flow step
    cls_bed: float = 0.0         # (C) is faded out below this height (h∞; 0: everywhere on)
    cls_band: float = 0.5        # (C) acts within this distance of the ψ = 1/2 contour (h∞):
                                 # ψ farther out (a mist shed by the nose) is only advected
    mist_return: bool = False    # the mist (ψ farther than phi_cap into the light fluid) put back
                                 # on the interface each step, volume for volume (`return_mist`):
                                 # at Fr 2 and 3 it rises from the contact point with the light
                                 # fluid and leaves by the top (docs/front.md, "Where the Fr 2 and
                                 # Fr 3 fronts' grains go")
    mist_droplets: bool = False  # with mist_return: the grains (ψ ≥ 1/2) detached from the body (a
                                 # connected patch of nodes touching neither the inflow column nor
                                 # the bed, `detached_patches`) are mist too: at Fr 2 the rising
                                 # sheet carries such droplets out by the top
    mist_reach: float | None = None   # with mist_return: the mist goes back to the band within
                                 # this distance along ξ of its column (h∞, `mist_return_shifts`);
                                 # None: to the whole band, uniformly
    pressure: str = "discontinuous"   # Q2-P1disc, so that ∫_K ∇·u = 0 on every cell (the
                                 # constants are in the pressure space); "continuous": Taylor-Hood
                                 # Q2-Q1, whose cells the interface crosses have cell-mean ∇·u up
                                 # to 0.8 c/h∞ (measured, docs/front.md "Mass cell by cell")
    grad_div: float = 0.0        # γ of a grad-div term γ (∇·u - D)(∇·v) in the momentum equation
                                 # (ρ sqrt(g h∞³) units; D the air escape's divergence): Taylor-Hood
                                 # keeps ∇·u = 0 only weakly, and in the cells the interface
                                 # crosses, where η jumps by 1e3, ∇·u is O(1) pointwise
    contour: str = "linear"      # the conservative interface's surface: "linear", the ψ = 1/2 contour
                                 # of ψ's Q1 interpolant; "logit", that of ln(ψ/(1 - ψ)), the
                                 # equilibrium profile's distance, so that the contour is the
                                 # profile's centre within a row. The linear one moves 1.2-1.3
                                 # times as far as the grain volume when a flat surface on a row of
                                 # nodes is displaced (docs/layer_stability.md §12); "blend",
                                 # that of (1 - β) 4 (ψ - 1/2) + β ln(ψ/(1 - ψ)), β = contour_blend
    contour_blend: float = 0.68  # β of the "blend" contour: 0.68 moves the contour as far as the
                                 # grain volume on a flat surface at a row (gain 1.0005 measured; the
                                 # linear contour 1.23, the logit one 0.92); off the rows untested
    inflow_wave: tuple = ()      # ((a, ω), ...): the inflow's lab-frame velocity times
                                 # 1 + Σ a sin(ω t) (ψ's inflow, the depth, kept): a flux forcing
                                 # at the frequencies ω (sqrt(g h∞)/h∞) whose spatial response
                                 # is checked against `layer_stability.spatial_k`
                                 # (validation/forced_waves.py); (): the steady inflow

    def __post_init__(self):
        for name in ("length_up", "length_down", "height", "dx_front", "dx_max", "refine_up",
                     "rho_ratio", "eta_air", "ls_width"):
            require_positive(name, getattr(self, name))
        if self.height <= 1.0:
            raise ParameterError("height", self.height, "(1, inf) h_inf", "the air layer must cover the flow")
        if self.dx_front > self.dx_max:
            raise ParameterError("dx_front", self.dx_front, f"(0, dx_max = {self.dx_max:g}]")
        if self.slip_zone < 0 or 1.5 * self.slip_zone >= self.phi_cap:
            # the no-slip weight H(φ - ℓ, ℓ/2) must reach 1 below the truncated distance
            raise ParameterError("slip_zone", self.slip_zone,
                                 f"[0, phi_cap/1.5 = {self.phi_cap / 1.5:g}) h_inf")
        if self.refine_window is not None:
            a, b = (float(v) for v in self.refine_window)
            if not (-self.length_up < a < b < self.length_down):
                raise ParameterError("refine_window", f"{a:g} {b:g}",
                                     f"a < b within (-length_up, length_down) = "
                                     f"({-self.length_up:g}, {self.length_down:g}) h_inf")
            if not 0.0 < self.dx_window <= self.dx_front:
                raise ParameterError("dx_window", self.dx_window, f"(0, dx_front = {self.dx_front:g}] h_inf")
        if self.bed_growth is not None and not 1.0 < self.bed_growth <= 2.0:
            raise ParameterError("bed_growth", self.bed_growth, "(1, 2]")
        require_positive("bed_penalty", self.bed_penalty)
        require_positive("slip_eps", self.slip_eps)
        require_positive("escape_height", self.escape_height)
        if not self.air_escape >= 0:
            raise ParameterError("air_escape", self.air_escape, "[0, inf)")
        if self.slip_friction is not None and not self.slip_friction >= 0:
            raise ParameterError("slip_friction", self.slip_friction, "[0, inf)")
        if self.slip_ramp and self.slip_zone == 0:
            raise ParameterError("slip_zone", self.slip_zone,
                                 f"(0, phi_cap/1.5 = {self.phi_cap / 1.5:g}) h_inf with slip_ramp")
        if self.slip_ramp and self.slip_friction != 0:
            raise ParameterError("slip_friction", self.slip_friction,
                                 "0 with slip_ramp (the zone's bed speed is prescribed)")
        if not (self.reinit_keep_contact >= 0 and math.isfinite(self.reinit_keep_contact)):
            raise ParameterError("reinit_keep_contact", self.reinit_keep_contact, "[0, inf) h_inf")
        if self.contour not in ("linear", "logit", "blend"):
            raise ParameterError("contour", self.contour, "linear, logit or blend")
        if not (isinstance(self.contour_blend, (int, float)) and 0.0 <= self.contour_blend <= 1.0):
            raise ParameterError("contour_blend", self.contour_blend, "[0, 1]")
        if self.interface not in ("levelset", "conservative"):
            raise ParameterError("interface", self.interface, "levelset or conservative")
        if self.inflow_psi not in ("sharp", "tanh"):
            raise ParameterError("inflow_psi", self.inflow_psi, "sharp or tanh")
        require_positive("cls_eps", self.cls_eps)
        if self.pressure not in ("continuous", "discontinuous"):
            raise ParameterError("pressure", self.pressure, "continuous or discontinuous")
        if not (self.grad_div >= 0 and math.isfinite(self.grad_div)):
            raise ParameterError("grad_div", self.grad_div, "[0, inf)")
        if self.cls_eps_abs is not None:
            require_positive("cls_eps_abs", self.cls_eps_abs)
        require_positive("cls_rate", self.cls_rate)
        if self.interface == "conservative" and not (self.cls_band >= self.phi_cap
                                                      and math.isfinite(self.cls_band)):
            raise ParameterError("cls_band", self.cls_band, f"[phi_cap = {self.phi_cap:g}, inf) h_inf")
        if not (self.cls_bed >= 0 and math.isfinite(self.cls_bed)):
            raise ParameterError("cls_bed", self.cls_bed, "[0, inf) h_inf")
        if self.mist_reach is not None and not (self.mist_return and self.mist_reach > 0
                                                 and math.isfinite(self.mist_reach)):
            raise ParameterError("mist_reach", self.mist_reach, "(0, inf) h_inf, with mist_return")
        if self.mist_droplets and not self.mist_return:
            raise ParameterError("mist_droplets", self.mist_droplets, "false without mist_return")
        if self.mist_return and self.interface != "conservative":
            raise ParameterError("mist_return", self.mist_return, "false with the level set (ψ is the "
                                 "conservative interface's)")
        if self.interface == "conservative" and self.reinit_keep_contact > 0:
            raise ParameterError("reinit_keep_contact", self.reinit_keep_contact,
                                 "0 with the conservative interface (ψ is never re-initialised)")
        if not (1.0 <= self.initial_alpha <= 2.0):
            raise ParameterError("initial_alpha", self.initial_alpha, "[1, 2] (the seed's fronts)")
        if not (0.0 <= self.initial_cut < 0.5):
            raise ParameterError("initial_cut", self.initial_cut, "[0, 0.5) (H; the front is aligned at H = 1/2)")
        for pair in self.inflow_wave:
            a, w = (float(v) for v in pair)
            if not 0.0 < a <= INFLOW_WAVE_MAX:
                raise ParameterError("inflow_wave", f"{a:g}:{w:g}", f"amplitudes in (0, {INFLOW_WAVE_MAX:g}]")
            if not (w > 0 and math.isfinite(w)):
                raise ParameterError("inflow_wave", f"{a:g}:{w:g}", "frequencies in (0, inf) sqrt(g h_inf)/h_inf")
        if sum(float(p[0]) for p in self.inflow_wave) > INFLOW_WAVE_MAX:
            raise ParameterError("inflow_wave", ",".join(f"{float(a):g}:{float(w):g}" for a, w in self.inflow_wave),
                                 f"amplitudes summing to (0, {INFLOW_WAVE_MAX:g}] (a linear forcing)")
        for name, lo in (("nz", 2), ("reinit_every", 1), ("quadrature_degree", 1), ("bed_refine", 1),
                         ("cls_steps", 0)):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo:
                raise ParameterError(name, v, f"integers >= {lo}")
        if self.top_growth is not None:
            if not 1.0 < self.top_growth <= 2.0:
                raise ParameterError("top_growth", self.top_growth, "(1, 2]")
            if not self.height > TOP_GRADED_FROM + 1.0 / self.nz:
                raise ParameterError("height", self.height, f"({TOP_GRADED_FROM:g} + 1/nz = "
                                     f"{TOP_GRADED_FROM + 1.0 / self.nz:g}, inf) h_inf with top_growth")


def heaviside(phi, w):
    """Smoothed Heaviside: 0 for φ < -w, 1 for φ > w, (1 + φ/w + sin(πφ/w)/π)/2 between."""
    s = 0.5 * (1.0 + phi / w + ufl.sin(math.pi * phi / w) / math.pi)
    return ufl.conditional(ufl.lt(phi, -w), 0.0, ufl.conditional(ufl.gt(phi, w), 1.0, s))


def heaviside_integral(s, w):
    """G(s) = ∫_{-w}^{s} H in UFL (`continuum.physics.twophase.heaviside_integral`)."""
    mid = 0.5 * ((s + w) + (s * s - w * w) / (2.0 * w) - (w / math.pi**2) * (ufl.cos(math.pi * s / w) + 1.0))
    return ufl.conditional(ufl.lt(s, -w), 0.0, ufl.conditional(ufl.gt(s, w), s, mid))


class TwoPhaseFront:
    """Mesh, forms, solvers and diagnostics of the two-phase front of one `FrontCase`."""

    def __init__(self, case: FrontCase, settings: TwoPhaseSettings | None = None,
                 comm=MPI.COMM_WORLD, options: SolverOptions | None = None,
                 layer: bool = False):
        self.case, self.s, self.comm = case, settings or TwoPhaseSettings(), comm
        self.layer = layer
        self.V_forced = 0.0       # the forced inflow's grains (`mass_error`)
        # the front's inflow value is sharp (the layer's ends, lab frame, are one boundary over
        # the whole height: the profile there)
        s = self.s
        self.sharp_inflow = s.inflow_psi == "sharp" and not layer
        self.theta = case.theta
        self.d_over_h = case.d / case.h
        self.rheo = case.rheo
        self.slip_friction = s.slip_friction if s.slip_friction is not None else self.rheo.mu_max
        if not math.isfinite(self.slip_friction):
            raise ParameterError("slip_friction", s.slip_friction,
                                 "[0, inf): give it for a law with no upper bound (linear)")
        # c = ū of the regularised law is the exact steady speed with a dry bed; ū here is the
        # exact one (ε = 1e-5 changes it by < 1e-6 relative, measured by the layer issue)
        self.c = bagnold.mean_velocity(1.0, self.theta, self.d_over_h, self.rheo, case.phi, g=1.0)
        self.theory0 = case.theory(s.initial_alpha)
        xs = graded_nodes(-s.length_up, -s.refine_up, s.length_down, s.dx_front, s.dx_max)
        if s.refine_window is not None:
            xs = refine_window(xs, *(float(v) for v in s.refine_window), s.dx_window)
        if layer:   # the verification layer (lab frame, uniform cells over [0, length_down])
            self.c = 0.0
            xs = np.linspace(0.0, s.length_down, int(round(s.length_down / s.dx_front)) + 1)
        if s.top_growth is None:
            zs = np.linspace(0.0, s.height, int(round(s.height * s.nz)) + 1)
        else:
            zs = np.concatenate([np.linspace(0.0, TOP_GRADED_FROM, int(round(TOP_GRADED_FROM * s.nz)) + 1),
                                 top_rows(TOP_GRADED_FROM, s.height, 1.0 / s.nz, s.top_growth)[1:]])
        nzc = len(zs) - 1
        if s.bed_refine > 1:   # rows below bed_layer split into bed_refine (the thin nose)
            nb = int(round(s.bed_layer * s.nz))
            fine = np.linspace(0.0, zs[nb], nb * s.bed_refine + 1)
            if s.bed_growth is None:
                zs = np.concatenate([fine, zs[nb + 1:]])
            else:
                # graded up to z = 1 at most, so that z = 1 stays a row (the inflow splits there;
                # grading through it moved that node to 1.009 at bed_refine 4, growth 1.1, and
                # left the inflow facet across z = 1 in neither part: a grain sink, measured)
                try:
                    graded = graded_rows(zs[nb], 1.0, fine[1], 1.0 / s.nz, s.bed_growth)
                except ValueError:
                    raise ParameterError("bed_growth", s.bed_growth, "(1, 2], large enough that the rows grow "
                                         f"from {fine[1]:g} to 1/nz = {1.0 / s.nz:g} below z = 1 h_inf") from None
                zs = np.concatenate([fine, graded[1:], zs[zs > 1.0 + 1e-12]])
            nzc = len(zs) - 1
        if not np.isclose(zs, 1.0, atol=1e-12).any():
            # the inflow's facets split at z = 1 into the grains' and the light fluid's
            raise ParameterError("nz", s.nz, "integers for which z = 1 is a row of the mesh")
        self.xs, self.zs = xs, zs
        msh = mesh.create_rectangle(comm, [np.array([0.0, 0.0]), np.array([len(xs) - 1.0, float(nzc)])],
                                    [len(xs) - 1, nzc], mesh.CellType.quadrilateral)
        X = msh.geometry.x
        X[:, 0] = np.interp(X[:, 0], np.arange(len(xs)), xs)
        X[:, 1] = np.interp(X[:, 1], np.arange(nzc + 1), zs)
        self.msh = msh
        self.W = compat.taylor_hood_space(msh, 2, s.pressure)
        self.L = compat.scalar_space(msh, 1)
        self.U, self.U_n, self.U_nm1 = (fem.Function(self.W) for _ in range(3))
        self.phi, self.phi_n = fem.Function(self.L, name="phi"), fem.Function(self.L)
        self.conservative = s.interface == "conservative"
        self.psi, self.psi_n = fem.Function(self.L, name="psi"), fem.Function(self.L)
        # ε of a flat interface at z = 1 (rows 1/nz there)
        self.eps0 = s.cls_eps / s.nz if s.cls_eps_abs is None else s.cls_eps_abs
        self.k = flow.FlowConstants.create(msh)
        k = self.k
        k.gravity.value[:] = (math.sin(self.theta), -math.cos(self.theta))
        k.d_over_h.value = self.d_over_h
        k.phi.value = case.phi
        k.set_rheology(self.rheo)
        k.eps_gamma.value = case.eps_gamma
        k.delta_p.value = case.delta_p
        self.w = compat.constant(msh, s.ls_width / s.nz)
        self.r = compat.constant(msh, s.rho_ratio)
        self.eta_a = compat.constant(msh, s.eta_air)
        self.dt_c = compat.constant(msh, 0.05)
        self.dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": s.quadrature_degree})
        self._facets()
        self._flow_forms(options)
        self._levelset_forms()
        self._columns()
        self.t = 0.0
        self.V_out, self.V_out_since = {}, 0.0     # grain volume out by boundary (`accept`)
        self.mist_returned, self._pending_mist = 0.0, 0.0    # `return_mist`'s, accumulated
        self.droplets_returned, self._pending_droplets = 0.0, 0.0   # its detached patches' part
        self.n_trapped = 0

    # ------------------------------------------------------------ set-up
    def grain_fraction(self):
        """H in ρ and η: H(φ) of the signed distance φ, for either interface (with the
        conservative one φ is the distance to the ψ = 1/2 contour, so ψ carries the mass and
        H(φ) the interface's width). ρ and η weighted by ψ itself (clipped to [0, 1]) were tried:
        the tanh profile's upper tail is heavy but, with η = ψ μ p₊/|γ̇| below tan θ p, cannot
        hold its weight, and it slid over the Fr = 0.5 body at twice the grains' surface speed,
        raising α there to 1.38 (measured)."""
        return heaviside(self.phi, self.w)

    def _facets(self):
        msh, s = self.msh, self.s
        fdim = msh.topology.dim - 1
        x0, x1, Z = self.xs[0], self.xs[-1], s.height
        tol = 1e-9
        self.facets = {
            "bed": mesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[1], 0.0)),
            "top": mesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[1], Z)),
            "down": mesh.locate_entities_boundary(msh, fdim, lambda x: np.isclose(x[0], x1)),
            "in_grain": mesh.locate_entities_boundary(
                msh, fdim, lambda x: np.isclose(x[0], x0) & (x[1] <= 1.0 + tol)),
            "in_air": mesh.locate_entities_boundary(
                msh, fdim, lambda x: np.isclose(x[0], x0) & (x[1] >= 1.0 - tol)),
        }
        if self.layer:
            self.facets["in_grain"] = mesh.locate_entities_boundary(
                msh, fdim, lambda x: np.isclose(x[0], x0) | np.isclose(x[0], x1))
            self.facets["down"] = self.facets["in_air"] = np.zeros(0, dtype=np.int32)
        tags = {"bed": 1, "top": 2, "down": 3, "in_grain": 4, "in_air": 5}
        ent = np.concatenate([self.facets[n] for n in tags])
        val = np.concatenate([np.full(len(self.facets[n]), tags[n]) for n in tags])
        ent, first = np.unique(ent, return_index=True)
        self.ft = compat.meshtags(msh, fdim, ent, val[first])
        self.ds = ufl.Measure("ds", domain=msh, subdomain_data=self.ft)
        self.tags = tags

    def bagnold_u(self, z):
        """Front-frame inflow velocity: the Bagnold profile (depth 1) minus c."""
        return bagnold.velocity_profile(np.clip(z, 0.0, 1.0), 1.0, self.theta, self.d_over_h,
                                        self.rheo, self.case.phi, g=1.0) - self.c

    def _flow_forms(self, options):
        msh, W, k, s = self.msh, self.W, self.k, self.s
        fdim = msh.topology.dim - 1
        V0, _ = W.sub(0).collapse()
        self.V0 = V0
        c = self.c
        bcs = []
        # bed and downstream inflow: (-c, 0); with a slip zone the bed has w = 0 only and the
        # streamwise no-slip is a penalty weighted by the distance to the interface (below)
        ub = fem.Function(V0)
        ub.interpolate(lambda x: np.vstack([np.full(x.shape[1], -c), np.zeros(x.shape[1])]))
        V01, _ = W.sub(0).sub(1).collapse()
        slip = s.slip_zone > 0.0
        for name in ("down", "bed"):
            if name == "bed" and slip:
                dofs = compat.locate_dofs_topological((W.sub(0).sub(1), V01), fdim, self.facets[name])
                bcs.append(fem.dirichletbc(fem.Function(V01), dofs, W.sub(0).sub(1)))
                continue
            dofs = compat.locate_dofs_topological((W.sub(0), V0), fdim, self.facets[name])
            bcs.append(fem.dirichletbc(ub, dofs, W.sub(0)))
        if self.layer:
            # ends: no cross-flow w = 0 and (below) the exact normal traction of the layer
            dofs = compat.locate_dofs_topological((W.sub(0).sub(1), V01), fdim,
                                                  self.facets["in_grain"])
            bcs = [bcs[-1], fem.dirichletbc(fem.Function(V01), dofs, W.sub(0).sub(1))]
        # upstream grains: Bagnold minus c
        uin = fem.Function(V0)
        uin.interpolate(lambda x: np.vstack([self.bagnold_u(x[1]), np.zeros(x.shape[1])]))
        dofs = compat.locate_dofs_topological((W.sub(0), V0), fdim, self.facets["in_grain"])
        if not self.layer:
            bcs.append(fem.dirichletbc(uin, dofs, W.sub(0)))
        # the lab-frame inflow velocity, which `set_inflow` scales (s.inflow_wave)
        self._uin, self._uin_lab = uin, uin.x.array.copy() + np.tile([c, 0.0], len(uin.x.array) // 2)
        # the steady data's lab-frame grain flux through the inflow (≈ ū: the Q2 profile's; a
        # forced run's `mass_error` needs it, the others compile nothing for it)
        self.q_inflow = 0.0
        if s.inflow_wave and not self.layer:
            lab = ufl.as_vector([uin[0] + c, uin[1]])
            self.q_inflow = self.comm.allreduce(fem.assemble_scalar(compat.form(
                -ufl.dot(lab, ufl.FacetNormal(msh)) * self.ds(self.tags["in_grain"]))), op=MPI.SUM)
        self.bcs = bcs

        U, V = self.U, ufl.TestFunction(W)
        u, p = ufl.split(U)
        v, q = ufl.split(V)
        u_n, _ = ufl.split(self.U_n)
        u_nm1, _ = ufl.split(self.U_nm1)
        H = self.grain_fraction()
        rho = self.r + (1.0 - self.r) * H
        rf = flow.rheofields(u, p, self.case.rheology, k)
        eta = (1.0 - H) * self.eta_a + H * rf.eta
        dudt = k.inv_dt * (k.a0 * u + k.a1 * u_n + k.a2 * u_nm1)
        x = ufl.SpatialCoordinate(msh)
        n = ufl.FacetNormal(msh)
        # p is the pressure relative to the air's hydrostatic state (∇p_a = r ĝ): the weight
        # term is then (ρ - r) ĝ and air at rest is an exact solution with traction-free open
        # boundaries (without it the air layer accelerates down the slope: measured)
        F = (rho * ufl.inner(dudt + ufl.dot(ufl.grad(u), u), v)
             + 2.0 * eta * ufl.inner(flow.strain_rate(u), flow.strain_rate(v))
             - p * ufl.div(v) - q * ufl.div(u) - (rho - self.r) * ufl.inner(k.gravity, v)) * self.dx
        self.trapped = fem.Function(self.L, name="trapped")   # 1 on air nodes under grains
        div_target = 0.0
        if s.air_escape > 0:
            div_target = -s.air_escape * self.trapped * (1.0 - H)
            F -= q * s.air_escape * self.trapped * (1.0 - H) * self.dx
        self._div_target = div_target
        if s.grad_div > 0:
            F += s.grad_div * (ufl.div(u) - div_target) * ufl.div(v) * self.dx
        # open boundaries (the air above the inflow, the top): traction-free, with a backflow
        # stabilisation (inflow through an open boundary adds no energy)
        # (smoothed |u·n|: the kink of abs() at u·n = 0 stalls Newton where the top is at rest)
        un_minus = 0.5 * (ufl.dot(u, n) - ufl.sqrt(ufl.dot(u, n) ** 2 + 1e-6))
        for tag in (self.tags["in_air"], self.tags["top"]):
            F -= 0.5 * rho * un_minus * ufl.inner(u, v) * self.ds(tag)
        if slip:
            # the contact line: no-slip (u = -c) where the bed is farther than ℓ from the
            # interface, free slip within ℓ of it (grains and air), blended over ℓ/2. No slip
            # with a material interface pins the contact point to the bed (it would recede
            # at -c); the zone lets the grains at the tip move with the front, and the level
            # set is then carried by the flow's own velocity (contact_slip = 0)
            ell = s.slip_zone
            no_slip = heaviside(self.phi - ell, 0.5 * ell)
            mu_b = self.slip_friction
            if s.slip_ramp:
                # a material contour meets the bed at a point where u = 0 (front frame): the
                # bed speed is -c R(φ), R = 0 in the air and at the contact point, 1 from φ = ℓ
                # on in the grains. The air on the bed moves with the front, so it is not
                # dragged under the nose (the downstream boundary's air at -c meets it in the
                # last cells, far ahead). A penalty weight fading out in the air instead (free
                # slip there) leaves a degenerate direction at the bed nodes where it fades:
                # Newton then converges linearly, by 1/2 per iteration, and fails at dt = 0.05
                # (measured); a return to -c in the air within phi_cap is under-resolved
                R = heaviside(self.phi - 0.5 * ell, 0.5 * ell)
                tau_bed = s.bed_penalty * (u[0] + c * R)
            else:
                tau_bed = s.bed_penalty * no_slip * (u[0] + c)
            if mu_b > 0:
                # Coulomb sliding in the zone: τ_b = μ_b p₊ (u + c)/|u + c|_ε (p ≈ 0 in the air)
                slide = (u[0] + c) / ufl.sqrt((u[0] + c) ** 2 + s.slip_eps ** 2)
                tau_bed = tau_bed + (1.0 - no_slip) * mu_b * rf.p_plus * slide
            F += tau_bed * v[0] * self.ds(self.tags["bed"])
            # the bed's shear on the flow, as the weak form has it (`stress_columns`)
            self._tau_bed = tau_bed
        if self.layer:
            p_end = (1.0 - self.r) * math.cos(self.theta) * heaviside_integral(1.0 - x[1], self.w)
            F += p_end * ufl.inner(n, v) * self.ds(self.tags["in_grain"])
        self.rf, self.H, self.eta = rf, H, eta
        jit = {"cffi_extra_compile_args": ["-O2"]}
        self.F_form = compat.form(F, jit=jit)
        # the exact Newton tangent (a tangent with the pressure in η frozen, Picard in p, was
        # tried: linear convergence, no better start)
        self.J_form = compat.form(flow.jacobian(F, U), jit=jit)
        self.solver = NewtonSolver(self.F_form, self.J_form, U, bcs, options or SolverOptions(max_it=25))

    def _levelset_forms(self):
        msh, L = self.msh, self.L
        phi, psi = ufl.TrialFunction(L), ufl.TestFunction(L)
        # the advecting velocity: the flow's, except below z = δ_cl where it is the flow's at
        # δ_cl (same ξ): without it the bed's -c drags the air under the nose (an air film
        # lubricates the grains: measured); the flow itself keeps no slip
        self.u_ls = fem.Function(self.V0)
        Xv = self.V0.tabulate_dof_coordinates()[:, :2]
        dcl = self.s.contact_slip * self.zs[1]     # in units of the bed row
        # only in the front region: at the inflow the level set carries the flow's own flux
        low = np.nonzero((Xv[:, 1] < dcl - 1e-12) & (Xv[:, 0] > -self.s.refine_up))[0]
        src = np.full(len(low), -1)
        key = {(round(x, 9), round(z, 9)): i for i, (x, z) in enumerate(Xv)}
        for j, i in enumerate(low):
            src[j] = key.get((round(Xv[i, 0], 9), round(dcl, 9)), -1)
        if np.any(src < 0):
            raise ParameterError("contact_slip", self.s.contact_slip, "multiples of 1/2 (Q2 node rows)")
        self._ls_low, self._ls_src = low, src
        u = self.u_ls
        dt = self.dt_c
        hcell = ufl.CellDiameter(msh)
        unorm = ufl.sqrt(ufl.dot(u, u) + 1e-12)
        tau = 1.0 / ufl.sqrt((2.0 / dt) ** 2 + (2.0 * unorm / hcell) ** 2)
        mid = 0.5 * (phi + self.phi_n)
        R = (phi - self.phi_n) / dt + ufl.dot(u, ufl.grad(mid))
        n = ufl.FacetNormal(msh)
        un = ufl.dot(u, n)
        inflow = 0.5 * (abs(un) - un)          # |u·n| where u·n < 0
        x = ufl.SpatialCoordinate(msh)
        cap = self.s.phi_cap
        g_up = ufl.max_value(ufl.min_value(1.0 - x[1], cap), -cap)
        g_down = -cap + 0.0 * x[1]
        dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
        a_all = R * (psi + tau * ufl.dot(u, ufl.grad(psi))) * dx
        for tag, g in ((self.tags["in_grain"], g_up), (self.tags["in_air"], g_up),
                       (self.tags["down"], g_down)):
            a_all += inflow * (mid - g) * psi * self.ds(tag)
        self.ls_a = compat.form(ufl.lhs(a_all))
        self.ls_L = compat.form(ufl.rhs(a_all))
        self.ls_A = compat.create_matrix(self.ls_a)
        self.ls_b = compat.create_vector(self.ls_L)

        def ksp_of(A):
            ksp = PETSc.KSP().create(self.comm)
            ksp.setOperators(A)
            ksp.setType("preonly")
            pc = ksp.getPC()
            pc.setType("lu")
            pc.setFactorSolverType("mumps")
            return ksp
        self.ls_ksp = ksp_of(self.ls_A)
        if self.conservative:
            self._cls_forms(ksp_of)
        # grain volume and the band's largest interface speed
        dxq = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
        self.volume_form = compat.form((self.psi if self.conservative else self.H) * dxq)
        self.flow_volume_form = compat.form(self.H * dxq)     # the grains the flow sees
        if self.conservative:    # ψ in the light fluid farther than phi_cap from the interface
            self.mist_form = compat.form(ufl.conditional(ufl.le(self.phi, -self.s.phi_cap + 1e-9),
                                                         self.psi, 0.0) * dxq)
            # `return_mist`'s two integrals of Q1 functions (exact at this degree)
            self._mist_f, self._mist_g = fem.Function(self.L), fem.Function(self.L)
            self._mist_forms = (compat.form(self._mist_f * dxq), compat.form(self._mist_g * dxq))
        if not self.conservative:      # dV/dδ of the volume correction
            self.band_form = compat.form(ufl.derivative(self.H, self.phi, compat.constant(msh, 1.0)) * dxq)
        u_flow = ufl.split(self.U)[0]
        un_flow = ufl.dot(u_flow, n)
        if self.sharp_inflow:
            # grains out: H u·n, except on the inflow, where the grains are those below z = 1
            # (H's tail above it moves with the light fluid, below it with the grains, and the
            # volume correction would follow their difference: 8.4e-3 h∞² per unit time lost at
            # Fr 2, measured on the main job's last state)
            t = self.tags
            self.flux_form = compat.form(
                self.H * un_flow * (self.ds(t["bed"]) + self.ds(t["top"]) + self.ds(t["down"]))
                + un_flow * self.ds(t["in_grain"]))
        else:
            self.flux_form = compat.form(self.H * un_flow * ufl.ds)          # grains out

    def _cls_forms(self, ksp_of):
        """The conservative interface's transport (2c) and compression (C) forms, and the
        transport's own boundary flux (the V_target bookkeeping uses exactly it)."""
        msh, L, s = self.msh, self.L, self.s
        psi, chi = ufl.TrialFunction(L), ufl.TestFunction(L)
        u, dt = self.u_ls, self.dt_c
        x = ufl.SpatialCoordinate(msh)
        n = ufl.FacetNormal(msh)
        dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
        hcell = ufl.CellDiameter(msh)
        unorm = ufl.sqrt(ufl.dot(u, u) + 1e-12)
        tau = 1.0 / ufl.sqrt((2.0 / dt) ** 2 + (2.0 * unorm / hcell) ** 2)
        zero = 0.0 * x[1]
        if self.sharp_inflow:
            # the inflow's facets split at z = 1: grains below, light fluid above
            inflow_value = {self.tags["in_grain"]: 1.0 + zero, self.tags["in_air"]: zero}
        else:
            g_up = 0.5 * (1.0 + ufl.tanh(0.5 * (1.0 - x[1]) / self.eps0))
            inflow_value = {self.tags["in_grain"]: g_up, self.tags["in_air"]: g_up}
        un = ufl.dot(u, n)
        un_out, un_in = 0.5 * (un + abs(un)), 0.5 * (un - abs(un))
        # one quadrature rule for the scheme's boundary flux and its bookkeeping, so that the
        # test functions' sum (1) gives the latter exactly (|u·n| and tanh are not polynomials)
        ds = ufl.Measure("ds", domain=msh, subdomain_data=self.ft, metadata={"quadrature_degree": 6})

        def boundary(mid, chi=1.0):
            return sum((un_out * mid + un_in * inflow_value.get(tag, zero)) * chi * ds(tag)
                       for tag in self.tags.values())

        mid = 0.5 * (psi + self.psi_n)
        R = (psi - self.psi_n) / dt + ufl.dot(u, ufl.grad(mid)) + mid * ufl.div(u)
        a_all = (((psi - self.psi_n) / dt) * chi - mid * ufl.dot(u, ufl.grad(chi))
                 + tau * R * ufl.dot(u, ufl.grad(chi))) * dx
        a_all += boundary(mid, chi)
        self.cls_a, self.cls_L = compat.form(ufl.lhs(a_all)), compat.form(ufl.rhs(a_all))
        self.cls_A = compat.create_matrix(self.cls_a)
        self.cls_b = compat.create_vector(self.cls_L)
        self.cls_ksp = ksp_of(self.cls_A)
        self.cls_flux_form = compat.form(boundary(0.5 * (self.psi + self.psi_n)))
        # the step's flux split by boundary (in: the inflow's edge, grains and light fluid; top,
        # down, bed): where the grain volume goes (`V_out`). Only the inflow's edge may carry
        # grains; at Fr 2 and 3 ψ's tail leaves through the top (docs/front.md, "Where the Fr 2
        # and Fr 3 fronts' grains go")
        groups = {}
        for name, tag in self.tags.items():
            groups.setdefault(name.split("_")[0], []).append(tag)
        mid_now = 0.5 * (self.psi + self.psi_n)
        self._cls_flux_by = {g: compat.form(sum((un_out * mid_now + un_in * inflow_value.get(tag, zero)) * ds(tag)
                                                for tag in tags)) for g, tags in groups.items()}
        # the same flux split by boundary and direction, on the current ψ (`boundary_budget`;
        # compiled there, on first use: a run asks for it once)
        self._boundary_exprs = {}
        for name, tag in self.tags.items():
            self._boundary_exprs[f"{name}_out"] = un_out * self.psi * ds(tag)
            self._boundary_exprs[f"{name}_in"] = un_in * inflow_value.get(tag, zero) * ds(tag)
        # the column budget (`column_budget`): the step's equations tested with Q1 functions,
        # piece by piece, on the transport's own result ψ_t
        self.psi_t, self.psi_k = fem.Function(L), fem.Function(L)
        mid_t = 0.5 * (self.psi_t + self.psi_n)
        R_t = (self.psi_t - self.psi_n) / dt + ufl.dot(u, ufl.grad(mid_t)) + mid_t * ufl.div(u)
        self.budget_forms = {
            "storage": compat.form((self.psi - self.psi_n) / dt * chi * dx),
            "advective": compat.form(-mid_t * ufl.dot(u, ufl.grad(chi)) * dx),
            "supg": compat.form(tau * R_t * ufl.dot(u, ufl.grad(chi)) * dx),
            "boundary": compat.form(boundary(mid_t, chi)),
        }
        # `return_mist`'s change of ψ, a piece of the balance of its own (the storage takes the
        # step's final ψ): -(Δψ/dt) tested, so that the closure stays at round-off with it on
        self._mist_d = fem.Function(L)
        if s.mist_return:
            self.budget_forms["mist_return"] = compat.form(-self._mist_d / dt * chi * dx)
        # (C): n from the signed distance (0 beyond cls_band, where (C) then does nothing)
        gphi = ufl.grad(self.phi)
        nh = gphi / ufl.sqrt(ufl.dot(gphi, gphi) + 1e-12)
        # the cell's extents: J = ∂x/∂X has one non-zero entry per row on the axis-aligned
        # cells, but which one depends on the cell's orientation (J00 = 0 on some: measured)
        J = ufl.Jacobian(msh)
        hx, hz = abs(J[0, 0]) + abs(J[0, 1]), abs(J[1, 0]) + abs(J[1, 1])
        eps = (s.cls_eps * ufl.sqrt((nh[0] * hx) ** 2 + (nh[1] * hz) ** 2) if s.cls_eps_abs is None
               else compat.constant(msh, s.cls_eps_abs))
        self.dtau = compat.constant(msh, 0.5 / s.nz)
        pk = self.psi
        # backward Euler, ψ(1 - ψ) ≈ ψ^{k+1}(1 - ψ^k) (explicit compression with Crank–Nicolson
        # diffusion converges the same on the flat layer; the implicit form is the robust one),
        # optionally faded out near the bed (ω = min(z/cls_bed, 1); ω F keeps (C) conservative).
        # At Fr = 0.5 the nose below cls_bed = 0.2 then stays diffuse, |∇ψ| small there, and the
        # run stopped at t = 13.7 on an interface "speed" of 8.6 c; with (C) everywhere it runs
        # on (measured). The contact point's drift under (C) alone is a start-up transient
        # (0.035 h∞ in 20 steps, then 1e-3 per 20: measured), taken out by initial_state
        omega = ufl.min_value(x[1] / s.cls_bed, 1.0) if s.cls_bed > 0 else 1.0
        c = (psi * chi / self.dtau - omega * psi * (1.0 - pk) * ufl.dot(nh, ufl.grad(chi))
             + omega * eps * ufl.dot(ufl.grad(psi), nh) * ufl.dot(nh, ufl.grad(chi))) * dx
        self.cmp_L = compat.form(pk * chi / self.dtau * dx)
        # the compression's flux F = ω ψ^{k+1}(1 - ψ^k) n - ω ε (∇ψ^{k+1}·n) n tested, -∫F·∇χ
        # (after a solve: ψ = ψ^{k+1}, psi_k = ψ^k), times Δτ and summed over the step's
        # compression steps (`column_budget`)
        self.cmp_flux_form = compat.form(
            (-omega * self.psi * (1.0 - self.psi_k) * ufl.dot(nh, ufl.grad(chi))
             + omega * eps * ufl.dot(ufl.grad(self.psi), nh) * ufl.dot(nh, ufl.grad(chi))) * dx)
        self._cmp_acc = None
        self.cmp_a = compat.form(c)
        self.cmp_A = compat.create_matrix(self.cmp_a)
        self.cmp_b = compat.create_vector(self.cmp_L)
        self.cmp_ksp = ksp_of(self.cmp_A)

    def _solve_into(self, A, b, a_form, L_form, ksp, target):
        A.zeroEntries()
        compat.assemble_matrix(A, a_form, [])
        A.assemble()
        with b.localForm() as bl:
            bl.set(0.0)
        compat.assemble_vector(b, L_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        ksp.setOperators(A)
        ksp.solve(b, compat.petsc_vec(target))
        target.x.scatter_forward()

    def compress(self, steps: int | None = None, dtau: float | None = None):
        """``steps`` pseudo-time steps Δτ = ``dtau`` of (C) (n from the current φ; by default
        cls_steps and the last Δτ); conservative."""
        if dtau is not None:
            self.dtau.value = dtau
        for _ in range(self.s.cls_steps if steps is None else steps):
            if self._cmp_acc is not None:
                self.psi_k.x.array[:] = self.psi.x.array
            self._solve_into(self.cmp_A, self.cmp_b, self.cmp_a, self.cmp_L, self.cmp_ksp, self.psi)
            if self._cmp_acc is not None:
                self._cmp_acc += compat.constant_value(self.dtau) * self._owned_residual(self.cmp_flux_form)

    def _owned_residual(self, form) -> np.ndarray:
        """The owned entries of the assembled linear form (ghost contributions added)."""
        if not hasattr(self, "_res_vec"):
            self._res_vec = compat.create_vector(form)
        b = self._res_vec
        with b.localForm() as bl:
            bl.set(0.0)
        compat.assemble_vector(b, form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return b.array.copy()

    @property
    def budget_ready(self) -> bool:
        """Whether `column_budget` has a step to account for (conservative interface)."""
        return getattr(self, "_cmp_acc", None) is not None

    def column_budget(self) -> dict:
        """The last step's discrete grain balance across each cell column (conservative
        interface; collective). χ_i = 1 on the Q1 nodes with ξ ≤ ξ_i, 0 beyond (it falls
        linearly over column i, between ξ_i and ξ_{i+1}), is a Q1 test function, and the step's
        equations tested with it read, exactly,

            ∫χ_i (ψ - ψ_n)/dt + B_i + Q_adv,i + Q_supg,i + Q_cmp,i = 0,

        Q_adv,i = (1/Δξ_i) ∫_{column i} ψ̂ u_ξ (the grains' flux, averaged over the column),
        Q_supg,i = -(1/Δξ_i) ∫ τ R u_ξ, Q_cmp,i = (Δτ/dt)(1/Δξ_i) Σ_k ∫ F_ξ (the compression's
        flux), B_i the boundary fluxes (the inflow, and the top and bed where χ_i ≠ 0). So at a
        steady state Q_adv,i + B_i, the grains' flux relative to the inflow's, is uniform only
        as far as SUPG and the compression carry none: the issue's column-flux check, exact and
        split. Arrays per column (``xi``: the column midpoints), ``closure`` the sum."""
        if not self.budget_ready:
            raise RuntimeError("column_budget needs a step of the conservative interface")
        i, _, n_own = self._node_grid()
        nx = len(self.xs)
        dt = compat.constant_value(self.dt_c)
        pieces = {k: self._owned_residual(f) for k, f in self.budget_forms.items()}
        pieces["compression"] = self._cmp_acc / dt
        out = {"xi": 0.5 * (self.xs[1:] + self.xs[:-1])}
        for k, v in pieces.items():
            tot = self.comm.allreduce(np.bincount(i[:n_own], weights=v, minlength=nx), op=MPI.SUM)
            out[k] = np.cumsum(tot)[:-1]
        out["closure"] = sum(out[k] for k in pieces)
        out["flux"] = out["advective"] + out["boundary"]
        return out

    def boundary_budget(self) -> dict:
        """The transport's boundary flux of grains (volume per unit time leaving Ω) by boundary and
        direction, on the current ψ with the last step's advecting velocity: ``NAME_out`` where
        u·n > 0 (ψ carried out), ``NAME_in`` where u·n < 0 (the inflow's value carried in: 0 on
        the light fluid's part ``in_air`` with the sharp inflow; with ``inflow_psi = "tanh"`` it
        brings the ψ profile's tail above z = 1 with the light fluid's free velocity). Collective; the sum is `transport_flux` when
        ψ_n = ψ."""
        if not hasattr(self, "_boundary_forms"):
            self._boundary_forms = {k: compat.form(e) for k, e in self._boundary_exprs.items()}
        return {k: self.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) for k, f in self._boundary_forms.items()}

    def transport_flux(self) -> float:
        """Grain volume leaving Ω per unit time in the last conservative transport step,
        ∮ ψ̂ u·n (ψ̂ = (ψ + ψ_n)/2 out, the inflow value in)."""
        return self.comm.allreduce(fem.assemble_scalar(self.cls_flux_form), op=MPI.SUM)

    def flow_volume(self) -> float:
        """∫H(φ): the grain volume in ρ and η (= `volume` for the level set; collective)."""
        return self.comm.allreduce(fem.assemble_scalar(self.flow_volume_form), op=MPI.SUM)

    def mist(self) -> float:
        """∫ψ over the light fluid farther than phi_cap from the ψ = 1/2 contour: grains the
        interface has shed (collective)."""
        return self.comm.allreduce(fem.assemble_scalar(self.mist_form), op=MPI.SUM)

    def psi_bounds(self) -> tuple:
        a = self.psi.x.array
        return (self.comm.allreduce(float(a.min()), op=MPI.MIN),
                self.comm.allreduce(float(a.max()), op=MPI.MAX))

    def _columns(self):
        """Gauss points on vertical lines at the mid-points of the cell columns."""
        xm = 0.5 * (self.xs[1:] + self.xs[:-1])
        zg, wg = gauss_line(self.zs, 4)
        pts = np.array([[x, z] for x in xm for z in zg])
        self.col_x, self.col_z, self.col_w = xm, zg, wg
        self.probe = Probe(self.msh, pts)

    # ------------------------------------------------------------ state
    def initial_height(self, xi):
        """The seed's front (α = initial_alpha), H = 1/2 at ξ = 0, raised to exactly 1 over the
        first 3 h∞ so that it meets the inflow, and cut to a dry bed where H < initial_cut."""
        if not hasattr(self, "_h0"):
            # tabulated once at 1/20 h∞ and interpolated monotonically (H_of_X inverts X(H)
            # point by point: 35 s on the Q2 nodes); measured within 3.6e-7 of H_of_X, and
            # 2.5e-4 within 0.5 h∞ of the α = 1 tip (a square-root end)
            from scipy.interpolate import PchipInterpolator
            th = self.theory0
            X05 = float(th.X(0.5))
            grid = np.linspace(self.xs[0], self.xs[-1], int(20 * (self.xs[-1] - self.xs[0])) + 1)
            H = np.asarray(th.H_of_X(grid * th.slope_excess + X05))
            if self.s.initial_cut > 0:
                # dry from the first point below the cut on (the tail does not come back)
                below = np.nonzero((H < self.s.initial_cut) & (grid > 0))[0]
                if below.size:
                    H[below[0]:] = 0.0
            r = np.clip((grid - self.xs[0]) / 3.0, 0.0, 1.0)
            self._h0 = PchipInterpolator(grid, 1.0 - (1.0 - H) * r * r * (3.0 - 2.0 * r))
        return self._h0(np.asarray(xi, dtype=float))

    def initial_state(self):
        """φ = h(ξ) - z (re-initialised), velocity c (f_B(z/h) - 1) in the grains (every column
        moving with the front), a Couette profile from the grains' surface velocity to -c at the
        top in the air, hydrostatic pressure."""
        c, Z = self.c, self.s.height
        h_of = self.initial_height
        # dry bed ahead of the tip: φ < 0 there (h - z would vanish on the whole bed)
        xi = np.linspace(self.xs[0], self.xs[-1], 4001)
        wet = h_of(xi) > 1e-3
        xi_tip = float(xi[wet].max())
        self.phi.interpolate(lambda x: np.where(x[0] < xi_tip, h_of(x[0]) - x[1],
                                                -np.hypot(x[0] - xi_tip, x[1]) - 1e-3))
        self.phi.x.array[:] = self.signed_distance(self.phi.x.array)   # (ψ is built from it)
        self.phi.x.scatter_forward()

        def u0(x):
            h = np.maximum(h_of(x[0]), 1e-6)
            s = np.clip(x[1] / h, 0.0, 1.0)
            f = (5.0 / 3.0) * (1.0 - (1.0 - s) ** 1.5)   # Bagnold shape, mean 1
            us = np.where(h > 1e-3, c * (5.0 / 3.0 - 1.0), -c)
            air = us + (-c - us) * np.clip((x[1] - h) / (Z - h), 0.0, 1.0)
            u = np.where(x[1] < h, c * (f - 1.0), air)
            return np.vstack([u, np.zeros(x.shape[1])])

        tmp = fem.Function(self.V0)
        tmp.interpolate(u0)
        self.U.sub(0).interpolate(tmp)
        # hydrostatic pressure: η = μ p₊/|γ̇| needs it from the first Newton iterate
        cth, r = math.cos(self.theta), self.s.rho_ratio
        self.U.sub(1).interpolate(lambda x: (1.0 - r) * cth * np.maximum(h_of(x[0]) - x[1], 0.0))
        self.U.x.scatter_forward()
        self.U_n.x.array[:] = self.U.x.array
        self.U_nm1.x.array[:] = self.U.x.array
        self.start_interface()

    def start_interface(self):
        """From the signed distance φ: ψ (conservative interface) at the discrete equilibrium of
        (C), and the volume bookkeeping's start."""
        if self.conservative:
            # ψ from the distance, then (C) to its discrete equilibrium (ε varies with n; 20
            # steps left the contact point moving at 12 c in the first step at Fr = 0.5: measured)
            self.psi.x.array[:] = cls_profile(self.phi.x.array, self.eps0)
            for _ in range(10):      # n follows the compressed contour
                self.compress(20, dtau=0.5 / self.s.nz)
                self.reinitialise()
            self.psi_n.x.array[:] = self.psi.x.array
        self.phi_n.x.array[:] = self.phi.x.array
        self.V_target = self.volume()
        self.volume_defect, self.shift = 0.0, 0.0
        self.restart_volume_count()

    def initial_layer(self):
        """The verification layer's start: φ = 1 - z, the Bagnold profile below the interface
        and its surface velocity above, the exact layer pressure (1 - r) cos θ G(1 - z)."""
        from continuum.physics.twophase import heaviside_integral as G
        self.phi.interpolate(lambda x: 1.0 - x[1])
        ub = lambda z: bagnold.velocity_profile(np.clip(z, 0.0, 1.0), 1.0, self.theta,  # noqa: E731
                                                self.d_over_h, self.rheo, self.case.phi, g=1.0)
        tmp = fem.Function(self.V0)
        tmp.interpolate(lambda x: np.vstack([ub(x[1]), np.zeros(x.shape[1])]))
        self.U.sub(0).interpolate(tmp)
        w, r = compat.constant_value(self.w), self.s.rho_ratio
        self.U.sub(1).interpolate(lambda x: (1.0 - r) * math.cos(self.theta) * G(1.0 - x[1], w))
        self.U.x.scatter_forward()
        for f in (self.U_n, self.U_nm1):
            f.x.array[:] = self.U.x.array
        self.phi_n.x.array[:] = self.phi.x.array

    def march_to_steady(self, dt0: float = 0.05, growth: float = 1.5, dt_max: float = 50.0,
                        tol: float = 1e-9, max_steps: int = 200) -> dict:
        """Backward-Euler pseudo-time steps of the flow alone (φ fixed) until max|Δu|/Δt < tol:
        the steady layer's Newton problem has a near-corner stress in the band (grains at yield
        under a vanishing pressure), where the time derivative's mass term is needed."""
        dt, n, change = dt0, 0, np.inf
        while n < max_steps:
            n += 1
            self.k.set_step(dt, None, "be")
            rep = self.solver.solve()
            change = self.comm.allreduce(float(np.abs(self.U.x.array - self.U_n.x.array).max()),
                                         op=MPI.MAX) / dt
            self.U_n.x.array[:] = self.U.x.array
            if change < tol:
                break
            dt = min(dt * growth, dt_max)
        return {"steps": n, "rate": change, "converged": change < tol, "last": rep}

    def _q1_geometry(self):
        """(node coordinates (N, 2), the owned cells' node indices (M, 4)) of the level-set space
        (cached: the mesh is fixed, and the conservative interface needs them every step)."""
        if not hasattr(self, "_q1_geom"):
            cells = compat.cell_dofs(self.L)[:compat.num_owned_cells(self.msh)]
            self._q1_geom = (self.L.tabulate_dof_coordinates()[:, :2], cells)
        return self._q1_geom

    def signed_distance(self, f: np.ndarray) -> np.ndarray:
        """The signed distance (sign of f, truncated at ±phi_cap, ±cls_band for the conservative
        interface) to the zero contour of the Q1 nodal field f (local array; collective)."""
        xyz, cells = self._q1_geometry()
        segs = zero_contour(xyz[cells], f[cells])
        allsegs = np.concatenate([sg for sg in self.comm.allgather(segs) if len(sg)] or [np.zeros((0, 2, 2))])
        dist = distance_to_segments(xyz, allsegs)
        dist = np.where(np.isfinite(dist), dist, np.abs(f))
        # a narrow-band distance: truncated at ±phi_cap (≫ the band half-width w), so that the
        # inflow values and the far field agree (an untruncated -36 next to the inflow's value
        # made SUPG overshoot above zero at the outlet: spurious grains, measured)
        cap = self.s.cls_band if self.conservative else self.s.phi_cap
        return np.sign(f) * np.minimum(dist, cap)

    def contour_field(self) -> np.ndarray:
        """The nodal field whose zero contour is the conservative interface's surface
        (``contour``): ψ - 1/2, or ln(ψ/(1 - ψ)) with ψ clipped to [1e-12, 1 - 1e-12], or a
        blend of the two; the same sign everywhere, so the same cut cells, but the logit's
        contour is a logistic profile 1/(1 + e^{-d/ε})'s centre d = 0 wherever the cell lies."""
        psi = self.psi.x.array
        if self.s.contour == "linear":
            return psi - 0.5
        c = np.clip(psi, 1e-12, 1.0 - 1e-12)
        logit = np.log(c / (1.0 - c))
        if self.s.contour == "logit":
            return logit
        b = self.s.contour_blend        # both parts have slope 4 at ψ = 1/2: the blend moves the
        return (1.0 - b) * 4.0 * (psi - 0.5) + b * logit   # crossing between their gains

    def reinitialise(self):
        """φ ← signed distance to its zero contour (sign kept); with the conservative interface,
        to the ψ = 1/2 contour (ψ unchanged)."""
        if self.conservative:
            self.phi.x.array[:] = self.signed_distance(self.contour_field())
            self.phi.x.scatter_forward()
            return
        xyz = self._q1_geometry()[0]
        new = self.signed_distance(self.phi.x.array)
        r = self.s.reinit_keep_contact
        if r > 0:
            cps = self.contact_points()
            if len(cps):
                d_cp = np.min(np.hypot(xyz[:, 0, None] - cps[None, :], xyz[:, 1, None]), axis=1)
                new = np.where(d_cp < r, self.phi.x.array, new)
        self.phi.x.array[:] = new
        self.phi.x.scatter_forward()

    # ------------------------------------------------------------ stepping
    def volume(self) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self.volume_form), op=MPI.SUM)

    def mass_error(self) -> float:
        """The grain volume's change since ``volume0`` (the run's start, or its remap or
        --start-from), relative: the issue's "mass conserved over the run". In the front's frame
        the inflow's net grain flux is zero (the Bagnold profile minus c = ū) and no other
        boundary may carry grains, so the volume in Ω is constant; ``volume_defect`` is the
        transport's closure against its own boundary fluxes, which a loss through the top
        does not change (collective). A forced inflow (`TwoPhaseSettings.inflow_wave`) brings
        V_forced = Σ dt (f(t_n+1) - 1) q_in, q_in the Bagnold data's flux, which is taken off."""
        return (self.volume() - self.V_forced) / self.volume0 - 1.0

    def restart_volume_count(self) -> None:
        """The mass error and the boundaries' outflow count from here (a new run from another
        run's state); the transport's bookkeeping (V_target) is kept."""
        self.volume0 = self.volume()
        self.V_out, self.V_out_since = {}, self.t
        self.mist_returned = self.droplets_returned = 0.0
        self.V_forced = 0.0

    def boundary_flux(self) -> float:
        """Grain volume leaving Ω per unit time, ∫ H(φ) u·n ds."""
        return self.comm.allreduce(fem.assemble_scalar(self.flux_form), op=MPI.SUM)

    def correct_volume(self, target: float, tol: float = 1e-12, max_it: int = 20) -> float:
        """Shift φ by the constant δ that makes ∫H(φ + δ) = target (a uniform normal shift of
        the interface); returns δ. The level set's own defect is this δ, reported."""
        total = 0.0
        for _ in range(max_it):
            r = self.volume() - target
            if abs(r) <= tol * max(abs(target), 1.0):
                break
            dV = self.comm.allreduce(fem.assemble_scalar(self.band_form), op=MPI.SUM)
            step = -r / dV
            self.phi.x.array[:] += step
            total += step
        return total

    def set_advecting_velocity(self) -> None:
        """u_ls, the interface's advecting velocity, from the current U (what `advect` does
        first; also after a checkpoint is loaded, so that the diagnostics that read u_ls
        (`boundary_budget`, the contour's normal velocity) describe the loaded state, not 0)."""
        self.u_ls.interpolate(self.U.sub(0))
        a = self.u_ls.x.array.reshape(-1, 2)
        a[self._ls_low, 0] = a[self._ls_src, 0]   # the streamwise component only: w = 0 on the bed
        self.u_ls.x.scatter_forward()

    def advect(self, dt):
        self.dt_c.value = dt
        self.set_advecting_velocity()
        if self.conservative:
            self.psi_n.x.array[:] = self.psi.x.array
            self._solve_into(self.cls_A, self.cls_b, self.cls_a, self.cls_L, self.cls_ksp, self.psi)
            self.psi_t.x.array[:] = self.psi.x.array
            self._cmp_acc = np.zeros(self.L.dofmap.index_map.size_local)
            return
        self._solve_into(self.ls_A, self.ls_b, self.ls_a, self.ls_L, self.ls_ksp, self.phi)

    def inflow_factor(self, t: float) -> float:
        """1 + Σ a sin(ω t) of `TwoPhaseSettings.inflow_wave`: the inflow's lab-frame velocity
        (and flux) at time t relative to the Bagnold flow's."""
        return 1.0 + sum(float(a) * math.sin(float(w) * t) for a, w in self.s.inflow_wave)

    def set_inflow(self, t: float) -> None:
        """The inflow's Dirichlet values at time t: the lab-frame Bagnold velocity times
        `inflow_factor(t)`, minus c (a no-op for the steady inflow)."""
        if not self.s.inflow_wave or self.layer:
            return
        u = self._uin.x.array
        u[:] = self.inflow_factor(t) * self._uin_lab
        u[0::2] -= self.c
        self._uin.x.scatter_forward()

    def step(self, dt, dt_prev=None, scheme="bdf2"):
        """One step: flow with φ^n, then φ with u^{n+1}; returns the Newton report. On a
        failed Newton solve the state is restored (u^n, φ^n) before `SolveError` propagates,
        so that the caller can retry with a smaller step (`solver.solve_with_halving`)."""
        self.set_inflow(self.t + dt)     # the inflow at the new time level (implicit steps)
        self.k.set_step(dt, dt_prev, scheme)
        self.U.x.array[:] = self.U_n.x.array
        try:
            return self._step(dt)
        except SolveError:
            self.U.x.array[:] = self.U_n.x.array
            raise

    def _node_grid(self):
        """(column, row) indices of the level-set nodes on the structured grid xs × zs, and the
        number of owned nodes (cached)."""
        if not hasattr(self, "_grid"):
            X = self.L.tabulate_dof_coordinates()
            self._grid = (np.searchsorted(self.xs, X[:, 0] - 1e-9),
                          np.searchsorted(self.zs, X[:, 1] - 1e-9),
                          self.L.dofmap.index_map.size_local)
        return self._grid

    def update_trapped(self) -> int:
        """Mark the level-set nodes of light fluid under grains: φ ≤ 0 with a grain node (φ > 0)
        above in the same column, both below ``escape_height`` (gathered, collective); returns
        their number."""
        i, j, n_own = self._node_grid()
        nj = int(np.searchsorted(self.zs, self.s.escape_height + 1e-9))
        G = np.zeros((len(self.xs), nj), dtype=bool)
        for ii, jj, f in self.comm.allgather((i[:n_own], j[:n_own], self.phi.x.array[:n_own])):
            k = jj < nj
            G[ii[k], jj[k]] = f[k] > 0
        above = np.maximum.accumulate(G[:, ::-1], axis=1)[:, ::-1]   # a grain node at or above
        trap = above & ~G
        k = j < nj
        mark = np.zeros(len(i))
        mark[k] = trap[i[k], j[k]]
        self.trapped.x.array[:] = mark
        return int(trap.sum())

    def _step(self, dt):
        if self.s.air_escape > 0:
            self.n_trapped = self.update_trapped()
        if self.conservative:
            report = self.solver.solve()
            self.interface_step(dt)
            return report
        flux_old = self.boundary_flux()
        report = self.solver.solve()
        self.phi_n.x.array[:] = self.phi.x.array
        self.advect(dt)
        self._pending_flux = 0.5 * (flux_old + self.boundary_flux()) * dt
        return report

    def interface_step(self, dt):
        """The conservative interface's part of a step, on the current flow U: ψ transported by
        (2c), sharpened by (C), φ recomputed; the grains' boundary flux is kept for `accept`.
        A flow step calls it after Newton; with a prescribed flow (`set_flow`) it is the
        interface scheme alone (`continuum.fem.frozen_flow`)."""
        if not self.conservative:
            raise ParameterError("interface", self.s.interface, "conservative (interface_step)")
        self.phi_n.x.array[:] = self.phi.x.array
        self.advect(dt)
        self._pending_flux = self.transport_flux() * dt   # exactly the discrete (2c)'s
        self._pending_by = {g: self.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) * dt
                            for g, f in self._cls_flux_by.items()}
        # n of (C) from the distance at the start of the step: the contour has moved by
        # |u| dt ≲ 0.03 h∞, the profile spans ~0.2 (a second distance per step cost 9%).
        # Δτ ∝ dt: (C) is a rate, so that a short step (landing on a snapshot time) is not
        # sharpened as much as a long one, and a steady state is steady step by step
        self.compress(dtau=self.s.cls_rate * dt)
        self._speed = self._contour_speed(dt)
        self.reinitialise()          # the geometry of the next step
        self._pending_mist = self.return_mist() if self.s.mist_return else 0.0

    def return_mist(self) -> float:
        """Put the mist back on the interface, volume for volume: ψ is set to 0 at the nodes of
        the light fluid farther than phi_cap from the ψ = 1/2 contour (φ ≤ -phi_cap), and their
        ∫ψ (M, a Q1 integral, so exact) is added as δ 4ψ(1 - ψ) on the other nodes, the
        interface's band, with δ = M / ∫4ψ(1 - ψ): on the tanh profile of width ε a uniform
        normal shift of the contour by 4 ε δ (~1e-6 h∞ per step at Fr 2's loss). ∫ψ is
        unchanged to round-off, so the transport's bookkeeping stays closed; removing ψ < 1/2
        moves no contour. With ``mist_reach`` δ is a column's (`mist_return_shifts`): the mist
        goes back to the band within mist_reach of its column along ξ. With ``mist_droplets``
        the detached patches of ψ ≥ 1/2 are mist too. Returns M (collective)."""
        psi, far = self.psi.x.array, self.phi.x.array <= -self.s.phi_cap + 1e-9
        self._pending_droplets = 0.0
        if self.s.mist_droplets:
            drop = self.detached_patches()
            if self.comm.allreduce(int(drop.any()), op=MPI.MAX):
                self._mist_f.x.array[:] = np.where(drop & ~far, psi, 0.0)
                self._pending_droplets = self.comm.allreduce(fem.assemble_scalar(self._mist_forms[0]),
                                                             op=MPI.SUM)
            far = far | drop
        g = np.where(far, 0.0, np.clip(4.0 * psi * (1.0 - psi), 0.0, None))
        self._mist_f.x.array[:] = np.where(far, psi, 0.0)
        self._mist_g.x.array[:] = g
        M, G = (self.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) for f in self._mist_forms)
        if M == 0.0 or G <= 0.0:
            self._mist_d.x.array[:] = 0.0
            return 0.0
        if self.s.mist_reach is None:
            shift = M / G
        else:       # column by column: Q1 on the tensor grid, ∫f = Σ f_n A_n (trapezoid, exact)
            i, _ = self._grid_indices()
            n_own = self.L.dofmap.index_map.size_local
            A = self._lumped[:n_own]
            cols = [np.bincount(i[:n_own], weights=(v[:n_own] * A), minlength=len(self.xs))
                    for v in (np.where(far, psi, 0.0), g)]
            for c in cols:
                self.comm.Allreduce(MPI.IN_PLACE, c, op=MPI.SUM)
            shift = mist_return_shifts(cols[0], cols[1], self.xs, self.s.mist_reach)[i]
        new = np.where(far, 0.0, psi + shift * g)
        self._mist_d.x.array[:] = new - psi
        psi[:] = new
        self.psi.x.scatter_forward()
        if self._pending_droplets > 0.0:
            self.reinitialise()    # a droplet's contour is gone: the next flow step's H(φ) without it
        return float(M)

    def _grid_indices(self):
        """(i, j): the local Q1 nodes' indices in the grid xs × zs, and ``_lumped``, their
        trapezoid weights (∫f = Σ f_n A_n for a bilinear f)."""
        if not hasattr(self, "_grid_ij"):
            X = self.L.tabulate_dof_coordinates()[:, :2]
            i = np.clip(np.searchsorted(self.xs, X[:, 0] - 1e-9), 0, len(self.xs) - 1)
            j = np.clip(np.searchsorted(self.zs, X[:, 1] - 1e-9), 0, len(self.zs) - 1)
            if not (np.allclose(self.xs[i], X[:, 0], atol=1e-8) and np.allclose(self.zs[j], X[:, 1], atol=1e-8)):
                raise RuntimeError("the Q1 nodes are not the grid xs x zs")
            self._grid_ij = (i, j)
            half = [0.5 * np.diff(v, prepend=v[0]) + 0.5 * np.diff(v, append=v[-1]) for v in (self.xs, self.zs)]
            self._lumped = half[0][i] * half[1][j]
        return self._grid_ij

    def detached_patches(self) -> np.ndarray:
        """The nodes of this rank's ψ (Q1, local with ghosts) in a patch of ψ ≥ 1/2 that touches
        neither the inflow column nor the bed: grains detached from the body, in the light fluid
        (`physics.twophase.detached_patches` on the nodal grid xs × zs, which every rank holds
        whole: one allreduce of the grid). Collective."""
        from continuum.physics.twophase import detached_patches
        i, j = self._grid_indices()
        n_own = self.L.dofmap.index_map.size_local
        grid = np.zeros((len(self.xs), len(self.zs)))
        grid[i[:n_own], j[:n_own]] = self.psi.x.array[:n_own]
        self.comm.Allreduce(MPI.IN_PLACE, grid, op=MPI.SUM)
        return detached_patches(grid)[i, j]

    def set_flow(self, velocity):
        """Prescribe the velocity (a callable x -> (2, N) array, nondimensional) at every time
        level, for the interface scheme alone (`interface_step`); the pressure is left as is."""
        tmp = fem.Function(self.V0)
        tmp.interpolate(velocity)
        self.U.sub(0).interpolate(tmp)
        self.U.x.scatter_forward()
        for f in (self.U_n, self.U_nm1):
            f.x.array[:] = self.U.x.array

    def accept(self, dt, n_step):
        self.U_nm1.x.array[:] = self.U_n.x.array
        self.U_n.x.array[:] = self.U.x.array
        self.t += dt
        if self.s.inflow_wave and not self.layer:
            self.V_forced += dt * (self.inflow_factor(self.t) - 1.0) * self.q_inflow
        self.V_target -= self._pending_flux
        rate = self.interface_speed(dt)
        if self.conservative:     # nothing to correct: the defect is the scheme's, measured
            for g, v in self._pending_by.items():
                self.V_out[g] = self.V_out.get(g, 0.0) + v
            self.mist_returned += self._pending_mist
            self.droplets_returned += self._pending_droplets
            self.volume_defect = self.volume() / self.V_target - 1.0
            return rate
        if n_step % self.s.reinit_every == 0:
            self.reinitialise()
            self.volume_defect = self.volume() / self.V_target - 1.0
            if self.s.volume_correction:
                self.shift = self.correct_volume(self.V_target)
        return rate

    def interface_speed(self, dt) -> float:
        """max over nodes with |φ| < w of |φ - φ_n|/dt / c: the normal speed of the interface.
        Conservative interface: |ψ - ψ_n| / (dt |∇ψ_n|) / c on the ψ_n = 1/2 contour
        (`_contour_speed`). Not on the nodes of the distance φ, which jumps where a diffuse
        patch crosses ψ = 1/2 and its contour appears (11 c at Fr = 0.5 that was no motion);
        not the transport's part alone, which (C) undoes each step and which reads 0.16 c on
        a front stationary to 5e-4 (measured)."""
        if self.conservative:
            return self._speed
        w = compat.constant_value(self.w)
        band = np.abs(self.phi.x.array) < w
        v = np.abs(self.phi.x.array - self.phi_n.x.array)[band] / dt
        m = float(v.max()) if v.size else 0.0
        return self.comm.allreduce(m, op=MPI.MAX) / self.c

    def _contour_speed(self, dt) -> float:
        """The normal speed of the ψ_n = 1/2 contour over the step, on the cells it crosses:
        |mean of ψ - ψ_n| / (dt |∇ψ_n|) / c, ∇ψ_n the least-squares plane
        through the cell's four nodes (collective). Node-wise over 0.05 < ψ_n < 0.95 the tails'
        SUPG noise (1e-3 per step where |∇ψ| ~ 0.04) read ~1 c on a settling front (measured)."""
        xyz, dm = self._q1_geometry()
        if not hasattr(self, "_cell_fit"):
            xc = xyz[dm] - xyz[dm].mean(axis=1, keepdims=True)
            self._cell_fit = np.linalg.solve(np.einsum("cki,ckj->cij", xc, xc), xc.transpose(0, 2, 1))
        f = self.psi_n.x.array[dm] - 0.5
        cut = (f.min(axis=1) < 0.0) & (f.max(axis=1) >= 0.0)
        m = 0.0
        if cut.any():
            g = np.einsum("cij,cj->ci", self._cell_fit[cut], f[cut] - f[cut].mean(axis=1, keepdims=True))
            dpsi = (self.psi.x.array[dm[cut]] - self.psi_n.x.array[dm[cut]]).mean(axis=1)
            m = float(np.max(np.abs(dpsi) / (dt * np.maximum(np.hypot(g[:, 0], g[:, 1]), 1e-12))))
        return self.comm.allreduce(m, op=MPI.MAX) / self.c

    def cell_divergence(self) -> dict:
        """The flow's local mass defect: the cell means |∫_K (∇·u - D) dx| / |K| / c, largest and
        RMS, over the cells the interface's contour crosses (``cut``) and over the others (``rest``;
        collective). D is the air escape's intended divergence (0 without it, or with no light
        fluid trapped). With Q2-Q1 only ∫ q ∇·u = 0 for continuous q holds, and in the cut cells,
        where η jumps by 1e3, the cell means reach O(1) c/h∞; with Q2-P1disc they vanish (the
        constants are in the pressure space)."""
        if not hasattr(self, "_div_forms"):
            D0 = compat.discontinuous_space(self.msh, 0)
            w = ufl.TestFunction(D0)
            u = ufl.split(self.U)[0]
            # the momentum form's quadrature: D is not a polynomial, and its cell means are
            # only those of the discrete constraint with the same rule
            self._div_forms = (D0, compat.form(w * self.dx),
                               compat.form((ufl.div(u) - self._div_target) * w * self.dx))
        D0, f_vol, f_div = self._div_forms
        vol = fem.assemble_vector(f_vol).array
        div = fem.assemble_vector(f_div).array
        xyz, cells = self._q1_geometry()
        dg = compat.cell_dofs(D0)[:len(cells), 0]
        mean = np.abs(div[dg] / vol[dg]) / self.c
        f = (self.contour_field() if self.conservative else self.phi.x.array)[cells]
        cut = (f.min(axis=1) < 0.0) & (f.max(axis=1) >= 0.0)
        out = {}
        for name, sel in (("cut", cut), ("rest", ~cut)):
            v = mean[sel]
            n = self.comm.allreduce(int(v.size))
            m = self.comm.allreduce(float(v.max()) if v.size else 0.0, op=MPI.MAX)
            s2 = self.comm.allreduce(float((v ** 2).sum()))
            out[f"{name}_max"], out[f"{name}_rms"] = m, math.sqrt(s2 / n) if n else 0.0
        return out

    def contour_normal_velocity(self, away: float = 0.5, profile: bool = False) -> dict:
        """The flow through the interface: u·n/c at the midpoints of the interface's contour
        segments (ψ = 1/2, or φ = 0 for the level set), u the advecting velocity of the last step,
        n the segment's normal out of the grains (u·n > 0: grains leave; collective). At a steady
        state the interface is a streamline and u·n = 0: the issue's kinematic criterion taken
        literally. The conservative interface's
        own speed (`interface_speed`) can vanish while u·n does not, where the compression holds
        the contour against the flow. Returns the largest |u·n|/c and its point, and the largest
        farther than ``away`` (h∞) from every contact point (the surface without the contact
        line), with its point. ``profile``: also every segment's (ξ, z, u·n/c, length), all
        ranks', ordered by ξ (``profile``, an (N, 4) array)."""
        xyz, cells = self._q1_geometry()
        f = self.contour_field() if self.conservative else self.phi.x.array
        fc = f[cells]
        cut = np.nonzero((fc.min(axis=1) < 0.0) & (fc.max(axis=1) >= 0.0))[0]
        mids, normals, owners, lengths = [], [], [], []
        for k in cut:
            for a, b in zero_contour(xyz[cells[k:k + 1]], fc[k:k + 1]):
                d = b - a
                L = math.hypot(d[0], d[1])
                if L > 1e-12:
                    mids.append(0.5 * (a + b))
                    normals.append((-d[1] / L, d[0] / L))
                    owners.append(k)
                    lengths.append(L)
        best = (0.0, float("nan"), float("nan"))
        best_away = (0.0, float("nan"), float("nan"))
        cps = self.contact_points()
        rows = np.zeros((0, 4))
        if mids:
            m = np.asarray(mids)
            pts = np.zeros((len(m), 3))
            pts[:, :2] = m
            u = np.asarray(self.u_ls.eval(pts, np.asarray(owners, dtype=np.int32))).reshape(len(m), -1)
            un_signed = np.einsum("ij,ij->i", u[:, :2], np.asarray(normals)) / self.c
            rows = np.c_[m, un_signed, lengths]
            un = np.abs(un_signed)
            j = int(np.argmax(un))
            best = (float(un[j]), float(m[j, 0]), float(m[j, 1]))
            far = np.ones(len(m), dtype=bool)
            for xc in cps:
                far &= np.hypot(m[:, 0] - xc, m[:, 1]) > away
            if far.any():
                i = np.nonzero(far)[0][int(np.argmax(un[far]))]
                best_away = (float(un[i]), float(m[i, 0]), float(m[i, 1]))
        top = max(self.comm.allgather(best), key=lambda r: r[0])
        top_away = max(self.comm.allgather(best_away), key=lambda r: r[0])
        out = {"max": top[0], "xi": top[1], "z": top[2],
               "max_away": top_away[0], "xi_away": top_away[1], "z_away": top_away[2]}
        if profile:
            allrows = np.concatenate(self.comm.allgather(rows))
            out["profile"] = allrows[np.argsort(allrows[:, 0], kind="stable")]
        return out

    def contact_points(self) -> np.ndarray:
        """The wet/dry transitions of φ along the bed (all ranks' nodes; collective), ascending:
        one point is a single front; more are blobs or sheets cut off ahead of it."""
        i, j, n_own = self._node_grid()
        bed = np.nonzero(j[:n_own] == 0)[0]
        x, f = zip(*self.comm.allgather((self.xs[i[bed]], self.phi.x.array[bed])))
        return contact_points(np.concatenate(x), np.concatenate(f))

    # ------------------------------------------------------------ checkpoints
    _SCALARS = ("t", "V_target", "volume0", "volume_defect", "shift", "n_trapped")
    def _checkpoint_groups(self):
        from continuum.fem import checkpoint as ck
        if not hasattr(self, "_ckpt_groups"):
            self._ckpt_groups = ck.mixed_groups(self.W, "W") + [ck.plain_group(self.L, "L")]
        arrays = {"W0": {"U_n": self.U_n.x.array, "U_nm1": self.U_nm1.x.array},
                  "L": {"phi": self.phi.x.array, "phi_n": self.phi_n.x.array}}
        if self.conservative:
            arrays["L"].update(psi=self.psi.x.array, psi_n=self.psi_n.x.array)
        arrays["W1"] = arrays["W0"]
        return self._ckpt_groups, arrays

    def save_checkpoint(self, directory, meta: dict) -> None:
        """Everything a step reads: the BDF2 levels U_n, U_{n-1}, φ and φ_n (each rank its owned
        values, keyed independently of the partition: `continuum.fem.checkpoint`), the tracked
        grain volume and the last correction, t. Written under temporary names and renamed, so
        that an interruption leaves the previous checkpoint; ``meta`` (the caller's loop state,
        JSON) goes with it from rank 0."""
        import json
        import os
        from pathlib import Path

        from continuum.fem import checkpoint as ck
        d = Path(directory)
        r = self.comm.rank
        tmp = d / f"checkpoint.{r}.tmp.npz"
        np.savez(tmp, **ck.save_groups(*self._checkpoint_groups()))
        os.replace(tmp, d / f"checkpoint.{r}.npz")
        if r == 0:
            full = {"ranks": self.comm.size, "ndofs": int(self.W.dofmap.index_map.size_global),
                    "front": {**{k: getattr(self, k) for k in self._SCALARS},
                              "V_out": self.V_out, "V_out_since": self.V_out_since,
                              "mist_returned": self.mist_returned,
                              "droplets_returned": self.droplets_returned,
                              "V_forced": self.V_forced}, **meta}
            with open(d / "checkpoint.tmp.json", "w") as fh:
                json.dump(full, fh, default=float)
            os.replace(d / "checkpoint.tmp.json", d / "checkpoint.json")
            # the parts of a checkpoint written on more ranks before (a run resumed on fewer):
            # never read (checkpoint.json says how many), but a copy of the directory should
            # not carry a stale state
            for f in d.glob("checkpoint.*.npz"):
                k = f.name.split(".")[1]
                if k.isdigit() and int(k) >= self.comm.size:
                    f.unlink()
        self.comm.Barrier()

    def load_checkpoint(self, directory, remap: bool = False, extend_upstream: bool = False,
                        extend_top: bool = False) -> dict:
        """Restore a `save_checkpoint` state (U ← U_n) on any number of ranks; returns the
        caller's meta. ``remap``: the checkpoint is of another mesh covering this one (a finer
        window, other rows): the fields are interpolated (`checkpoint.remap_groups`), and the
        grain volume's bookkeeping restarts from the remapped state (its volume change from the
        checkpoint's is ``self.remap_volume_change``). ``extend_upstream`` (with ``remap``): this
        domain may start further upstream; the old inflow column's state is continued there.
        ``extend_top`` (with ``remap``): this domain may be taller; the new rows are light fluid
        (ψ = 0, φ = -phi_cap) with the old top row's velocity, continued upward (the first solve
        makes it this domain's)."""
        import json
        from pathlib import Path

        from continuum.fem import checkpoint as ck
        d = Path(directory)
        with open(d / "checkpoint.json") as fh:
            meta = json.load(fh)
        parts = [np.load(d / f"checkpoint.{r}.npz") for r in range(meta["ranks"])]
        if remap:
            groups, arrays = self._checkpoint_groups()
            dg_p = self.s.pressure == "discontinuous"
            old_dg = np.any(np.concatenate([z["W1__keys"] for z in parts])[:, 2] != -1.0)
            keep = [g for g in groups if not (g[0] == "W1" and (dg_p or old_dg))]
            ck.remap_groups(keep, arrays, parts, str(d), extend_upstream=extend_upstream,
                            extend_top=extend_top)
            if len(keep) < len(groups):
                self._remap_pressure(parts, str(d), extend_upstream, old_dg, extend_top)
            if extend_top:
                z_old = float(np.concatenate([z["L__keys"] for z in parts])[:, 1].max())
                above = self.L.tabulate_dof_coordinates()[:, 1] > z_old + 1e-9
                self.phi.x.array[above] = self.phi_n.x.array[above] = -self.s.phi_cap
                if self.conservative:
                    self.psi.x.array[above] = self.psi_n.x.array[above] = 0.0
        else:
            ck.load_groups(*self._checkpoint_groups(), parts, str(d))
        for f in (self.U_n, self.U_nm1, self.phi, self.phi_n, self.psi, self.psi_n):
            f.x.scatter_forward()
        self.U.x.array[:] = self.U_n.x.array
        for k in self._SCALARS:
            v = meta["front"][k]
            setattr(self, k, int(v) if k == "n_trapped" else float(v))
        # the outflow by boundary (checkpoints before the twenty-second session: counted from
        # the loaded state; the volume's change before it is in mass_error all the same)
        self.V_out = {g: float(v) for g, v in meta["front"].get("V_out", {}).items()}
        self.V_out_since = float(meta["front"].get("V_out_since", self.t))
        self.mist_returned = float(meta["front"].get("mist_returned", 0.0))
        self.droplets_returned = float(meta["front"].get("droplets_returned", 0.0))
        self.V_forced = float(meta["front"].get("V_forced", 0.0))
        if remap:
            # the old mesh's tracked volume is not this mesh's integral of the same state
            v_old = self.V_target
            self.V_target = self.volume()
            self.volume_defect, self.shift = 0.0, 0.0
            self.restart_volume_count()
            self.remap_volume_change = self.V_target / v_old - 1.0
        self.set_advecting_velocity()
        return meta

    def _remap_pressure(self, parts, where, extend_upstream, old_dg, extend_top=False) -> None:
        """The remap's pressure where one of the two meshes' pressure is discontinuous: the old
        continuous pressure interpolated onto a Q1 space of this mesh, then into this pressure
        space; an old discontinuous pressure is not remapped (0: Newton's first guess only,
        since BDF2 keeps the velocity's levels, not the pressure's)."""
        from continuum.fem import checkpoint as ck
        Vp, m = self.W.sub(1).collapse()
        m = np.asarray(m)
        targets = {"U_n": self.U_n, "U_nm1": self.U_nm1}
        if old_dg:
            for f in targets.values():
                f.x.array[m] = 0.0
            return
        vals = {k: fem.Function(self.L) for k in targets}     # L is this mesh's Q1 space
        ck.remap_groups([ck.plain_group(self.L, "W1")], {"W1": {k: v.x.array for k, v in vals.items()}},
                        parts, where, extend_upstream=extend_upstream, extend_top=extend_top)
        for k, f in targets.items():
            vals[k].x.scatter_forward()
            p = fem.Function(Vp)
            p.interpolate(vals[k])
            f.x.array[m] = p.x.array[:len(m)]

    # ------------------------------------------------------------ columns
    def columns(self) -> dict:
        """h, q (front frame), α (lab frame), mean u per column."""
        s = self.s
        uu = self.probe(self.U.sub(0).collapse())
        nx, nzg = len(self.col_x), len(self.col_z)
        # the flow's grains H(φ) (either interface; `grain_fraction`)
        Hs = heaviside_np(self.probe(self.phi), s.ls_width / s.nz).reshape(nx, nzg)
        ux = uu[:, 0].reshape(nx, nzg)
        w = self.col_w[None, :]
        h = (Hs * w).sum(axis=1)
        q = (Hs * ux * w).sum(axis=1)
        ul = ux + self.c
        m1 = (Hs * ul * w).sum(axis=1)
        m2 = (Hs * ul * ul * w).sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            alpha = np.where(m1 > 0, h * m2 / m1**2, np.nan)
            umean = np.where(h > 0, m1 / h, np.nan)
        out = {"xi": self.col_x, "h": h, "q": q, "alpha": alpha, "u_mean": umean}
        # the column's mean inertial number (Eq. defI, `bagnold.mean_inertial_number`) and local
        # Froude number ū/sqrt(h cos θ), as the moving layer's (`front.TravellingFront.columns`),
        # of the flow's grains: ū the H(φ)-weighted lab-frame mean over their depth h = ∫H(φ)
        with np.errstate(divide="ignore", invalid="ignore"):
            out["I_mean"] = np.where(h > 0, bagnold.mean_inertial_number(
                umean, h, self.theta, self.d_over_h, self.case.phi, g=1.0), np.nan)
            out["froude_local"] = np.where(h > 0, umean / np.sqrt(h * math.cos(self.theta)), np.nan)
        if self.conservative:
            # h and q of the conserved ψ (what the transport balances: its column flux is the
            # steady-state check); α and ū of the flow's grains H(φ) (ψ's tanh tails add the
            # light fluid's speed: +0.01 in the body, +0.06 at H = 0.4 at Fr = 0.5; measured).
            # The H(φ)-weighted q was 0.004 below ψ's there, which is uniform to 3e-4
            P = self.probe(self.psi).reshape(nx, nzg)
            out.update(h_flow=h, h=(P * w).sum(axis=1), q=(P * ux * w).sum(axis=1))
        return out

    def stress_columns(self, dt: float | None = None) -> dict:
        """The depth integrals of the exact momentum balance that the Saint-Venant reading
        approximates, per column over the whole height (grains and light fluid: the mixture's
        momentum equation integrated from the bed to the top has no interface terms; units
        ρ_b g h∞², as `front.TravellingFront.stress_columns`): S = ∫ (p - 2η ∂u/∂x) dz (-∫σ_xx),
        its hydrostatic value w cos θ h²/2 (h = ∫ H(φ) dz the grains' depth; p is relative to the
        light fluid's hydrostatic state, so the grains weigh w = 1 - r), the momentum's fluxes
        m1 = ∫ ρ u dz and m2 = ∫ ρ u² dz (lab frame), the convective term as the solver has it,
        A = ∫ ρ u·∇u_x dz (front frame), and at the bed (z = 0⁺) the shear τ_b (the weak
        form's bed traction: the no-slip penalty and the Coulomb zone; η (∂u/∂z + ∂w/∂x) where
        the bed has no such term), p and I (collective). Steady in the front's frame, with the
        top traction-free:

            A + S' = w h sin θ - τ_b,

        so τ_b/(w h cos θ) = tan θ - (A + S')/(w h cos θ), which the Saint-Venant reading
        (`travelling.front_rheometry`) approximates with A = (α h c²)' - c² h' and
        S = cos θ h²/2. A = m2' - c m1' only where ρ is carried by the flow: the flow's crossing
        of the diffuse contour (docs/front.md) adds ∫ u_x u·∇ρ dz.

        ``dt`` (the last accepted step, called after `accept`): also the time term
        T = ∫ ρ ∂u/∂t dz by the step's backward difference (U_n − U_nm1)/dt, so that on a
        transient state T + A + S' = w h sin θ − τ_b (to the step's O(dt) against the solver's
        BDF2), and its time mean over the snapshots of a front that is steady only on average
        closes too."""
        if not hasattr(self, "_stress_expr"):
            u, p = ufl.split(self.U)
            self._Vd = compat.discontinuous_space(self.msh, 2)
            rho = self.r + (1.0 - self.r) * self.H
            # the bed's shear: the weak form's (penalty and Coulomb zone) where it has one, else
            # the flow's own at z = 0⁺
            tau = getattr(self, "_tau_bed", None)
            tau = self.eta * (u[0].dx(1) + u[1].dx(0)) if tau is None else tau
            self._stress_expr = [compat.expression(e, self._Vd) for e in (
                p - 2.0 * self.eta * u[0].dx(0), rho * (u[0] * u[0].dx(0) + u[1] * u[0].dx(1)),
                tau, p, self.rf.I)]
            zb = 1e-9 * float(self.zs[-1])
            self._bed_probe = Probe(self.msh, np.array([[x, zb] for x in self.col_x]))
        vals = []
        for e in self._stress_expr:
            f = fem.Function(self._Vd)
            f.interpolate(e)
            vals.append(f)
        nx, nzg = len(self.col_x), len(self.col_z)
        r = float(self.s.rho_ratio)
        Hs = heaviside_np(self.probe(self.phi), self.s.ls_width / self.s.nz).reshape(nx, nzg)
        rho = r + (1.0 - r) * Hs
        ul = self.probe(self.U.sub(0).collapse())[:, 0].reshape(nx, nzg) + self.c
        w = self.col_w[None, :]
        h = (Hs * w).sum(axis=1)
        S = (self.probe(vals[0]).reshape(nx, nzg) * w).sum(axis=1)
        A = (self.probe(vals[1]).reshape(nx, nzg) * w).sum(axis=1)
        bed = [np.asarray(self._bed_probe(f)).reshape(nx) for f in vals[2:]]
        out = {"h_grains": h, "S": S, "S_hydrostatic": 0.5 * (1.0 - r) * math.cos(self.theta) * h**2,
               "A": A, "m1": (rho * ul * w).sum(axis=1), "m2": (rho * ul * ul * w).sum(axis=1),
               "tau_b": bed[0], "p_bed": bed[1], "I_bed": bed[2], "weight": 1.0 - r, "c": self.c}
        if dt is not None:
            u_old = self.probe(self.U_nm1.sub(0).collapse())[:, 0].reshape(nx, nzg) + self.c
            out["T"] = (rho * (ul - u_old) * w).sum(axis=1) / float(dt)
        return out

    # ------------------------------------------------------------ output
    def grain_fraction_field(self):
        """The grain fraction as a Q1 Function: ψ (conservative interface), else H(φ) at the
        nodes, interpolated between them (`columns` and `profiles` take H of the interpolated φ
        instead, which the flow sees)."""
        if self.conservative:
            return self.psi
        f = fem.Function(self.L)
        f.x.array[:] = heaviside_np(self.phi.x.array, self.s.ls_width / self.s.nz)
        return f

    def output_fields(self) -> dict:
        """Degree-1 Functions (nondimensional, `results.write_fields` makes them SI) for
        ParaView and `continuum inspect`: ``velocity`` in the lab frame (u + c e_ξ: the bed moves
        at -c in the front's frame), ``velocity_front`` (u), ``pressure`` (relative to the light
        fluid's hydrostatic state), ``psi`` (the grain fraction: `grain_fraction_field`), ``phi``
        (the signed distance to the interface, > 0 in the grains), and the momentum equation's
        own ``I`` (μ(I)'s inertial number, `flow.rheofields`: meaningless in the light fluid,
        where p₊ → δ_p), ``eta`` ((1 - H) η_a + H μ(I) p₊/|γ̇|_ε) and ``gamma_dot``, interpolated at
        the Q1 nodes (collective)."""
        if not hasattr(self, "_derived"):
            self.V1v = compat.vector_space(self.msh, 1)
            self._derived = {n: compat.expression(e, self.L) for n, e in
                             (("I", self.rf.I), ("eta", self.eta), ("gamma_dot", self.rf.gamma_dot))}
            self._p_expr = compat.expression(ufl.split(self.U)[1], self.L)   # P1disc or Q1
        u = self.U.sub(0).collapse()
        out = flow.degree1_fields(self.V1v, self.L, u, self._p_expr, self._derived, u_shift=self.c)
        front = fem.Function(self.V1v, name="velocity_front")
        front.interpolate(u)
        psi = fem.Function(self.L, name="psi")
        psi.x.array[:] = self.grain_fraction_field().x.array
        phi = fem.Function(self.L, name="phi")
        phi.x.array[:] = self.phi.x.array
        # (velocity, velocity_front, pressure, psi, phi, I, eta, gamma_dot)
        return {"velocity": out.pop("velocity"), "velocity_front": front, "pressure": out.pop("pressure"),
                "psi": psi, "phi": phi, **out}

    def profiles(self, stations, per_row: int = 4) -> dict:
        """Lab-frame u(z) and the grain fraction ψ(z) over the whole height at stations ξ
        (nondimensional; collective): {ξ: (z, u, ψ)}, ``per_row`` equal intervals in each row of
        the mesh. ψ is `columns`' weight: the conservative interface's ψ, linear in z within a
        cell (u is quadratic), so that composite Simpson per row integrates ψ u exactly and
        ∫ψ u dz at a column midpoint is `columns`' q + c h to round-off; the level set's H(φ(z)),
        to the quadrature's accuracy."""
        k = np.arange(per_row)[None, :] / per_row
        z = np.append((self.zs[:-1, None] + k * np.diff(self.zs)[:, None]).ravel(), self.zs[-1])
        zp = z.copy()
        # the ends pulled inside by a relative 1e-12 (round-off cannot put them outside the mesh)
        zp[0], zp[-1] = 1e-12 * self.zs[-1], self.zs[-1] * (1.0 - 1e-12)
        xs = np.asarray(stations, dtype=float)
        P = Probe(self.msh, np.array([[x, zz] for x in xs for zz in zp]))
        u = P(self.U.sub(0).collapse())[:, 0].reshape(len(xs), -1) + self.c
        f = (P(self.psi) if self.conservative
             else heaviside_np(P(self.phi), self.s.ls_width / self.s.nz)).reshape(len(xs), -1)
        return {float(x): (z.copy(), u[i], f[i]) for i, x in enumerate(xs)}
