r"""The conservative interface alone, under a prescribed flow whose streamline is known exactly.

On a steady front the interface is a streamline, u·n = 0, and that is the issue's kinematic
criterion (max |u·n|/c < 1e-3). On the two-phase front the interface is the ψ = 1/2 contour of
the grain fraction ψ, transported by (2c) and sharpened by (C) (`continuum.fem.twophase`), and
the measured crossing of that contour, pointwise 0.1 c and 2–6e-3 c averaged over 1 h∞ bins on
the stationary Fr 0.5 front (docs/front.md), mixes two things: the flow's own error and the
interface scheme's. This check takes the flow out. The velocity is prescribed,

    u = ∇⊥Ψ,   Ψ'(d) = U (1 + d/R) exp(-(d/R)²),   d = -capsule_distance             (F)

(`physics.twophase.capsule_flow`): divergence-free, with every level set of the distance to a
capsule (the grains: a body with a flat top and bottom and a half-disc end of radius R, reaching
upstream past the inflow) a streamline, the speed along the capsule's boundary U = c, the top
moving towards +ξ and the bottom back, as a front's surface and bed flow do in its frame. The
exact interface is the capsule's boundary and it is steady, so whatever the scheme's ψ = 1/2
contour does is the scheme's error: its crossing u·n/c (pointwise, and averaged over bins of ξ on
the top and the bottom separately, as `windowed_normal_flux` does on a front), its offset |d|
from the exact boundary, its speed, and the column budget's grain flux. What it found
(docs/front.md, "The contour's crossing on an exact streamline"): the position and the column
flux converge at second order; the crossing does not (0.1 c pointwise, 1.5e-3 c per 1 h∞ bin at
nz 20 and 40), because ε is a fixed number of cells; with one ε in h∞ it converges, at an O(ε)
error in the position.

The wedge (`FrozenWedge`, `physics.twophase.wedge_flow`): a front-like flow whose contact point
is a stagnation point, so the exact contact point stands still; the diffuse one creeps ahead by
itself (0.14 c at nz 10, first order).

The travelling packet (`FrozenPacket`, `physics.twophase.packet_flow`): a flat layer whose
surface carries a Gaussian packet of waves at a prescribed speed, exactly (every level set of
z (1 - η(x - C t)) a streamline in the packet's frame): the contour's amplitude and phase against
the exact surface's measure the scheme's damping and phase speed of a travelling surface wave, the
kinematic part of the forced-wave check (docs/layer_stability.md §10-12).

Lengths in h∞, times in h∞/sqrt(g h∞), velocities in sqrt(g h∞): the mesh is the front's
(`TwoPhaseSettings`, uniform columns dx, rows 1/nz, no bed rows), its ε of (C) the front's
(cls_eps cells along n), its c the Fr 0.5 case's (only the speed scale).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from continuum.errors import ParameterError, require_positive
from continuum.physics.twophase import (capsule_distance, capsule_flow, packet_flow, packet_height,
                                        packet_surface, wedge_flow, wedge_height, windowed_normal_flux)


@dataclass(frozen=True)
class FrozenCapsule:
    """The frozen-flow check's parameters (h∞ units; dx = ``dx_cells`` / nz, rows 1/nz).

    The capsule reaches upstream past the domain (its axis from x1 = -length_up - 10 to x2):
    its top z = zc + R = 1 enters through the upstream boundary with the grains' sharp inflow
    value (ψ = 1 below z = 1, as on the fronts), its bottom leaves there, and every streamline
    near the interface is open. On a closed capsule the start-up's disturbance of the contour
    went round and round (a period of 35 time units) and set the largest bin wherever it was."""

    nz: int = 10
    dx_cells: float = 1.25      # columns in units of 1/nz: 0.125 × 0.1 cells at nz 10
    x2: float = 2.0             # the capsule's downstream end: its axis ends at (x2, zc)
    zc: float = 0.6
    R: float = 0.4              # the end's radius, and the capsule's half-thickness
    t_end: float = 40.0
    dt: float = 0.05
    bin_width: float = 1.0      # the crossing's bins along ξ (h∞), as on the fronts
    inflow_skip: float = 1.0    # the bins leave out ξ < -length_up + inflow_skip (the inflow's
                                # sharp ψ relaxing to the compression's profile)
    cls_eps: float = 0.5        # ε of (C) in cells along n, the fronts' value
    cls_eps_abs: float | None = None   # or one ε in h∞ everywhere (the profile resolved better
                                # and better as the cells shrink)

    # the front's domain, around the capsule: (-length_up, length_down) × (0, height)
    length_up: float = 4.0
    length_down: float = 4.0
    height: float = 1.5

    def __post_init__(self):
        if not isinstance(self.nz, int) or self.nz < 4:
            raise ParameterError("nz", self.nz, "integers >= 4")
        for name in ("dx_cells", "R", "t_end", "dt", "bin_width", "cls_eps", "length_up", "length_down"):
            require_positive(name, getattr(self, name))
        if abs(self.zc + self.R - 1.0) > 1e-12:
            # the inflow's grains are those below z = 1
            raise ParameterError("zc", self.zc, f"1 - R = {1.0 - self.R:g} h_inf (the top at z = 1)")
        if not self.R < self.zc:
            raise ParameterError("R", self.R, f"(0, zc = {self.zc:g}) h_inf")
        # the flow (F) decays as exp(-(d/R)²): 3 R clear of the downstream end leaves < 1e-3 U there
        lo, hi = -self.length_up + self.inflow_skip + self.bin_width, self.length_down - 4 * self.R
        if not lo <= self.x2 <= hi:
            raise ParameterError("x2", self.x2, f"[{lo:g}, {hi:g}] h_inf (the end 3 R clear of the outflow)")
        if not 0.0 < self.dt <= self.t_end:
            raise ParameterError("dt", self.dt, f"(0, t_end = {self.t_end:g}]")
        if self.cls_eps_abs is not None:
            require_positive("cls_eps_abs", self.cls_eps_abs)

    @property
    def dx(self) -> float:
        return self.dx_cells / self.nz

    @property
    def geometry(self) -> tuple:
        """(x1, x2, zc, R) of `physics.twophase.capsule_distance`."""
        return (-self.length_up - 10.0, self.x2, self.zc, self.R)


def _binned_top_bottom(P: np.ndarray, zc: float, width: float, xi_min: float) -> dict:
    """The largest |bin mean| of u·n over the top (z > zc) and the bottom separately: bins
    along ξ would otherwise add the top's crossing to the bottom's at the same ξ."""
    best = {"max": 0.0, "xi": float("nan"), "part": ""}
    far = P[:, 0] >= xi_min
    for part, keep in (("top", far & (P[:, 1] > zc)), ("bottom", far & (P[:, 1] <= zc))):
        if keep.any():
            b = windowed_normal_flux(P[keep, 0], P[keep, 2], P[keep, 3], width)
            if b["max"] > best["max"]:
                best = {"max": b["max"], "xi": b["xi"], "part": part}
    return best


def _frozen_front(p, dx: float, velocity, phi0, comm, **settings):
    """The front's mesh (uniform columns dx, rows 1/p.nz, no bed rows) with the conservative
    interface, the flow prescribed (``velocity``: (x, c) -> (u, w)) and ψ at the discrete equilibrium
    of (C) around the zero contour of ``phi0`` (x -> φ, > 0 in the grains)."""
    from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
    from continuum.front_case import FrontCase

    s = TwoPhaseSettings(length_up=p.length_up, length_down=p.length_down, height=p.height,
                         refine_up=p.length_up, dx_front=dx, dx_max=dx, nz=p.nz, bed_refine=1,
                         interface="conservative", **settings)
    # the Fr 0.5 case: only its speed c, the flow's scale
    tp = TwoPhaseFront(FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3), s, comm)
    tp.set_flow(lambda x: np.vstack(velocity(x, tp.c)))
    tp.phi.interpolate(phi0)
    tp.phi.x.array[:] = tp.signed_distance(tp.phi.x.array)
    tp.phi.x.scatter_forward()
    tp.start_interface()
    return tp


def run(p: FrozenCapsule, comm=MPI.COMM_WORLD, every: float = 1.0, log=None) -> dict:
    """March the conservative interface under (F) from the exact capsule to ``t_end`` and
    measure its contour against the exact one (collective; the same dict on every rank).
    ``every``: the history's interval (time units); ``log``: a callable for progress lines."""
    geo = p.geometry
    tp = _frozen_front(p, p.dx, lambda x, c: capsule_flow(x[0], x[1], *geo, c),
                       lambda x: capsule_distance(x[0], x[1], *geo), comm,
                       cls_eps=p.cls_eps, cls_eps_abs=p.cls_eps_abs)

    def measure():
        r = tp.contour_normal_velocity(profile=True)
        P = r["profile"]
        off = np.abs(capsule_distance(P[:, 0], P[:, 1], *geo))
        xi_min = -p.length_up + p.inflow_skip
        b = _binned_top_bottom(P, p.zc, p.bin_width, xi_min)
        # the pointwise largest away from the inflow too (its sharp ψ reads 0.1 c there)
        far = np.nonzero(P[:, 0] >= xi_min)[0]
        j = far[int(np.argmax(np.abs(P[far, 2])))]
        return {"t": tp.t, "un_max": float(abs(P[j, 2])), "un_xi": float(P[j, 0]), "un_z": float(P[j, 1]),
                "un_max_all": r["max"],
                "binned_max": b["max"], "binned_xi": b["xi"], "binned_part": b["part"],
                "offset_max": float(off.max()), "offset_mean": float(np.sum(off * P[:, 3]) / np.sum(P[:, 3])),
                "contour_speed": speed,
                "volume_defect": tp.volume() / tp.V_target - 1.0}, P

    n_steps = int(math.ceil(p.t_end / p.dt - 1e-9))
    k_every = max(1, int(round(every / p.dt)))
    speed = 0.0
    history = [measure()[0]]
    for n in range(1, n_steps + 1):
        dt = min(p.dt, p.t_end - tp.t)
        tp.interface_step(dt)
        speed = tp.accept(dt, n)          # the contour's speed over the step, in c
        if n % k_every == 0 or n == n_steps:
            history.append(measure()[0])
            if log is not None:
                h = history[-1]
                log(f"nz {p.nz} t {h['t']:.2f} un_max {h['un_max']:.3e} binned {h['binned_max']:.3e} "
                    f"offset {h['offset_mean']:.2e} speed {h['contour_speed']:.2e} dV {h['volume_defect']:.1e}")
    last, P = measure()
    # the column budget of the last step (`TwoPhaseFront.column_budget`): the exact solution's
    # grain flux across every column vanishes (Ψ is 0 on both crossings of the capsule's
    # boundary), so the scheme's is what SUPG and the compression carry, the floor of the
    # fronts' column-flux criterion (1e-3 c h∞) at a bend of radius R
    bud = tp.column_budget()
    far = bud["xi"] >= -p.length_up + p.inflow_skip
    k = int(np.argmax(np.abs(bud["flux"][far])))
    last.update(column_flux_max=float(abs(bud["flux"][far][k]) / tp.c), column_flux_xi=float(bud["xi"][far][k]),
                column_budget_closure=float(np.abs(bud["closure"]).max()))
    dofs = tp.L.dofmap.index_map.size_global
    return {"nz": p.nz, "dx": p.dx, "dz": 1.0 / p.nz, "c": tp.c, "eps": p.cls_eps / p.nz if p.cls_eps_abs is None else p.cls_eps_abs,
            "psi_dofs": int(dofs), "steps": n_steps, **last, "history": history, "profile": P}


