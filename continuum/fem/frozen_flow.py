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
from continuum.physics.twophase import (capsule_distance, capsule_flow, wedge_flow, wedge_height,
                                        windowed_normal_flux)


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
