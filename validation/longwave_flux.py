"""The long-wave flux law q = q0(h) - ν h_x of continuum.physics.longwave against the FEM.

A μ(I) layer whose surface carries a gentle Gaussian bump, h(x) = 1 + A exp(-((x - L/2)/w)²),
is frozen (the mesh does not move) and the steady flow is solved on it with the FEM solver of
the Bagnold issue (continuum.fem.layer, Q2–Q1, the ends uniform Bagnold). With the shape fixed,
h_t = 0, so the expansion applies with c_w = 0 (inertia on) or with the inertia off (Stokes):

    ν_Stokes = (a/m) [2/5 + (3/10) t m - (3/5) t²],   ν(0) = ν_Stokes + (a/m)(7/90) a²

(units h∞ sqrt(g h∞ cos θ); a = 5 Fr/2). The column flux q(x) = ∫ u dz is measured at stations;
its part odd about the bump's centre is -ν h_x + O(A³, (A/w)³), and ν is its least-squares
coefficient. The same fit without the pressure term (3/10) t m - (3/5) t² (what a hydrostatic
depth average keeps) is printed for contrast.

Writes results/longwave_flux/: flux.csv (x, h, h_x, q, q0(h)), summary.json (ν measured and
predicted for each case, relative differences), flux.png.

Run:  python validation/longwave_flux.py [--nz 12] [--dx 0.5] [--out DIR]   (~1-2 min)
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
from mpi4py import MPI

# the checkout's package without `pip install -e` too: the suite runs this script under mpirun
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from continuum.cases import BagnoldCase  # noqa: E402
from continuum.fem.layer import BagnoldLayer  # noqa: E402
from continuum.fem.probes import Probe, gauss_line  # noqa: E402
from continuum.physics import longwave as lw  # noqa: E402


def bump(x, L, A, w):
    """h, h_x and h_xxx of the Gaussian bump."""
    y = (x - 0.5 * L) / w
    g = np.exp(-y * y)
    return 1.0 + A * g, -2.0 * A * y / w * g, A * (-8.0 * y**3 + 12.0 * y) / w**3 * g


class FrozenBump:
    """One Froude number: the layer mesh, re-shaped for each amplitude, solved from the last
    solution (continuation: Newton from the uniform flow fails on the inertial bumps)."""

    def __init__(self, froude, L, dx, nz, w, comm):
        base = BagnoldCase()
        d = base.h * 0.4 * math.sqrt(base.phi) * base.rheo.inverse(math.tan(base.theta)) / froude
        self.case = BagnoldCase(d=d, nz=nz, nx=int(round(L / dx)), length_over_h=L)
        self.layer = BagnoldLayer(self.case, comm)
        self.Z = self.layer.msh.geometry.x[:, 1].copy()
        self.L, self.w, self.nz = L, w, nz
        self.layer.initial_guess("exact")
        self.layer.k.inertia.value = 0.0
        self.layer.solve_steady(initial=None)
        self.q0_1 = self.flux(np.array([0.5 * L]), np.ones(1))[0]   # the FEM's own uniform flux

    def flux(self, xs, hs):
        zg, wg = gauss_line(np.linspace(0.0, 1.0, self.nz + 1), 4)
        pts = np.column_stack([np.repeat(xs, zg.size), (hs[:, None] * zg[None, :]).ravel()])
        ux = Probe(self.layer.msh, pts)(self.layer.velocity())[:, 0].reshape(xs.size, zg.size)
        return (ux * wg[None, :]).sum(axis=1) * hs

    def measure(self, inertia, A):
        X = self.layer.msh.geometry.x
        X[:, 1] = self.Z * bump(X[:, 0], self.L, A, self.w)[0]
        self.layer.k.inertia.value = 1.0 if inertia else 0.0
        rep = self.layer.solve_steady(initial=None)
        xs = np.linspace(0.5 * self.L - 3 * self.w, 0.5 * self.L + 3 * self.w, 241)
        hs, hx, hxxx = bump(xs, self.L, A, self.w)
        q = self.flux(xs, hs)
        q0 = self.q0_1 * hs**2.5      # uniform flow of depth h: q ∝ h^{5/2}, exact for Bagnold
        r_odd = 0.5 * ((q - q0) - (q - q0)[::-1])
        # odd part: -ν h_x + β h_xxx (the next order of the expansion, O(1/w²) relative)
        M = np.column_stack([-hx, hxxx])
        (nu, beta), *_ = np.linalg.lstsq(M, r_odd, rcond=None)
        nu1 = -float(np.sum(r_odd * hx) / np.sum(hx * hx))
        scale = math.sqrt(math.cos(self.case.theta))   # FEM velocities are in sqrt(g h) units
        return {"nu_fem": float(nu) / scale, "nu_fem_first_order_fit": nu1 / scale,
                "newton": rep.get("iterations"), "dofs": self.layer.ndofs,
                "x": xs, "h": hs, "h_x": hx, "q": q, "q0": q0}


def theory(case, froude, inertia):
    """(ν predicted, ν without the pressure term) for the frozen shape (c_w = 0)."""
    full = lw.mu_i_nu_closed_form(case.rheo, case.theta, froude, c_wave=0.0)
    ak, mm, tt = 2.5 * froude, lw.friction_m(case.rheo, case.theta), math.tan(case.theta)
    inert = (ak / mm) * 7.0 / 90.0 * ak * ak
    pressure = (ak / mm) * (0.3 * tt * mm - 0.6 * tt * tt)
    pred = full if inertia else full - inert
    return pred, pred - pressure


def run(froudes, inertias, A, width, dx, nz, comm, log=print):
    """ν at amplitudes A/2 and A, extrapolated to A → 0 (the odd part of q - q0 carries an
    O(A) term, ν'(h) (h - 1) h_x), against the expansion."""
    L = 8.0 * width
    rows, last = [], None
    for fr in froudes:
        fb = FrozenBump(fr, L, dx, nz, width, comm)
        for inertia in inertias:
            m_half = fb.measure(inertia, 0.5 * A)
            m_full = fb.measure(inertia, A)
            nu0 = 2.0 * m_half["nu_fem"] - m_full["nu_fem"]
            pred, nopress = theory(fb.case, fr, inertia)
            row = {"froude": fr, "inertia": inertia, "nu_fem_half_amplitude": m_half["nu_fem"],
                   "nu_fem_amplitude": m_full["nu_fem"], "nu_fem": nu0, "nu_theory": pred,
                   "rel_diff": nu0 / pred - 1.0, "nu_theory_without_pressure_term": nopress,
                   "rel_diff_without_pressure_term": nu0 / nopress - 1.0,
                   "newton_iterations": [m_half["newton"], m_full["newton"]], "dofs": m_full["dofs"]}
            rows.append(row)
            log(f"Fr {fr:.2g} {'inertia' if inertia else 'Stokes '}: nu FEM {m_half['nu_fem']:.5g} (A/2), "
                f"{m_full['nu_fem']:.5g} (A) -> {nu0:.5g}; expansion {pred:.5g} ({row['rel_diff']:+.2%}); "
                f"without its pressure term {nopress:.5g} ({row['rel_diff_without_pressure_term']:+.1%})")
            last = m_full
    return rows, last


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nz", type=int, default=12)
    ap.add_argument("--dx", type=float, default=0.5)
    ap.add_argument("--amplitude", type=float, default=0.04)
    ap.add_argument("--width", type=float, default=96.0)
    ap.add_argument("--froude", type=float, nargs="+", default=[0.3, 1.0])
    ap.add_argument("--out", default="results/longwave_flux")
    a = ap.parse_args()
    comm = MPI.COMM_WORLD
    for name, v, lo, hi in (("amplitude", a.amplitude, 0.0, 0.2), ("width", a.width, 4.0, 1e4),
                            ("dx", a.dx, 0.0, 0.25 * a.width), ("nz", a.nz, 1, 200)):
        if not (lo < v <= hi):
            if comm.rank == 0:
                print(f"longwave_flux: {name} = {v}: valid range is ({lo}, {hi}]", file=sys.stderr)
            return 2
    log = (lambda s: print(s, flush=True)) if comm.rank == 0 else (lambda s: None)
    t0 = time.perf_counter()
    rows, last = run(a.froude, (False, True), a.amplitude, a.width, a.dx, a.nz, comm, log)
    if comm.rank == 0:
        os.makedirs(a.out, exist_ok=True)
        with open(os.path.join(a.out, "flux.csv"), "w") as f:
            f.write("x,h,h_x,q,q0\n")
            for v in zip(last["x"], last["h"], last["h_x"], last["q"], last["q0"]):
                f.write(",".join(f"{x:.10g}" for x in v) + "\n")
        summary = {"cases": rows, "nz": a.nz, "dx": a.dx, "width": a.width, "amplitude": a.amplitude,
                   "length": 8.0 * a.width, "wall_time_s": time.perf_counter() - t0,
                   "max_abs_rel_diff": max(abs(r["rel_diff"]) for r in rows)}
        with open(os.path.join(a.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=1)
        _figure(rows, last, os.path.join(a.out, "flux.png"))
        log(f"max |relative difference| {summary['max_abs_rel_diff']:.2%}, wall {summary['wall_time_s']:.0f} s")
    return 0


def _figure(rows, last, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    x = last["x"] - 0.5 * (last["x"][0] + last["x"][-1])
    ax[0].plot(x, last["q"] - last["q0"], label="FEM q − q0(h)")
    ax[0].set_xlabel("x / h∞"); ax[0].set_ylabel("flux excess (units of sqrt(g h∞) h∞)")
    ax[0].legend(); ax[0].set_title("frozen bump, last case")
    lab = [f"Fr {r['froude']:g}\n{'inertia' if r['inertia'] else 'Stokes'}" for r in rows]
    i = np.arange(len(rows))
    ax[1].bar(i - 0.25, [r["nu_fem"] for r in rows], 0.25, label="FEM (A → 0)")
    ax[1].bar(i, [r["nu_theory"] for r in rows], 0.25, label="long-wave expansion")
    ax[1].bar(i + 0.25, [r["nu_theory_without_pressure_term"] for r in rows], 0.25,
              label="without the pressure term")
    ax[1].set_xticks(i); ax[1].set_xticklabels(lab); ax[1].set_ylabel("ν")
    ax[1].legend(fontsize=8)
    fig.tight_layout(); fig.savefig(path, dpi=120); plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