def rates(results: list[dict], keys=("un_max", "binned_max", "offset_mean", "offset_max", "column_flux_max")) -> dict:
    """Observed orders log(e_coarse / e_fine) / log(h_coarse / h_fine) between successive
    resolutions (results ordered coarse to fine)."""
    out = {}
    for k in keys:
        out[k] = [math.log(a[k] / b[k]) / math.log(b["nz"] / a["nz"]) if a[k] > 0 and b[k] > 0 else float("nan")
                  for a, b in zip(results[:-1], results[1:])]
    return out


@dataclass(frozen=True)
class FrozenWedge:
    """The contact point under a frozen flow (`physics.twophase.wedge_flow`): a front of height 1
    whose surface falls as 1 - s² over ``length`` to a contact point at ``xc`` (slope
    2/length there), the bed and the surface streamlines, the contact point a stagnation point.
    The exact contact point stands still; the diffuse one's motion is the scheme's."""

    nz: int = 10
    dx_cells: float = 1.25
    length: float = 3.0
    xc: float = 1.0
    t_end: float = 10.0
    dt: float = 0.05
    length_down: float = 3.0
    height: float = 1.5
    cls_eps: float = 0.5        # ε of (C) in cells along n (the fronts' value),
    cls_eps_abs: float | None = None   # or one ε in h∞ everywhere

    def __post_init__(self):
        if not isinstance(self.nz, int) or self.nz < 4:
            raise ParameterError("nz", self.nz, "integers >= 4")
        for name in ("dx_cells", "length", "t_end", "dt", "length_down", "cls_eps"):
            require_positive(name, getattr(self, name))
        if self.cls_eps_abs is not None:
            require_positive("cls_eps_abs", self.cls_eps_abs)
        if not 0.0 < self.xc < self.length_down - 1.0:
            raise ParameterError("xc", self.xc, f"(0, length_down - 1 = {self.length_down - 1.0:g}) h_inf")
        if not 0.0 < self.dt <= self.t_end:
            raise ParameterError("dt", self.dt, f"(0, t_end = {self.t_end:g}]")

    @property
    def length_up(self) -> float:
        return self.length - self.xc + 2.0      # 2 h∞ of flat layer behind the slope's start


