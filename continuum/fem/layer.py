r"""The Bagnold layer: steady and transient μ(I) flow of a layer of uniform depth on a slope.

Domain (nondimensional, length scale h): [0, L] x [0, 1], x along the slope, z normal to the
bed, gravity ĝ = (sin θ, -cos θ) (scales in `continuum.fem.flow`). Boundary conditions of a
streamwise-invariant layer without periodic constraints (Debian's dolfinx 0.5.2 has no
dolfinx_mpc), each exact for the uniform flow (docs/numerics.md has the argument):

* bed z = 0: no slip, u = 0;
* surface z = 1: traction free, σ·n = 0 (natural);
* inlet x = 0 and outlet x = L: no cross-flow, w = u_z = 0 (Dirichlet on that component),
  and the lithostatic normal traction σ·n·n = -cos θ (1 - z) (natural); the tangential traction
  is then a reaction, not imposed.

On axis-aligned quadrilaterals (Q2–Q1 Taylor–Hood, tensor Gauss quadrature) the discrete
problem with these conditions has an exactly x-invariant solution: the 1-D Galerkin solution
with p exactly lithostatic. So w, ∂u/∂x and p - p_lith are at round-off level and the profile
error is that of the 1-D discretisation. On triangles (P2–P1) the same conditions hold but the
discrete solution is x-invariant only up to the discretisation error.

Pipeline: mesh (gmsh, rank 0, distributed) → spaces → constants → forms (compiled once) →
Newton solver → probes and norms. Values that change between solves (θ, rheology parameters,
d/h, φ, ε, δ, dt and BDF coefficients) are `fem.Constant`s: `set_case` updates them.
"""
from __future__ import annotations

import importlib.util
import math
import time
from pathlib import Path

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from continuum.cases import BagnoldCase
from continuum.errors import ParameterError, SolveError
from continuum.fem import compat, flow
from continuum.fem.probes import Probe, gauss_line
from continuum.fem.solver import (NewtonSolver, SchurApproximation, SolverOptions,
                                  solve_with_halving)
from continuum.physics import bagnold

MESH_SCRIPT = Path(__file__).resolve().parents[2] / "meshes" / "layer.py"


