"""The FEM's surface waves against the linear theory, explained: the interface scheme alone under a
frozen flow that carries a flat layer's surface as a travelling wave packet exactly
(`continuum.fem.frozen_flow.FrozenPacket`, `physics.twophase.packet_flow`), and the linear
theory with the gain it measures (`continuum.physics.layer_stability.with_surface_gain`;
docs/layer_stability.md §12).

Per case (columns dx, the theory's k and C = ω/Re k at the forcing frequency ω, Fr 1's body in
the front's frame, rows 0.1, dt 0.05, amplitude a) three responses on the packet's carrier, each
against the exact surface's: the ψ = 1/2 contour's points, ψ's column volume (what the transport
conserves) and the flow's column depth ∫H(φ) dz (what the momentum equations see). The gain
G = flow/ψ is how far the surface the flow sees moves per unit of grain volume. (The column
depths are read at the columns' midpoints, where a Q1 field is the mean of its two node lines:
both carry a factor cos(k dx/2), 0.96 at dx 0.5 and k 1.15, which the gain does not.) Then, per ω, the
spatial k of the theory with G = 1 and with the measured G, against the forced FEM runs' k
(docs/layer_stability.md §10).

Writes results/interface_packet/:
- packet.csv: one row per case (dx, omega, k, speed, amplitude, contour, gain, the ranges of
  ψ's response);
- history.csv: every case's responses against time;
- interface_packet.png: |R| against t (contour, ψ, flow), the gain per case, and k in the
  complex plane (theory, theory with the gain, FEM);
- summary.json: the rows, the theory's k and the FEM's, the settings.

Run:  python validation/interface_packet.py [--cases 0.5:1.2,0.5:2,0.25:2,0.25:2.7]
      [--t-end 10] [--amplitude 0.002] [--contour linear|logit] [--out results/interface_packet]
      (~40 s per case at dx 0.5, ~90 s at 0.25, serial)
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

#: the forced FEM runs' k at Fr 1 (docs/layer_stability.md §10): ω -> (k, the columns' dx)
FEM_FORCED = {1.2: (1.0637 + 0.0651j, 0.5), 2.0: (1.8058 + 0.2135j, 0.5), 2.7: (2.5502 + 0.4191j, 0.25)}
FROUDE = 1.0


def parse(argv):
    ap = argparse.ArgumentParser(prog="interface_packet", description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="0.5:1.2,0.5:2,0.25:2,0.25:2.7",
                    help="DX:OMEGA pairs, comma-separated (columns in h_inf, frequency in sqrt(g/h_inf))")
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--amplitude", type=float, default=0.002)
    ap.add_argument("--contour", default="linear", help="TwoPhaseSettings.contour: linear or logit")
    ap.add_argument("--out", default="results/interface_packet")
    a = ap.parse_args(argv)
    try:
        a.case_list = [tuple(float(v) for v in c.split(":")) for c in a.cases.split(",")]
        if any(len(c) != 2 for c in a.case_list):
            raise ValueError
    except ValueError:
        ap.exit(2, f"interface_packet: error: cases = {a.cases!r}: valid range is comma-separated DX:OMEGA pairs\n")
    return ap, a


def theory_k(omega: float, gain: float = 1.0) -> complex:
    """The spatial k at Fr 1 in the front's frame (FEM units: ω' = ω/sqrt(cos θ), V = Fr)."""
    from continuum.physics import layer_stability as L
    from continuum.physics.rheology import SEED_FITS
    th = math.radians(27.0)
    base = L.mu_i_base(SEED_FITS["fractional"], th, FROUDE)
    k0, s0 = L.spatial_k(base, omega / math.sqrt(math.cos(th)), FROUDE)
    if gain == 1.0:
        return k0
    return L.spatial_k(L.with_surface_gain(base, gain), omega / math.sqrt(math.cos(th)), FROUDE,
                       k_guess=k0, sigma_guess=s0)[0]


def figure(path, results, theory):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(16, 4.4), gridspec_kw={"width_ratios": [1.5, 1, 1]})
    for i, r in enumerate(results):
        H = r["history"]
        col = f"C{i}"
        lab = f"dx {r['dx']:g}, ω {r['omega']:g}"
        ax.plot(H[:, 0], np.abs(H[:, 1] + 1j * H[:, 2]), "-", color=col, label=f"{lab}: contour")
        ax.plot(H[:, 0], np.abs(H[:, 4] + 1j * H[:, 5]), ":", color=col, label=f"{lab}: ψ's volume")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("t (h∞/sqrt(g h∞))")
    ax.set_ylabel("|response| / exact surface's")
    ax.set_title("a travelling packet under its exact flow")
    ax.legend(fontsize=6, ncol=2)
    bx.bar(range(len(results)), [r["gain"] for r in results], color=[f"C{i}" for i in range(len(results))])
    bx.axhline(1.0, color="k", lw=0.8)
    bx.set_xticks(range(len(results)), [f"dx {r['dx']:g}\nω {r['omega']:g}" for r in results], fontsize=7)
    bx.set_ylim(0.8, 1.35)
    bx.set_ylabel("gain: ∫H(φ) dz over ∫ψ dz")
    bx.set_title("the surface the flow sees moves G times the grains")
    for w, t in theory.items():
        k0, kg = complex(*t["k_theory"]), complex(*t["k_theory_gain"])
        cx.plot(k0.real, k0.imag, "ko")
        cx.plot(kg.real, kg.imag, "bs")
        if t.get("k_fem") is not None:
            kf = complex(*t["k_fem"])
            cx.plot(kf.real, kf.imag, "r^")
        cx.annotate(f"ω {w:g}", (k0.real, k0.imag), fontsize=7, xytext=(4, 4), textcoords="offset points")
    cx.plot([], [], "ko", label="theory (G = 1)")
    cx.plot([], [], "bs", label="theory, measured G")
    cx.plot([], [], "r^", label="FEM, forced inflow (§10)")
    cx.set_xlabel("Re k (1/h∞)")
    cx.set_ylabel("Im k (decay per h∞)")
    cx.set_title("Fr 1: the spatial response")
    cx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap, a = parse(argv)
    from mpi4py import MPI

    from continuum.errors import ParameterError
    from continuum.fem.frozen_flow import FrozenPacket, run_packet
    from continuum.io.results import prepare, write_summary, write_table
    comm = MPI.COMM_WORLD
    try:
        params = []
        for dx, w in a.case_list:
            if not w > 0.0:
                raise ParameterError("omega", w, "(0, inf)")
            k = theory_k(w).real
            params.append((w, FrozenPacket(dx=dx, k=k, speed=w / k, t_end=a.t_end, amplitude=a.amplitude,
                                           contour=a.contour)))
        from continuum.fem.twophase import TwoPhaseSettings
        TwoPhaseSettings(contour=a.contour)
    except ParameterError as e:
        ap.exit(2, f"interface_packet: error: {e}\n")
    out = prepare(a.out, comm)
    say = print if comm.rank == 0 else (lambda *_: None)
    results = []
    for w, p in params:
        t0 = time.perf_counter()
        r = run_packet(p, comm, every=0.5, log=lambda s: say(s, flush=True))
        r["wall_time_s"] = time.perf_counter() - t0
        r["omega"] = w
        H = r["history"]
        psi = H[:, 4] + 1j * H[:, 5]
        r["psi_abs_min"], r["psi_abs_max"] = float(np.abs(psi).min()), float(np.abs(psi).max())
        r["psi_phase_max"] = float(np.abs(np.angle(psi)).max())
        results.append(r)
    keys = ("dx", "omega", "k", "speed", "amplitude", "gain", "psi_abs_min", "psi_abs_max", "psi_phase_max",
            "abs_R_end", "volume_defect", "wall_time_s")
    rows = [{**{k: r[k] for k in keys}, "contour": a.contour} for r in results]
    write_table(out / "packet.csv", {k: [row[k] for row in rows] for k in (*keys, "contour")}, comm)
    hist = np.vstack([np.column_stack([np.full(len(r["history"]), i), r["history"]]) for i, r in enumerate(results)])
    write_table(out / "history.csv", {"case": hist[:, 0].astype(int), "t": hist[:, 1],
                                      "contour_re": hist[:, 2], "contour_im": hist[:, 3], "max_dz": hist[:, 4],
                                      "psi_re": hist[:, 5], "psi_im": hist[:, 6], "flow_re": hist[:, 7],
                                      "flow_im": hist[:, 8]}, comm)
    gain = float(np.median([r["gain"] for r in results]))
    theory = {}
    for w in sorted({r["omega"] for r in results} | set(FEM_FORCED)):
        k0, kg = theory_k(w), theory_k(w, gain)
        t = {"k_theory": [k0.real, k0.imag], "k_theory_gain": [kg.real, kg.imag]}
        if w in FEM_FORCED:
            kf, dxf = FEM_FORCED[w]
            t.update(k_fem=[kf.real, kf.imag], fem_dx=dxf,
                     fem_vs_theory=[kf.real / k0.real - 1, kf.imag / k0.imag - 1],
                     fem_vs_theory_gain=[kf.real / kg.real - 1, kf.imag / kg.imag - 1])
        theory[w] = t
    summary = {"case": "interface_packet", "rows": rows, "gain_median": gain,
               "theory": {f"{w:g}": t for w, t in theory.items()},
               "settings": {"t_end": a.t_end, "amplitude": a.amplitude, "contour": a.contour, "froude": FROUDE,
                            "nz": params[0][1].nz, "dt": params[0][1].dt, "width": params[0][1].width,
                            "u_mean": params[0][1].u_mean, "ranks": comm.size},
               "units": "lengths h_inf, times h_inf/sqrt(g h_inf), k per h_inf"}
    write_summary(out / "summary.json", summary, comm)
    if comm.rank == 0:
        figure(out / "interface_packet.png", results, theory)
        for r in results:
            print(f"dx {r['dx']:5.3f} omega {r['omega']:4.2f} k {r['k']:.4f}: gain {r['gain']:.4f}, psi's |R| "
                  f"{r['psi_abs_min']:.3f}-{r['psi_abs_max']:.3f}, phase < {r['psi_phase_max']:.3f} rad "
                  f"({r['wall_time_s']:.0f} s)")
        for w, t in theory.items():
            line = (f"omega {w:g}: theory {complex(*t['k_theory']):.4f}, with G = {gain:.3f} "
                    f"{complex(*t['k_theory_gain']):.4f}")
            if "k_fem" in t:
                line += (f", FEM {complex(*t['k_fem']):.4f} (dx {t['fem_dx']:g}): against the theory "
                         f"{t['fem_vs_theory'][0]:+.1%} / {t['fem_vs_theory'][1]:+.1%}, against G "
                         f"{t['fem_vs_theory_gain'][0]:+.1%} / {t['fem_vs_theory_gain'][1]:+.1%}")
            print(line)
        print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