def run_wedge(p: FrozenWedge, comm=MPI.COMM_WORLD, every: float = 1.0, log=None) -> dict:
    """March the conservative interface under the wedge flow from the exact front; returns the
    contact points' history (the largest is the front's; more are holes and sheets) and the
    leading one's mean speed over the second half of the run, in c (collective)."""
    a = p.xc - p.length
    tp = _frozen_front(p, p.dx_cells / p.nz, lambda x, c: wedge_flow(x[0], x[1], a, p.xc, c),
                       lambda x: np.where(x[0] < p.xc, wedge_height(x[0], a, p.xc) - x[1],
                                          -np.hypot(x[0] - p.xc, x[1]) - 1e-3), comm,
                       cls_eps=p.cls_eps, cls_eps_abs=p.cls_eps_abs)
    n_steps = int(math.ceil(p.t_end / p.dt - 1e-9))
    k_every = max(1, int(round(every / p.dt)))
    hist = [(0.0, float(tp.contact_points().max()), len(tp.contact_points()))]
    for n in range(1, n_steps + 1):
        dt = min(p.dt, p.t_end - tp.t)
        tp.interface_step(dt)
        tp.accept(dt, n)
        if n % k_every == 0 or n == n_steps:
            cps = tp.contact_points()
            hist.append((tp.t, float(cps.max()) if len(cps) else float("nan"), len(cps)))
            if log is not None:
                log(f"wedge nz {p.nz} t {tp.t:.2f} contact {hist[-1][1]:.4f} ({len(cps)} points)")
    H = np.array(hist)
    late = H[:, 0] >= 0.5 * p.t_end
    speed = np.polyfit(H[late, 0], H[late, 1], 1)[0] / tp.c
    return {"nz": p.nz, "dx": p.dx_cells / p.nz, "dz": 1.0 / p.nz, "contact_speed": float(speed),
            "contact_start": float(H[0, 1]), "contact_end": float(H[-1, 1]),
            "volume_defect": tp.volume() / tp.V_target - 1.0, "history": H}