def mesh_module():
    """The gmsh script ``meshes/layer.py`` (geometry and facet tags), imported by path."""
    spec = importlib.util.spec_from_file_location("continuum_meshes_layer", MESH_SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def build_mesh(comm, length: float, nx: int, nz: int, cell: str):
    """(mesh, facet tags) of the layer, meshed by gmsh on rank 0 and distributed."""
    import gmsh
    ml = mesh_module()
    if comm.rank == 0:
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        ml.build(gmsh, length, 1.0, nx, nz, cell)
    msh, _, ft = compat.gmsh_to_mesh(gmsh.model, comm, 0, gdim=2)
    if comm.rank == 0:
        gmsh.finalize()
    return msh, ft, ml


class BagnoldLayer:
    """Steady/transient Bagnold-layer problem for a `BagnoldCase` (same mesh and law)."""

    def __init__(self, case: BagnoldCase, comm=MPI.COMM_WORLD,
                 options: SolverOptions | None = None, jit: dict | None = None):
        self.comm = comm
        self.case = case
        self.timings = {}
        t0 = time.perf_counter()
        self.length = case.length_over_h
        self.msh, self.facet_tags, ml = build_mesh(comm, self.length, case.n_x, case.nz,
                                                   case.cell)
        self.tags = {"bed": ml.BED, "outlet": ml.OUTLET, "surface": ml.SURFACE,
                     "inlet": ml.INLET}
        self.timings["mesh"] = time.perf_counter() - t0

        msh = self.msh
        self.W = compat.taylor_hood_space(msh, 2)
        self.U, self.U_n, self.U_nm1 = (fem.Function(self.W) for _ in range(3))
        self.Vu, self.u_dofs = self.W.sub(0).collapse()
        self.Vp, self.p_dofs = self.W.sub(1).collapse()
        self.mesh_velocity = fem.Function(compat.vector_space(msh, 1))  # ALE input, 0 here
        self.k = flow.FlowConstants.create(msh)
        self.I_theta = compat.constant(msh, 0.1)
        self.set_case(case)

        q = case.quadrature_degree
        md = {"quadrature_degree": q}
        self.dx = ufl.Measure("dx", domain=msh, metadata=md)
        ds = ufl.Measure("ds", domain=msh, subdomain_data=self.facet_tags, metadata=md)
        self.ds = ds
        x = ufl.SpatialCoordinate(msh)
        n = ufl.FacetNormal(msh)
        cos_t = -self.k.gravity[1]
        p_ext = cos_t * (1.0 - x[1])
        ends = ds(self.tags["inlet"]) + ds(self.tags["outlet"])
        V = ufl.TestFunction(self.W)
        F = flow.residual(self.U, V, self.U_n, self.U_nm1, self.mesh_velocity, case.rheology,
                          self.k, self.dx, tractions=[(-p_ext * n, ends)])
        J = flow.jacobian(F, self.U)
        self.bcs = self._dirichlet()

        t0 = time.perf_counter()
        self.F_form = compat.form(F, jit=jit)
        self.J_form = compat.form(J, jit=jit)
        self._compile_diagnostics(x, jit)
        self.timings["compile"] = time.perf_counter() - t0
        schur = None
        if options is not None and options.linear == "iterative":
            schur = self._schur_approximation(options, jit)
        self.solver = NewtonSolver(self.F_form, self.J_form, self.U, self.bcs, options,
                                   splits={"u": np.asarray(self.u_dofs),
                                           "p": np.asarray(self.p_dofs)},
                                   block_sizes={"u": 2}, schur=schur)
        self.ndofs = self.W.dofmap.index_map.size_global * self.W.dofmap.index_map_bs
        self.reports = []

    # ------------------------------------------------------------ set-up pieces
    def _schur_approximation(self, options: SolverOptions, jit):
        """The pressure-space operators of the Schur preconditioner (`SchurApproximation`):
        M_{1/η} (η of the current iterate), M, N = ∫ ((u - w)·∇p + a0/dt p) q (inertia, with
        the time derivative's diagonal part) and L = ∫ ∇p·∇q with p = 0 on the surface."""
        uu, pp = ufl.split(self.U)
        k = self.k
        eta = flow.rheofields(uu, pp, self.case.rheology, k).eta
        pt, qt = ufl.TrialFunction(self.Vp), ufl.TestFunction(self.Vp)
        dx = self.dx
        adv = uu - self.mesh_velocity
        forms = {"mass_eta": pt * qt / eta * dx, "mass": pt * qt * dx,
                 "laplace": ufl.inner(ufl.grad(pt), ufl.grad(qt)) * dx,
                 "convection": k.inertia * (ufl.inner(adv, ufl.grad(pt)) +
                                            k.inv_dt * k.a0 * pt) * qt * dx}
        forms = {name: compat.form(f, jit=jit) for name, f in forms.items()}
        fdim = self.msh.topology.dim - 1
        ft = self.facet_tags
        surf = ft.indices[ft.values == self.tags["surface"]]
        dofs = compat.locate_dofs_topological(self.Vp, fdim, surf)
        bc = fem.dirichletbc(compat.constant(self.msh, 0.0), dofs, self.Vp)
        return SchurApproximation(self.W, self.Vp, self.p_dofs, forms, [bc], options.schur,
                                  options.prefix)

    def _dirichlet(self):
        fdim = self.msh.topology.dim - 1
        ft = self.facet_tags
        bed = ft.indices[ft.values == self.tags["bed"]]
        ends = ft.indices[np.isin(ft.values, [self.tags["inlet"], self.tags["outlet"]])]
        zero_u = fem.Function(self.Vu)
        dofs_bed = compat.locate_dofs_topological((self.W.sub(0), self.Vu), fdim, bed)
        Vw, _ = self.W.sub(0).sub(1).collapse()
        zero_w = fem.Function(Vw)
        dofs_w = compat.locate_dofs_topological((self.W.sub(0).sub(1), Vw), fdim, ends)
        return [fem.dirichletbc(zero_u, dofs_bed, self.W.sub(0)),
                fem.dirichletbc(zero_w, dofs_w, self.W.sub(0).sub(1))]

    def _compile_diagnostics(self, x, jit):
        u, p = ufl.split(self.U)
        k = self.k
        cos_t = -k.gravity[1]
        z = x[1]
        zeta = ufl.max_value(1.0 - z, 0.0)
        self.u_exact_ufl = (2.0 / 3.0) * self.I_theta * ufl.sqrt(k.phi * cos_t) * \
            (1.0 - zeta ** 1.5) / k.d_over_h
        self.p_lith_ufl = cos_t * (1.0 - z)
        dxe = ufl.Measure("dx", domain=self.msh, metadata={"quadrature_degree": 8})
        f = lambda e: compat.form(e * dxe, jit=jit)  # noqa: E731
        self._norm_forms = {
            "u_err": f((u[0] - self.u_exact_ufl) ** 2), "u_ex": f(self.u_exact_ufl ** 2),
            "w": f(u[1] ** 2), "u": f(ufl.inner(u, u)),
            "dudx": f(u.dx(0)[0] ** 2 + u.dx(0)[1] ** 2), "dudz": f(u.dx(1)[0] ** 2),
            "p_err": f((p - self.p_lith_ufl) ** 2), "p_ex": f(self.p_lith_ufl ** 2),
            "div": f(ufl.div(u) ** 2),
        }
        rf = flow.rheofields(u, p, self.case.rheology, k)
        self.V1 = compat.scalar_space(self.msh, 1)
        self.V1v = compat.vector_space(self.msh, 1)
        self._derived = {name: compat.expression(e, self.V1, jit=jit) for name, e in
                         (("I", rf.I), ("eta", rf.eta), ("gamma_dot", rf.gamma_dot))}

    def set_case(self, case: BagnoldCase) -> None:
        """Update the constants from ``case`` (same mesh, cell and rheology law: no recompile)."""
        for attr in ("rheology", "nz", "nx", "cell", "quadrature_degree", "length_over_h"):
            if getattr(case, attr) != getattr(self.case, attr):
                raise ParameterError(attr, getattr(case, attr), f"{getattr(self.case, attr)}",
                                     "set_case keeps the mesh and the compiled forms")
        self.case = case
        k = self.k
        k.gravity.value = (math.sin(case.theta), -math.cos(case.theta))
        k.d_over_h.value = case.d / case.h
        k.phi.value = case.phi
        k.set_rheology(case.rheo)
        k.eps_gamma.value = case.eps_gamma
        k.delta_p.value = case.delta_p
        self.I_theta.value = case.I_theta
        k.set_steady()

    # ------------------------------------------------------------ exact solution (nondim)
    def exact_u(self, z):
        c = self.case
        return c.exact_velocity(np.asarray(z) * c.h) / c.scales["velocity"]

    def exact_p(self, z):
        return math.cos(self.case.theta) * (1.0 - np.asarray(z))

    # ------------------------------------------------------------ initial states
    def initial_guess(self, kind: str = "poiseuille", scale: float = 1.0) -> None:
        """Set U: 'rest' (u = 0), 'poiseuille' (half-parabola with the exact surface velocity
        times ``scale``) or 'exact' (the Bagnold profile interpolated); p lithostatic."""
        us = float(self.exact_u(1.0)) * scale
        if kind == "rest":
            fu = lambda x: np.zeros((2, x.shape[1]))  # noqa: E731
        elif kind == "poiseuille":
            fu = lambda x: np.vstack([us * (2 * x[1] - x[1] ** 2), 0 * x[1]])  # noqa: E731
        elif kind == "exact":
            fu = lambda x: np.vstack([scale * self.exact_u(np.clip(x[1], 0, 1)),  # noqa: E731
                                      0 * x[1]])
        else:
            raise ParameterError("initial", kind, "rest, poiseuille or exact")
        cos_t = math.cos(self.case.theta)
        self.U.sub(0).interpolate(fu)
        self.U.sub(1).interpolate(lambda x: cos_t * (1.0 - x[1]))
        self.U.x.scatter_forward()

    # ------------------------------------------------------------ solves
    def solve_steady(self, initial: str | None = "poiseuille", raise_on_failure=True) -> dict:
        """Steady Newton solve (from ``initial``, or from the current U if None)."""
        self.k.set_steady()
        if initial is not None:
            self.initial_guess(initial)
        rep = self.solver.solve(raise_on_failure=raise_on_failure)
        self.reports.append(rep)
        return rep

    def step(self, dt: float, dt_prev: float | None, scheme: str = "bdf2",
             raise_on_failure=True) -> dict:
        """One time step from (U_n, U_nm1) to U (U holds the Newton initial guess)."""
        self.k.set_step(dt, dt_prev, scheme)
        return self.solver.solve(raise_on_failure=raise_on_failure)

    def run_transient(self, t_end: float, dt: float, scheme: str = "bdf2",
                      dt_max: float | None = None, growth: float = 1.0,
                      steady_tol: float = 1e-9, callback=None,
                      max_halvings: int = 8, eps_start: float | None = None,
                      eps_time: float = 10.0) -> dict:
        """March from rest until t_end or until ||u^{n+1} - u^n|| / (dt ||u||) < steady_tol.

        The step grows by ``growth`` per step up to ``dt_max`` (variable-step BDF2); a step
        whose Newton solve fails is retried with half the step (at most ``max_halvings`` times).
        ``callback(t, layer)`` is called after each step. Returns the history and reports.

        Start-up regularisation: from rest the whole layer above the bed's shear layer is a
        plug exactly at yield (τ/p = μ0, I = 0), i.e. at |γ̇| ~ ε, where the stress is a
        near-corner function of the strain rate and Newton stalls for small ε. With
        ``eps_start`` the step to t uses ε(t) = ε_case + eps_start exp(-t/eps_time), which
        returns to the case's ε long before the steady state (the final state is that of
        the case); None keeps ε_case throughout.
        """
        eps_case = self.case.eps_gamma
        if scheme not in ("bdf2", "be"):
            raise ParameterError("scheme", scheme, "bdf2 or be")
        self.initial_guess("rest")
        self.U_n.x.array[:] = self.U.x.array
        self.U_nm1.x.array[:] = self.U.x.array
        t, dt_prev, n = 0.0, None, 0
        dt_max = dt_max or dt
        hist = {"t": [0.0], "newton_iterations": [], "rate": [], "dt": [], "retries": 0}
        if callback:
            callback(0.0, self)
        t0 = time.perf_counter()
        converged_to_steady = False
        while t < t_end - 1e-12:
            def attempt(dt_n):
                # initial guess: linear extrapolation from the two previous levels
                if dt_prev:
                    r = dt_n / dt_prev
                    self.U.x.array[:] = (1 + r) * self.U_n.x.array - r * self.U_nm1.x.array
                else:
                    self.U.x.array[:] = self.U_n.x.array
                if eps_start:
                    self.k.eps_gamma.value = eps_case + eps_start * math.exp(
                        -(t + dt_n) / eps_time)
                return self.step(dt_n, dt_prev, scheme if n > 0 else "be")

            rep, dt_n, retries = solve_with_halving(attempt, min(dt, t_end - t), max_halvings)
            hist["retries"] += retries
            t += dt_n
            n += 1
            du = self.U.x.array - self.U_n.x.array
            num = self.norm2(du)  # rate of change of the state (owned dofs, all ranks)
            den = self.norm2(self.U.x.array)
            rate = math.sqrt(num / den) / dt_n if den > 0 else math.inf
            hist["t"].append(t)
            hist["newton_iterations"].append(rep["iterations"])
            hist["rate"].append(rate)
            hist["dt"].append(dt_n)
            self.U_nm1.x.array[:] = self.U_n.x.array
            self.U_n.x.array[:] = self.U.x.array
            if callback:
                callback(t, self)
            dt_prev, dt = dt_n, min(dt_n * growth, dt_max)
            if rate < steady_tol:
                converged_to_steady = True
                break
        self.k.set_steady()
        self.k.eps_gamma.value = eps_case
        hist["wall_time"] = time.perf_counter() - t0
        hist["steps"] = n
        hist["reached_steady"] = converged_to_steady
        return hist

    def norm2(self, arr) -> float:
        """Sum of squares of the owned entries of a dof array (velocity and pressure)."""
        imap = self.W.dofmap.index_map
        nloc = imap.size_local * self.W.dofmap.index_map_bs
        return self.comm.allreduce(float(np.dot(arr[:nloc], arr[:nloc])), op=MPI.SUM)

    # ------------------------------------------------------------ probes and norms
    def integral(self, name: str) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self._norm_forms[name]), op=MPI.SUM)

    def velocity(self):
        return self.U.sub(0).collapse()

    def pressure(self):
        return self.U.sub(1).collapse()

    def profile(self, z, x_station: float | None = None):
        """(u, w, p) nondimensional at (x_station, z) (default mid-length), on every rank."""
        xs = 0.5 * self.length if x_station is None else x_station
        pts = np.column_stack([np.full(len(z), xs), np.asarray(z, float)])
        pr = Probe(self.msh, pts)
        uv = pr(self.velocity())
        p = pr(self.pressure())
        return uv[:, 0], uv[:, 1], p

    def errors(self, n_alpha: int = 1025) -> dict:
        """Errors against the exact Bagnold flow (all relative, nondimensional)."""
        nz = self.case.nz
        zq, wq = gauss_line(np.linspace(0.0, 1.0, nz + 1), 6)
        uq, _, _ = self.profile(zq)
        ue = self.exact_u(zq)
        prof = math.sqrt(np.sum(wq * (uq - ue) ** 2) / np.sum(wq * ue ** 2))
        za = np.linspace(0.0, 1.0, n_alpha)
        ua, wa, pa = self.profile(za)
        alpha = bagnold.shape_factor(za, ua)
        alpha_exact_sampled = bagnold.shape_factor(za, self.exact_u(za))
        cos_t = math.cos(self.case.theta)
        I = self.integral
        parr = self.pressure().x.array
        pmax_dev = self._max_abs_pressure_dev()
        return {
            "profile_rel_L2": prof,
            "profile_max_abs_over_surface_u": float(np.max(np.abs(ua - self.exact_u(za))) /
                                                    self.exact_u(1.0)),
            "domain_rel_L2_u": math.sqrt(I("u_err") / I("u_ex")),
            "alpha": alpha, "alpha_minus_5_4": alpha - 1.25,
            "alpha_exact_profile_same_sampling": alpha_exact_sampled,
            "pressure_rel_L2": math.sqrt(I("p_err") / I("p_ex")),
            "pressure_max_abs_over_p_bed": pmax_dev / cos_t,
            "w_rel_L2": math.sqrt(I("w") / I("u")),
            "w_max_abs_over_surface_u": self._max_abs_w() / self.exact_u(1.0),
            "dudx_rel_L2": math.sqrt(I("dudx") / I("dudz")),
            "div_u_L2": math.sqrt(I("div")),
            "station_w_max": float(np.max(np.abs(wa))),
            "station_p_max_dev": float(np.max(np.abs(pa - self.exact_p(za)))) / cos_t,
            "n_pressure_dofs_checked": int(parr.size),
        }

    def _max_abs_w(self) -> float:
        uf = self.velocity()
        imap = uf.function_space.dofmap.index_map
        w = uf.x.array.reshape(-1, 2)[: imap.size_local, 1]
        return self.comm.allreduce(float(np.max(np.abs(w))) if w.size else 0.0, op=MPI.MAX)

    def _max_abs_pressure_dev(self) -> float:
        pf = self.pressure()
        imap = pf.function_space.dofmap.index_map
        n = imap.size_local
        z = pf.function_space.tabulate_dof_coordinates()[:n, 1]
        dev = np.abs(pf.x.array[:n] - self.exact_p(z))
        return self.comm.allreduce(float(dev.max()) if n else 0.0, op=MPI.MAX)

    # ------------------------------------------------------------ fields for output
    def output_fields(self) -> dict:
        """Degree-1 Functions (nondimensional) for the writers: u, p, I, η, |γ̇|."""
        return flow.degree1_fields(self.V1v, self.V1, self.velocity(), self.pressure(), self._derived)


