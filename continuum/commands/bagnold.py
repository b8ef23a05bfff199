"""Steady Bagnold flow of a μ(I) layer on a slope, solved with FEniCSx (case 1 of issue 3).

Solves the 2D incompressible μ(I) flow on a layer of depth h and length 4h (Q2-Q1 Taylor-Hood,
Newton), compares the depth profile at mid-length with the exact Bagnold profile, and writes
under --out: fields.xdmf (velocity, pressure, I, eta, gamma_dot; SI), profile.csv (z, u in m,
m/s) and summary.json. Runs under mpirun too. Exit codes: 0 converged, 1 solve failed (the
files are still written, with "converged": false), 2 bad input.

example:  continuum bagnold --theta 27 --nz 16 --out results/bagnold
"""
from __future__ import annotations

import sys

NAME = "bagnold"
HELP = "steady Bagnold flow with the FEM solver (writes results/<case>/)"


def add_arguments(p) -> None:
    p.add_argument("--theta", type=float, default=27.0, help="slope, degrees (default 27)")
    p.add_argument("--rheology", default="fractional",
                   help="fractional, exponential or linear (default fractional)")
    p.add_argument("--mu0", type=float, default=0.41, help="(default 0.41)")
    p.add_argument("--dmu", type=float, default=0.35, help="delta mu (default 0.35)")
    p.add_argument("--I0", type=float, default=0.38, help="(default 0.38)")
    p.add_argument("--phi", type=float, default=0.6, help="solid fraction (default 0.6)")
    p.add_argument("--d", type=float, default=0.5e-3, help="grain diameter, m (default 5e-4)")
    p.add_argument("--h", type=float, default=12.5e-3, help="layer depth, m (default 0.0125)")
    p.add_argument("--rho-s", type=float, default=2500.0, help="grain density, kg/m^3")
    p.add_argument("--nz", type=int, default=16, help="cells across the depth (default 16)")
    p.add_argument("--nx", type=int, default=0, help="cells along the slope (default 4 nz)")
    p.add_argument("--cell", default="quadrilateral", help="quadrilateral or triangle")
    p.add_argument("--eps-gamma", type=float, default=1e-6,
                   help="|gamma_dot| regularisation, units sqrt(g/h) (default 1e-6)")
    p.add_argument("--delta-p", type=float, default=1e-6,
                   help="pressure regularisation, units rho_b g h (default 1e-6)")
    p.add_argument("--linear", default="mumps", help="mumps or iterative")
    p.add_argument("--out", default="results/bagnold", help="results folder")


def case_from_args(a):
    from continuum.cases import BagnoldCase
    return BagnoldCase(theta_deg=a.theta, rheology=a.rheology, mu0=a.mu0, delta_mu=a.dmu,
                       I0=a.I0, phi=a.phi, d=a.d, h=a.h, rho_s=a.rho_s, nz=a.nz, nx=a.nx,
                       cell=a.cell, eps_gamma=a.eps_gamma, delta_p=a.delta_p)


def run(a) -> int:
    from continuum.errors import ParameterError
    case = case_from_args(a)  # validated here, before dolfinx is imported
    if a.linear not in ("mumps", "iterative"):
        raise ParameterError("linear", a.linear, "mumps or iterative")
    from mpi4py import MPI
    from continuum.fem.layer import run_steady
    from continuum.fem.solver import SolverOptions
    comm = MPI.COMM_WORLD
    s = run_steady(case, a.out, comm, SolverOptions(linear=a.linear))
    if comm.rank == 0:
        e, n = s["errors"], s["newton"]
        print(f"bagnold: theta = {case.theta_deg:g} deg, {case.rheology} law, "
              f"I_theta = {case.I_theta:.6g}, {s['mesh']['nx']}x{case.nz} "
              f"{s['mesh']['elements']}, {s['mesh']['dofs']} dofs, {comm.size} rank(s)")
        print(f"  Newton: {n['reason']} in {n['iterations']} iterations, residuals "
              + " ".join(f"{r:.2e}" for r in n["residuals"]))
        print(f"  profile rel. L2 error {e['profile_rel_L2']:.3e}, alpha = {e['alpha']:.6f} "
              f"(5/4 {e['alpha_minus_5_4']:+.2e}), pressure rel. error "
              f"{e['pressure_rel_L2']:.2e}, |w|/u_s {e['w_max_abs_over_surface_u']:.1e}")
        print(f"  solve {s['wall_times']['solve']:.3f} s; wrote {a.out}/", file=sys.stdout)
    return 0