@dataclass(frozen=True)
class FrozenPacket:
    """A travelling wave packet under a frozen flow (`physics.twophase.packet_flow`): the front
    frame's Bagnold layer (mean ``u_mean``, the frame moving at it, so the bed at -u_mean and the
    surface at +2/3 u_mean) with η = a exp(-((x' - x0)/W)²) cos(k (x' - x0)), x' = x - C t.
    Defaults: the forced-wave check's Fr 1 body (ū = sqrt(cos 27°) in sqrt(g h∞)), its ω = 1.2
    wave at the theory's k and C = ω/Re k, on its upstream cells (dx 0.5, rows 0.1) and step.
    Each step is advected by the flow of its end, as the coupled step advects ψ with U^{n+1}."""

    nz: int = 10
    dx: float = 0.5
    dt: float = 0.05
    t_end: float = 15.0
    amplitude: float = 0.002    # the forced waves' (A = 0.003 of the flux: ~0.002 h∞); the gain is
                                # 1.23 here, 1.22 / 1.19 / 1.15 at a = 0.005 / 0.01 / 0.02 (the
                                # crossing is nonlinear in the displacement across a row)
    k: float = 1.1547
    speed: float = 1.2 / 1.1547
    x0: float = -25.0
    width: float = 8.0
    u_mean: float = math.sqrt(math.cos(math.radians(27.0)))
    cls_eps: float = 0.5
    contour: str = "linear"     # `TwoPhaseSettings.contour`
    contour_blend: float = 0.68
    length_up: float = 45.0
    length_down: float = 32.0
    height: float = 1.5
    z_min: float = 0.7          # the contour's points measured: the surface's, above this
    depth: float = 1.0          # the layer's depth D (h∞): 1, its surface on a row of nodes (the
                                # fronts' body); 1 + f/nz puts it a fraction f of a row above
                                # (the inflow's sharp ψ stays at z = 1: its step reaches the
                                # packet after ~30 time units)

    def __post_init__(self):
        if not isinstance(self.nz, int) or self.nz < 4:
            raise ParameterError("nz", self.nz, "integers >= 4")
        for name in ("dx", "dt", "t_end", "amplitude", "k", "width", "u_mean", "cls_eps",
                     "length_up", "length_down"):
            require_positive(name, getattr(self, name))
        if not self.amplitude < 0.2:
            raise ParameterError("amplitude", self.amplitude, "(0, 0.2) h_inf (a linear wave)")
        if not 1.0 <= self.depth < 1.0 + 1.0 / self.nz:
            raise ParameterError("depth", self.depth, f"[1, {1.0 + 1.0 / self.nz:g}) h_inf (within the row above z = 1)")
        lo = -self.length_up + 2.5 * self.width
        hi = self.length_down - 2.5 * self.width - self.speed * self.t_end
        if not lo <= self.x0 <= hi:
            raise ParameterError("x0", self.x0, f"[{lo:g}, {hi:g}] h_inf (the packet 2.5 W clear of "
                                 "both ends over the run)")
        if not 0.0 < self.dt <= self.t_end:
            raise ParameterError("dt", self.dt, f"(0, t_end = {self.t_end:g}]")

    @property
    def packet(self) -> tuple:
        return (self.amplitude, self.k, self.speed, self.x0, self.width)

    def profile(self, z):
        """The layer's velocity relative to the mesh: Bagnold (depth D) minus its mean, constant above."""
        s = np.clip(1.0 - np.asarray(z, dtype=float) / self.depth, 0.0, None)
        return self.u_mean * ((5.0 / 3.0) * (1.0 - s ** 1.5) - 1.0)