# ---------------------------------------------------------------- one run, with its outputs
def summary_header(layer: BagnoldLayer) -> dict:
    """Parameters, derived numbers and mesh facts common to steady and transient summaries."""
    c = layer.case
    from continuum.cases import BagnoldCase  # noqa: F401  (documentation of the type)
    return {
        "parameters": c.to_dict(),
        "derived": {"I_theta": c.I_theta, "rho_b": c.rho_b,
                    "u_surface_exact": float(c.exact_velocity(c.h)),
                    "u_mean_exact": bagnold.mean_velocity(c.h, c.theta, c.d, c.rheo, c.phi, c.g),
                    "froude": bagnold.froude(c.h, c.theta, c.d, c.rheo, c.phi),
                    "scales_SI": c.scales},
        "mesh": {"nx": c.n_x, "nz": c.nz, "cell": c.cell, "length_over_h": layer.length,
                 "elements": "Q2-Q1" if c.cell == "quadrilateral" else "P2-P1",
                 "dofs": layer.ndofs, "ranks": layer.comm.size,
                 "quadrature_degree": c.quadrature_degree},
        "solver": layer.solver.options.to_dict(),
        "dolfinx": ".".join(map(str, compat.DOLFINX_VERSION)),
    }


def write_outputs(layer: BagnoldLayer, outdir, summary: dict, n_profile: int | None = None):
    """Fields, profile.csv (SI) and summary.json of the current state under ``outdir``."""
    from continuum.io import results
    c = layer.case
    out = results.prepare(outdir, layer.comm)
    n_profile = n_profile or 8 * c.nz + 1
    z = np.linspace(0.0, 1.0, n_profile)
    u, _, _ = layer.profile(z)
    U = c.scales["velocity"]
    results.write_profile(out / "profile.csv", z * c.h, u * U, layer.exact_u(z) * U,
                          comm=layer.comm)
    t0 = time.perf_counter()
    results.write_fields(out / "fields.xdmf", layer.msh, layer.output_fields(), c.scales,
                         comm=layer.comm)
    summary.setdefault("wall_times", {})["write_fields"] = time.perf_counter() - t0
    summary["files"] = ["fields.xdmf", "fields.h5", "fields.pvd", "profile.csv", "summary.json"]
    results.write_summary(out / "summary.json", summary, comm=layer.comm)
    return out


def run_steady(case: BagnoldCase, outdir=None, comm=MPI.COMM_WORLD,
               options: SolverOptions | None = None, layer: BagnoldLayer | None = None):
    """Case 1: steady solve, errors against the exact flow, outputs; returns the summary.

    A solve that fails still writes what it has (``converged: false``) before the SolveError
    is raised again.
    """
    t0 = time.perf_counter()
    layer = layer or BagnoldLayer(case, comm, options)
    t_setup = time.perf_counter() - t0
    failure = None
    try:
        rep = layer.solve_steady()
    except SolveError as e:
        rep, failure = e.report, e
    summary = summary_header(layer)
    summary["converged"] = bool(rep.get("converged", False))
    summary["newton"] = rep
    summary["errors"] = layer.errors()
    summary["wall_times"] = {"setup_total": t_setup, **layer.timings,
                             "solve": rep.get("time_total")}
    if outdir is not None:
        write_outputs(layer, outdir, summary)
    if failure is not None:
        raise failure
    return summary