def packet_response(P: np.ndarray, t: float, p: FrozenPacket) -> complex:
    """R = A_c/A_e: the contour's complex amplitude on the packet's carrier, Σ L η e^{-ik(x' - x0)}
    env over the surface's contour segments (rows (ξ, z, ·, length) of
    `contour_normal_velocity`'s profile, z > z_min, within 2.5 W of the packet's centre), η = 1 - D/z
    (the exact surface's inverse), over the same sum of the exact η at the same points. |R| < 1:
    the scheme damped the wave; arg R/k: the contour's advance along x' (> 0: ahead)."""
    a, k, C, x0, W = p.packet
    xs = P[:, 0] - C * t - x0
    keep = (P[:, 1] > p.z_min) & (np.abs(xs) < 2.5 * W)
    if not keep.any():
        return complex("nan")
    xs, z, L = xs[keep], P[keep, 1], P[keep, 3]
    weight = L * np.exp(-(xs / W) ** 2) * np.exp(-1j * k * xs)
    exact = packet_height(P[keep, 0], t, *p.packet)[0]
    return complex(np.sum(weight * (1.0 - p.depth / z)) / np.sum(weight * exact))


def packet_column_response(xi: np.ndarray, h: np.ndarray, t: float, p: FrozenPacket) -> complex:
    """`packet_response` of a column depth h(ξ) (uniform columns): Σ (h - D) env e^{-ik(x' - x0)}
    over Σ (z_s - D) env e^{-ik(x' - x0)}, z_s the exact surface at the same ξ."""
    a, k, C, x0, W = p.packet
    xs = xi - C * t - x0
    keep = np.abs(xs) < 2.5 * W
    weight = np.exp(-(xs[keep] / W) ** 2) * np.exp(-1j * k * xs[keep])
    exact = packet_surface(xi[keep], t, *p.packet, p.depth) - p.depth
    return complex(np.sum(weight * (h[keep] - p.depth)) / np.sum(weight * exact))


def run_packet(p: FrozenPacket, comm=MPI.COMM_WORLD, every: float = 0.5, log=None) -> dict:
    """March the conservative interface under the packet's flow from the exact surface; returns
    R(t) (`packet_response`), the largest |z_c - z_s| over the measured contour, and the fits
    over the run's second half: the damping rate γ = -d ln|R|/dt and the contour's speed error
    d(arg R/k)/dt, also relative to C (collective; the same dict on every rank)."""
    def flow_at(t):
        return lambda x: packet_flow(x[0], x[1], t, *p.packet, p.profile)

    tp = _frozen_front(p, p.dx, lambda x, c: flow_at(0.0)(x), lambda x: packet_surface(x[0], 0.0, *p.packet, p.depth) - x[1],
                       comm, cls_eps=p.cls_eps, contour=p.contour, contour_blend=p.contour_blend)

    def measure():
        P = tp.contour_normal_velocity(profile=True)["profile"]
        R = packet_response(P, tp.t, p)
        a, k, C, x0, W = p.packet
        near = (P[:, 1] > p.z_min) & (np.abs(P[:, 0] - C * tp.t - x0) < 2.5 * W)
        err = np.abs(P[near, 1] - packet_surface(P[near, 0], tp.t, *p.packet, p.depth))
        col = tp.columns()
        Rp = packet_column_response(col["xi"], col["h"], tp.t, p)
        Rf = packet_column_response(col["xi"], col["h_flow"], tp.t, p)
        return (tp.t, R.real, R.imag, float(err.max()) if err.size else float("nan"),
                Rp.real, Rp.imag, Rf.real, Rf.imag)

    n_steps = int(math.ceil(p.t_end / p.dt - 1e-9))
    k_every = max(1, int(round(every / p.dt)))
    hist = [measure()]
    for n in range(1, n_steps + 1):
        dt = min(p.dt, p.t_end - tp.t)
        f = flow_at(tp.t + dt)
        tp.set_flow(lambda x: np.vstack(f(x)))
        tp.interface_step(dt)
        tp.accept(dt, n)
        if n % k_every == 0 or n == n_steps:
            hist.append(measure())
            if log is not None:
                t, rr, ri, e = hist[-1][:4]
                log(f"packet nz {p.nz} dx {p.dx:g} t {t:.2f} |R| {abs(complex(rr, ri)):.5f} "
                    f"arg R {math.atan2(ri, rr):+.5f} max|dz| {e:.2e} R_psi {complex(*hist[-1][4:6]):.5f} "
                    f"R_flow {complex(*hist[-1][6:8]):.5f}")
    H = np.array(hist)
    R = H[:, 1] + 1j * H[:, 2]
    R_psi, R_flow = H[:, 4] + 1j * H[:, 5], H[:, 6] + 1j * H[:, 7]
    late = H[:, 0] >= 0.5 * p.t_end

    def slope(y):       # over the run's second half (nan with fewer than 3 samples there); the
        # responses oscillate by a few % over ~6 time units, so short windows read that
        return float(np.polyfit(H[late, 0], y[late], 1)[0]) if late.sum() >= 3 else float("nan")

    gamma = -slope(np.log(np.abs(R)))
    drift = slope(np.unwrap(np.angle(R)) / p.k)
    return {"nz": p.nz, "dx": p.dx, "dt": p.dt, "k": p.k, "speed": p.speed, "amplitude": p.amplitude,
            "R_end": complex(R[-1]), "abs_R_end": float(abs(R[-1])),
            "damping_rate": float(gamma), "speed_error": float(drift),
            "speed_error_relative": float(drift / p.speed), "max_dz": float(np.nanmax(H[:, 3])),
            "R_psi_end": complex(R_psi[-1]), "R_flow_end": complex(R_flow[-1]),
            "gain": float(np.mean(np.abs(R_flow[late] / R_psi[late]))),
            "psi_damping_rate": -slope(np.log(np.abs(R_psi))),
            "psi_speed_error_relative": slope(np.unwrap(np.angle(R_psi)) / p.k) / p.speed,
            "volume_defect": tp.volume() / tp.V_target - 1.0, "history": H}
