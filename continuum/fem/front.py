r"""The travelling front on a moving layer, in the frame of the front (moving-layer issue).

Frame and unknowns (nondimensional, scales of `continuum.front_case.FrontCase.scales`):
ξ = x - c t grows downslope, the layer is 0 < z < h(ξ, t); u is the velocity in the moving
frame (lab velocity minus c e_ξ). The flow obeys `continuum.fem.flow` (μ(I) Navier–Stokes,
ALE convection with the mesh velocity w) with

* bed z = 0: u = (-c, 0) (no slip in the lab frame); with ``film_bed = "front"`` the bed under
  the film (h < 3 h_f) moves with the front instead (`TravellingFront.bed_speed`), see
  docs/front.md for why a film on the lab bed forces a hydraulic jump at the toe;
* inflow ξ = -L_up: u = (u_B(z; 1) - c, 0), the Bagnold profile of depth h∞ = 1;
* outflow ξ = L_down: u = (u_B(z; h_f) - c, 0), the Bagnold film of depth h_f;
* free surface: traction free, plus the free-surface stabilisation (FSSA, Kaus et al. 2010)
  -θ_fs dt (ĝ·n)(u·n)(v·n): the gravity load of the surface displacement during the step,
  which makes the surface coupling implicit to first order.

The surface is a height function h_i on the mesh columns ξ_i. It moves by the column mass
balance ∂h/∂t + ∂q/∂ξ = 0, q(ξ) = ∫_0^h u_ξ dz, in finite-volume form on the dual cells
(ξ_{i-1/2}, ξ_{i+1/2}) with q evaluated exactly (Simpson's rule is exact for Q2 along a
vertical line of the mapped mesh) at the cell mid-lines: mass is conserved to round-off by
construction and the steady state is exactly q uniform. The film and inflow depths are fixed.
The mesh follows by the algebraic (transfinite) extension z = s h(ξ), s ∈ [0, 1] the
reference depth fraction: every column keeps nz cells, so the film is resolved however thin.
The mesh velocity w = (0, s ∂h/∂t) enters the convection.

The front speed c is the flux balance between the upstream flow and the film
(`continuum.physics.travelling.front_speed_with_film`), so that a steady travelling wave
exists in this frame; a drift of the front position over time measures any mismatch.
"""
from __future__ import annotations

import math
import time

import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from continuum.errors import SolveError
from continuum.fem import compat, flow
from continuum.fem.solver import NewtonSolver, SolverOptions, solve_with_halving
from continuum.front_case import FrontCase
from continuum.physics import bagnold

BED, INLET, OUTLET, SURFACE = 1, 2, 3, 4


def column_nodes(case: FrontCase) -> np.ndarray:
    """ξ of the mesh columns (units h∞): uniform dx_front over the front region, growing
    geometrically (ratio 1.08) to dx_max upstream and to 2 dx_front downstream."""
    dx = case.dx_front
    theory = case.theory()
    # front region: from H = 0.97 behind to the film ahead, relative to H = 1/2
    x_half = float(theory.X(0.5)) / theory.slope_excess
    back = x_half - float(theory.X(0.97)) / theory.slope_excess
    # over a subcritical film the toe of the wave (steep when the film is nearly critical)
    # lies close to the outlet: keep the uniform spacing to 1 h∞ from it
    margin = 4.0 if case.film_theory() is None else 1.0
    a, b = -min(back, 0.8 * case.length_up), case.length_down - margin
    core = np.arange(a, b + 0.5 * dx, dx)

    def grow(start, stop, step0, step_max, sign):
        out, x, s = [], start, step0
        while sign * (stop - x) > 1e-9:
            s = min(s * 1.08, step_max)
            x = x + sign * s
            if sign * (stop - x) < 0.5 * s:
                x = stop
            out.append(x)
        return out

    up = grow(core[0], -case.length_up, dx, case.dx_max, -1)[::-1]
    down = grow(core[-1], case.length_down, dx, 2 * dx, +1)
    nodes = np.concatenate([up, core, down])
    if np.any(np.diff(nodes) <= 1e-6 * dx):
        raise RuntimeError("column_nodes: degenerate column spacing")  # a bug, not bad input
    return nodes


class ColumnLocator:
    """Point evaluation on the mapped column mesh without a geometric search.

    DOLFINx 0.5's `compute_colliding_cells` misses points inside very flat cells (its GJK
    distance test has an absolute tolerance), which the film has. Here the cell of a point is
    known from the structure: column i (ξ_i <= ξ <= ξ_{i+1}) and layer j (s_j <= s <= s_{j+1}).
    Each rank evaluates at the points in its owned cells; results are gathered (lowest rank).
    """

    def __init__(self, msh, col, s, nx, nz):
        dm = compat.geometry_dofmap(msh)
        n_owned = compat.num_owned_cells(msh)
        ci = col[dm[:n_owned]].min(axis=1)
        cj = np.rint(s[dm[:n_owned]].min(axis=1) * nz).astype(np.int64)
        self.table = -np.ones((nx, nz), dtype=np.int32)
        self.table[ci, cj] = np.arange(n_owned, dtype=np.int32)
        self.msh, self.nx, self.nz = msh, nx, nz

    def __call__(self, f, i, sj, points):
        """Values of f at ``points`` (N, 2) lying in columns ``i`` at depth fractions ``sj``."""
        j = np.clip(np.floor(np.asarray(sj) * self.nz).astype(np.int64), 0, self.nz - 1)
        i = np.clip(np.asarray(i, dtype=np.int64), 0, self.nx - 1)
        cells = self.table[i, j]
        mine = np.nonzero(cells >= 0)[0]
        pts = np.zeros((mine.size, 3))
        pts[:, :2] = np.asarray(points)[mine]
        ncomp = f.function_space.dofmap.index_map_bs      # value size (1 or 2) of f
        vals = f.eval(pts, cells[mine]) if mine.size else np.zeros((0, ncomp))
        vals = np.asarray(vals).reshape(mine.size, ncomp)   # a rank may have no points
        out = np.full((len(points), ncomp), np.nan)
        done = np.zeros(len(points), dtype=bool)
        for idx, v in self.msh.comm.allgather((mine, vals)):
            take = ~done[idx]
            out[idx[take]] = v[take]
            done[idx[take]] = True
        return out


class TravellingFront:
    """Mesh, forms, solver and surface motion of one `FrontCase` (MPI-aware)."""

    def __init__(self, case: FrontCase, comm=MPI.COMM_WORLD, options: SolverOptions | None = None,
                 jit: dict | None = None):
        self.case, self.comm = case, comm
        self.timings = {}
        t0 = time.perf_counter()
        self.xi = column_nodes(case)
        nx, nz = self.xi.size - 1, case.nz
        self.nx, self.nz = nx, nz
        sc = case.scales
        self.h_f = case.h_film / case.h
        self.c = case.c / sc["velocity"]
        self.d_over_h = case.d / case.h
        self.I_theta = bagnold.inertial_number_theta(case.rheo, case.theta)

        msh = mesh.create_rectangle(comm, [np.array([0.0, 0.0]), np.array([1.0, 1.0])], [nx, nz],
                                    cell_type=mesh.CellType.quadrilateral,
                                    ghost_mode=mesh.GhostMode.shared_facet)
        self.msh = msh
        x = msh.geometry.x
        self.col = np.rint(x[:, 0] * nx).astype(np.int64)   # column index of each geometry node
        self.s = x[:, 1].copy()                               # depth fraction
        self.h = self.initial_height()
        self._place_nodes(self.h)
        self.timings["mesh"] = time.perf_counter() - t0

        self._tag_facets()
        self.locator = ColumnLocator(msh, self.col, self.s, nx, nz)
        self.W = compat.taylor_hood_space(msh, 2, case.pressure)
        self.U, self.U_n, self.U_nm1 = (fem.Function(self.W) for _ in range(3))
        self.Vu, self.u_dofs = self.W.sub(0).collapse()
        self.V1v = compat.vector_space(msh, 1)
        self.w = fem.Function(self.V1v)                        # mesh velocity
        dofx = self.V1v.tabulate_dof_coordinates()
        # dof coordinates are those of the *current* mesh: recover (column, s) from the nodes
        self._w_col, self._w_s = self._reference_of(dofx)

        self.k = flow.FlowConstants.create(msh)
        k = self.k
        k.gravity.value = (math.sin(case.theta), -math.cos(case.theta))
        k.d_over_h.value = self.d_over_h
        k.phi.value = case.phi
        k.set_rheology(case.rheo)
        k.eps_gamma.value = case.eps_gamma
        k.delta_p.value = case.delta_p
        k.set_steady()
        self.fssa_dt = compat.constant(msh, 0.0)

        md = {"quadrature_degree": case.quadrature_degree}
        dx_ = ufl.Measure("dx", domain=msh, metadata=md)
        ds = ufl.Measure("ds", domain=msh, subdomain_data=self.facet_tags, metadata=md)
        n = ufl.FacetNormal(msh)
        u, _ = ufl.split(self.U)
        V = ufl.TestFunction(self.W)
        v, _ = ufl.split(V)
        F = flow.residual(self.U, V, self.U_n, self.U_nm1, self.w, case.rheology, k, dx_)
        # FSSA: F += -θ dt (ĝ·n)(u·n)(v·n) on the surface (positive: -(ĝ·n) > 0 there)
        F += -self.fssa_dt * ufl.dot(k.gravity, n) * ufl.dot(u, n) * ufl.dot(v, n) * ds(SURFACE)
        J = flow.jacobian(F, self.U)
        self.bcs = self._dirichlet()
        t0 = time.perf_counter()
        self.F_form = compat.form(F, jit=jit)
        self.J_form = compat.form(J, jit=jit)
        self.timings["compile"] = time.perf_counter() - t0
        self.solver = NewtonSolver(self.F_form, self.J_form, self.U, self.bcs,
                                   options or SolverOptions(rtol=1e-9, atol=1e-7, max_it=40))
        self.ndofs = self.W.dofmap.index_map.size_global * self.W.dofmap.index_map_bs
        # column-flux probes at the cell mid-lines, Simpson points in s
        self.xi_mid = 0.5 * (self.xi[1:] + self.xi[:-1])
        self.s_simpson = np.linspace(0.0, 1.0, 2 * nz + 1)
        # the end points sit on the boundary; pull them inside by a relative 1e-12 so that
        # round-off cannot put them outside the mesh (the flux changes by ~1e-12 |u|)
        self.s_simpson[0], self.s_simpson[-1] = 1e-12, 1.0 - 1e-12
        wts = np.ones(2 * nz + 1)
        wts[1:-1:2], wts[2:-1:2] = 4.0, 2.0
        self.w_simpson = wts / (3.0 * 2 * nz)
        self.mass0 = self.mass()

    # ------------------------------------------------------------ geometry
    def initial_height(self) -> np.ndarray:
        """`FrontCase.initial_height` at the columns (the film wave, or the seed's front)."""
        return self.case.initial_height(self.xi.copy())

    def _place_nodes(self, h):
        x = self.msh.geometry.x
        x[:, 0] = self.xi[self.col]
        x[:, 1] = self.s * h[self.col]

    def _reference_of(self, pts):
        """(column, s) of points that are mesh nodes of the current geometry."""
        col = np.searchsorted(self.xi, pts[:, 0] - 1e-9 * (1 + abs(pts[:, 0])))
        col = np.clip(col, 0, self.xi.size - 1)
        # nearest column node
        left = np.clip(col - 1, 0, self.xi.size - 1)
        col = np.where(np.abs(self.xi[left] - pts[:, 0]) < np.abs(self.xi[col] - pts[:, 0]), left, col)
        s = pts[:, 1] / self.h[col]
        return col, s

    def _tag_facets(self):
        msh = self.msh
        fdim = msh.topology.dim - 1
        L0, L1 = self.xi[0], self.xi[-1]
        tol = 1e-10
        groups = [
            (BED, lambda p: np.abs(p[1]) < tol),
            (INLET, lambda p: np.abs(p[0] - L0) < tol),
            (OUTLET, lambda p: np.abs(p[0] - L1) < tol),
        ]
        ents, vals = [], []
        for tag, f in groups:
            e = mesh.locate_entities_boundary(msh, fdim, f)
            ents.append(e)
            vals.append(np.full(e.size, tag))
        msh.topology.create_connectivity(fdim, msh.topology.dim)
        allb = mesh.exterior_facet_indices(msh.topology)
        surf = np.setdiff1d(allb, np.concatenate(ents))
        ents.append(surf)
        vals.append(np.full(surf.size, SURFACE))
        e = np.concatenate(ents)
        v = np.concatenate(vals)
        e, idx = np.unique(e, return_index=True)
        self.facet_tags = compat.meshtags(msh, fdim, e, v[idx])

    # ------------------------------------------------------------ boundary conditions
    def bagnold_u(self, z, depth):
        """Nondimensional Bagnold velocity (lab frame) of a layer of depth ``depth``."""
        k = (2.0 / 3.0) * self.I_theta * math.sqrt(self.case.phi * math.cos(self.case.theta)) / self.d_over_h
        zeta = np.clip(depth - z, 0.0, None)
        return k * (depth**1.5 - zeta**1.5)

    def _dirichlet(self):
        fdim = self.msh.topology.dim - 1
        ft = self.facet_tags
        W0 = (self.W.sub(0), self.Vu)
        bcs = []
        c = self.c
        self.bed_g = None
        for tag, fn in ((BED, self._bed_values),
                        (INLET, lambda x: np.vstack([self.bagnold_u(x[1], 1.0) - c, 0 * x[0]])),
                        (OUTLET, lambda x: np.vstack([self.bagnold_u(x[1], self.h_f) + self.bed_speed()[-1],
                                                      0 * x[0]]))):
            g = fem.Function(self.Vu)
            g.interpolate(fn)
            if tag == BED:
                self.bed_g = g
            dofs = compat.locate_dofs_topological(W0, fdim, ft.indices[ft.values == tag])
            bcs.append(fem.dirichletbc(g, dofs, self.W.sub(0)))
        return bcs

    def bed_speed(self, h=None) -> np.ndarray:
        """Bed velocity (moving frame) at the columns: -c, or, with ``film_bed = "front"``,
        -c χ(h) with χ a C¹ step from 0 where h <= 1.5 h_f to 1 where h >= 3 h_f: the bed
        under the film moves with the front (a slip zone at the contact line, two film
        depths wide in h), so that the film does not enter the front supercritically."""
        h = self.h if h is None else h
        if self.case.film_bed == "lab":
            return np.full(h.shape, -self.c)
        r = np.clip((h / self.h_f - 1.5) / 1.5, 0.0, 1.0)
        return -self.c * r * r * (3.0 - 2.0 * r)

    def _bed_values(self, x):
        return np.vstack([np.interp(x[0], self.xi, self.bed_speed()), 0 * x[0]])

    def update_bed(self) -> None:
        """Re-impose the bed velocity for the current surface (moves with the contact line)."""
        if self.case.film_bed != "lab":
            self.bed_g.interpolate(self._bed_values)
            self.bed_g.x.scatter_forward()

    # ------------------------------------------------------------ state
    def initial_state(self, kind: str = "travelling"):
        """Initial velocity on the initial shape; p lithostatic.

        ``"travelling"``: the kinematics of the depth-averaged travelling wave, with the Bagnold
        shape (5/3)(1 - (1 - z/h)^{3/2}) in every column. Film on the lab bed: lab-frame mean
        velocity c + q/h, q = h∞(ū∞ - c) (uniform flux). Film bed moving with the front: columns
        deeper than 3 h_f move at c, the film keeps its own Bagnold velocity relative to its bed,
        blended by the step χ(h) of `bed_speed`.
        ``"bagnold"``: the local uniform-flow profile of each column. Measured at Fr = 2: the
        front columns then move at about a third of c, the upstream flow runs into them and
        the front steepens (docs/front.md).
        """
        if kind not in ("travelling", "bagnold"):
            raise ValueError(f"initial_state: unknown kind {kind!r}")
        cos_t = math.cos(self.case.theta)
        hx = lambda x: np.interp(x[0], self.xi, self.h)  # noqa: E731
        r = np.clip((self.h / self.h_f - 1.5) / 1.5, 0.0, 1.0)
        chi = r * r * (3.0 - 2.0 * r) if kind == "travelling" else np.zeros_like(r)

        q_lab = self.bagnold_mean(1.0) - self.c      # the uniform front-frame flux, film on the lab bed

        def fu(x):
            hh = hx(x)
            z = np.minimum(x[1], hh)
            shape = (5.0 / 3.0) * (1.0 - np.clip(1.0 - z / hh, 0.0, None) ** 1.5)
            if kind == "travelling" and self.case.film_bed == "lab":
                # lab-frame mean velocity c + q/h: the front-frame flux is q in every column
                return np.vstack([(self.c + q_lab / hh) * shape - self.c, 0 * x[0]])
            ch = np.interp(x[0], self.xi, chi)
            u_rel = ch * self.c * shape + (1.0 - ch) * self.bagnold_u(z, hh)
            return np.vstack([u_rel + np.interp(x[0], self.xi, self.bed_speed()), 0 * x[0]])

        self.U.sub(0).interpolate(fu)
        self.U.sub(1).interpolate(lambda x: cos_t * np.clip(hx(x) - x[1], 0.0, None))
        self.U.x.scatter_forward()
        self.U_n.x.array[:] = self.U.x.array
        self.U_nm1.x.array[:] = self.U.x.array

    def velocity(self):
        """u as a Function on the collapsed velocity space (a copy by the dof map kept from
        the set-up: `collapse()` would rebuild the space on every call)."""
        if not hasattr(self, "_u_out"):
            self._u_out = fem.Function(self.Vu)
        self._u_out.x.array[:] = self.U.x.array[self.u_dofs]
        return self._u_out

    def column_flux(self, u=None):
        """q at the cell mid-lines ξ_{i+1/2} (moving frame), on every rank."""
        u = u if u is not None else self.velocity()
        hm = 0.5 * (self.h[1:] + self.h[:-1])
        ns = self.s_simpson.size
        pts = np.column_stack([np.repeat(self.xi_mid, ns), (hm[:, None] * self.s_simpson[None, :]).ravel()])
        vals = self.locator(u, np.repeat(np.arange(self.nx), ns), np.tile(self.s_simpson, self.nx),
                            pts)[:, 0].reshape(hm.size, -1)
        if np.any(np.isnan(vals)):
            raise SolveError("column flux: a sampling point fell outside the mesh", {})
        return hm * (vals @ self.w_simpson)

    def da_flux_derivatives(self, hf, slope):
        """∂q/∂h and -∂q/∂h' of the depth-averaged flux q = h(ū - c) at faces (the model used
        to make the surface update implicit; it does not enter the steady state).

        ū is the quasi-static uniform flow of depth h under the effective slope tan θ - h':
        ū = (2/5) I(μ) sqrt(φ cos θ) h^{3/2} / (d/h∞), μ = tan θ - h' kept inside the law's
        range (a preconditioner may be approximate; the FEM flux q is what moves the surface).
        """
        r = self.case.rheo
        lo, hi = r.mu0, r.mu_max
        mu = np.clip(math.tan(self.case.theta) - slope, lo + 1e-3 * (math.tan(self.case.theta) - lo),
                     hi - 1e-3 * (hi - math.tan(self.case.theta)) if math.isfinite(hi) else np.inf)
        I = r.inverse(mu)
        kb = 0.4 * math.sqrt(self.case.phi * math.cos(self.case.theta)) / self.d_over_h
        ubar = kb * I * hf**1.5
        a = 2.5 * ubar + self.bed_speed(hf)
        K = hf * kb * hf**1.5 / r.dmu_dI(I)
        return a, K

    def implicit_increment(self, q, dt):
        """δh = h^{n+1} - h^n of the linearly implicit column mass balance:

        δh_i/dt + [F_{i+1/2} - F_{i-1/2}]/Δ_i = 0,
        F_{i+1/2} = q_{i+1/2} + a (δh_i + δh_{i+1})/2 - K (δh_{i+1} - δh_i)/(ξ_{i+1} - ξ_i),

        with q the FEM column flux at the mid-lines and (a, K) the depth-averaged derivatives
        (`da_flux_derivatives`). The correction vanishes when δh = 0, so the steady state is
        exactly q uniform; it makes the update implicit for the advection of thin parts
        (central explicit advection of the film is unstable) and for the slope-driven flux.
        """
        from scipy.linalg import solve_banded

        h, xi = self.h, self.xi
        dxf = np.diff(xi)
        a, K = self.da_flux_derivatives(0.5 * (h[1:] + h[:-1]), np.diff(h) / dxf)
        width = 0.5 * (xi[2:] - xi[:-2])
        m = h.size - 2                       # interior unknowns δh_1 .. δh_{N-1}
        main = np.ones(m) / dt
        up = np.zeros(m)
        lo = np.zeros(m)
        # face i+1/2 (index f = i) contributes +F to node i and -F to node i+1
        cf_left = 0.5 * a + K / dxf           # coefficient of δh_i in F_{i+1/2}
        cf_right = 0.5 * a - K / dxf          # coefficient of δh_{i+1} in F_{i+1/2}
        k = np.arange(1, h.size - 1)          # node indices
        # + F_{k+1/2}/Δ_k
        main += cf_left[k] / width
        up[:-1] += (cf_right[k] / width)[:-1]
        # - F_{k-1/2}/Δ_k
        main -= cf_right[k - 1] / width
        lo[1:] -= (cf_left[k - 1] / width)[1:]
        rhs = -(q[k] - q[k - 1]) / width
        ab = np.zeros((3, m))
        ab[0, 1:] = up[:-1]
        ab[1] = main
        ab[2, :-1] = lo[1:]
        out = np.zeros_like(h)
        out[1:-1] = solve_banded((1, 1), ab, rhs)
        # the fluxes through the end faces, corrections included: the exact mass budget
        F = q + cf_left * out[:-1] + cf_right * out[1:]
        self.boundary_flux = (float(F[0]), float(F[-1]))
        return out

    def mass(self) -> float:
        """Σ Δ_i h_i on the dual cells (the quantity the update conserves)."""
        width = np.empty_like(self.h)
        width[1:-1] = 0.5 * (self.xi[2:] - self.xi[:-2])
        width[0] = 0.5 * (self.xi[1] - self.xi[0])
        width[-1] = 0.5 * (self.xi[-1] - self.xi[-2])
        return float(np.dot(width, self.h))

    def surface_normal_velocity(self, u=None):
        """u·n at the surface nodes (per unit normal), on every rank: the kinematic residual."""
        u = u if u is not None else self.velocity()
        pts = np.column_stack([self.xi, self.h])
        uv = self.locator(u, np.minimum(np.arange(self.xi.size), self.nx - 1), np.ones(self.xi.size), pts)
        slope = np.gradient(self.h, self.xi)
        return (uv[:, 1] - uv[:, 0] * slope) / np.sqrt(1 + slope**2)

    def move_surface(self, h_new, dt):
        """Move the mesh to h_new; set the mesh velocity (0, s (h_new - h)/dt)."""
        hdot = (h_new - self.h) / dt
        wa = self.w.x.array.reshape(-1, 2)
        wa[:, 0] = 0.0
        wa[:, 1] = self._w_s * hdot[self._w_col]
        self.w.x.scatter_forward()
        self.h = h_new.copy()
        self._place_nodes(self.h)

    # ------------------------------------------------------------ one step
    def step(self, dt: float, dt_prev: float | None, scheme: str = "bdf2") -> dict:
        """Flow at t + dt on the current geometry (FSSA), then the surface by q; returns info."""
        self.k.set_step(dt, dt_prev, scheme)
        self.fssa_dt.value = self.case.fssa * dt
        # initial guess: the previous state. Linear extrapolation in time was tried and fails
        # more often (measured at Fr = 2: a step it fails at converges from u_n in 21 its).
        self.U.x.array[:] = self.U_n.x.array
        self.update_bed()
        t0 = time.perf_counter()
        try:
            rep = self.solver.solve(raise_on_failure=True)
        finally:
            self.timings["newton"] = self.timings.get("newton", 0.0) + time.perf_counter() - t0
        t0 = time.perf_counter()
        u = self.velocity()
        q = self.column_flux(u)
        dh = self.implicit_increment(q, dt)
        self.timings["surface"] = self.timings.get("surface", 0.0) + time.perf_counter() - t0
        h_new = self.h + dh
        if np.any(h_new <= 0.2 * self.h_f):
            raise SolveError(f"surface update makes the layer vanish (min h = {h_new.min():.3g})",
                             {"min_h": float(h_new.min())})
        # the velocity's rate of change (units g): a steady state must have it small too, or
        # the first steps from a travelling-wave initial state (uniform flux, small u·n)
        # would pass the surface criteria before the flow has adjusted
        du = np.abs(self.U.x.array[self.u_dofs] - self.U_n.x.array[self.u_dofs])
        accel = self.comm.allreduce(float(du.max()) if du.size else 0.0, op=MPI.MAX) / dt
        self.U_nm1.x.array[:] = self.U_n.x.array
        self.U_n.x.array[:] = self.U.x.array
        self.move_surface(h_new, dt)
        return {"newton": rep["iterations"], "q": q, "dh_dt": dh / dt, "acceleration": accel}

    # ------------------------------------------------------------ diagnostics
    def diagnostics(self, q=None) -> dict:
        """Kinematic residual max|u·n|/c, flux non-uniformity (units c h∞), mass drift."""
        u = self.velocity()
        q = self.column_flux(u) if q is None else q
        un = self.surface_normal_velocity(u)
        q_target = self.bagnold_mean(1.0) - self.c  # h∞ (ū∞ - c), = the film's by the choice of c
        return {"kinematic_residual": float(np.nanmax(np.abs(un[1:-1])) / self.c),
                "flux_nonuniformity": float((q.max() - q.min()) / self.c),
                "flux_error": float(np.max(np.abs(q - q_target)) / self.c),
                "xi_half": self.xi_at(0.5), "h_max": float(self.h.max())}

    def bagnold_mean(self, depth):
        return 0.6 * float(self.bagnold_u(depth, depth))

    def xi_at(self, H: float) -> float:
        """ξ where h crosses H, searching from the film side."""
        from continuum.physics.travelling import _crossing
        return _crossing(self.xi, self.h, H)

    # ------------------------------------------------------------ time march
    def march(self, t_end: float, dt0: float, dt_max: float, growth: float = 1.15,
              steady_tol: float = 1e-3, flux_tol: float = 1e-3, callback=None,
              max_halvings: int = 6, t0: float = 0.0, dt_prev: float | None = None,
              criterion: str = "kinematic", history: dict | None = None,
              accel_tol: float = 1e-4) -> dict:
        """March to t_end or to the steady state; BDF2 with variable step, halving on failure.
        ``history`` (from a checkpoint) is continued; ``self.dt_next`` is the step it would take
        next (saved in checkpoints)."""
        hist = history if history is not None else {
            k: [] for k in ("t", "dt", "newton", "kinematic_residual", "surface_speed", "acceleration",
                            "flux_nonuniformity", "xi_half", "mass_error")}
        hist.setdefault("retries", 0)
        t, dt, n = t0, dt0, len(hist["t"])
        self.history = hist  # kept on the object so that a failed run can still be written
        reached = False
        wall0 = time.perf_counter()
        while t < t_end - 1e-12:
            info, dt_n, retries = solve_with_halving(
                lambda h: self.step(h, dt_prev, "bdf2" if dt_prev else "be"), min(dt, t_end - t),
                max_halvings)
            hist["retries"] += retries
            t += dt_n
            n += 1
            t_d = time.perf_counter()
            dg = self.diagnostics(info["q"])
            self.timings["diagnostics"] = self.timings.get("diagnostics", 0.0) + time.perf_counter() - t_d
            dg["surface_speed"] = float(np.max(np.abs(info["dh_dt"])) / self.c)
            dg["acceleration"] = info["acceleration"]
            mass_err = self.mass_error(dt_n)
            for k, v in (("t", t), ("dt", dt_n), ("newton", info["newton"]),
                         ("kinematic_residual", dg["kinematic_residual"]),
                         ("surface_speed", dg["surface_speed"]), ("acceleration", dg["acceleration"]),
                         ("flux_nonuniformity", dg["flux_nonuniformity"]), ("xi_half", dg["xi_half"]),
                         ("mass_error", mass_err)):
                hist[k].append(v)
            dt_prev = dt_n
            dt = min(dt_n * (growth if info["newton"] <= 8 else 1.0), dt_max)
            self.dt_next, self.dt_prev, self.t = dt, dt_prev, t    # what a checkpoint needs
            if callback:
                callback(t, n, dg, info, self)
            # "kinematic" (the issue's): max |u·n|/c at the surface nodes and the column-flux
            # spread below tolerance. "stationary": max |∂h/∂t|/c instead of |u·n|/c: on coarse
            # meshes the pointwise u·n has a discretisation floor (docs/front.md: 3.0e-3 with
            # dx = 0.5, nz = 4) while the surface no longer moves
            motion = dg["kinematic_residual"] if criterion == "kinematic" else dg["surface_speed"]
            if motion < steady_tol and dg["flux_nonuniformity"] < flux_tol and dg["acceleration"] < accel_tol:
                reached = True
                break
        hist.update(steps=n, reached_steady=reached, wall_time=time.perf_counter() - wall0, t_final=t,
                    dt_prev=dt_prev)
        return hist

    def mass_error(self, dt) -> float:
        """Relative error of the mass budget after a step of length dt:
        mass - (mass0 + Σ dt (F_in - F_out)), F the end-face fluxes of the last update."""
        if dt > 0.0:
            f_in, f_out = self.boundary_flux
            self._inflow_total = getattr(self, "_inflow_total", 0.0) + dt * (f_in - f_out)
        return (self.mass() - (self.mass0 + getattr(self, "_inflow_total", 0.0))) / self.mass0

    # ------------------------------------------------------------ post-processing
    def columns(self, u=None) -> dict:
        """Depth-averaged quantities at every column ξ_i, lab frame (u + c), nondimensional:
        h, q_lab = ∫u dz, ū, α = h∫u²dz/q², mean inertial number (Eq. defI), local Froude."""
        u = u if u is not None else self.velocity()
        ns = self.s_simpson.size
        n = self.xi.size
        i = np.repeat(np.minimum(np.arange(n), self.nx - 1), ns)
        pts = np.column_stack([np.repeat(self.xi, ns), (self.h[:, None] * self.s_simpson[None, :]).ravel()])
        ul = self.locator(u, i, np.tile(self.s_simpson, n), pts)[:, 0].reshape(n, ns) + self.c
        q = self.h * (ul @ self.w_simpson)
        q2 = self.h * ((ul * ul) @ self.w_simpson)
        ubar = q / self.h
        cos_t = math.cos(self.case.theta)
        # the inertial number at the bed (P1 interpolant of the FEM's I at the bed nodes):
        # the basal friction coefficient is μ(I_bed)
        I1 = self.output_fields()["I"]
        I_bed = self.locator(I1, np.minimum(np.arange(n), self.nx - 1), np.full(n, 1e-12),
                             np.column_stack([self.xi, np.zeros(n)]))[:, 0]
        return {"xi": self.xi.copy(), "h": self.h.copy(), "q_lab": q, "u_mean": ubar, "I_bed": I_bed,
                "alpha": self.h * q2 / q**2,
                "I_mean": 2.5 * ubar * self.d_over_h / (self.h * np.sqrt(self.case.phi * self.h * cos_t)),
                "froude_local": ubar / np.sqrt(self.h * cos_t)}

    def profiles(self, stations, n: int = 33, u=None) -> dict:
        """Lab-frame u(z) at stations ξ (nondimensional): {ξ: (z, u)}."""
        u = u if u is not None else self.velocity()
        out = {}
        for x in stations:
            i = int(np.clip(np.searchsorted(self.xi, x) - 1, 0, self.nx - 1))
            t = (x - self.xi[i]) / (self.xi[i + 1] - self.xi[i])
            hx = (1 - t) * self.h[i] + t * self.h[i + 1]
            s = np.linspace(1e-12, 1 - 1e-12, n)
            pts = np.column_stack([np.full(n, x), s * hx])
            out[float(x)] = (s * hx, self.locator(u, np.full(n, i), s, pts)[:, 0] + self.c)
        return out


    def stress_columns(self) -> dict:
        """Depth integrals that the Saint-Venant balance approximates, at every column (units
        ρ_b g h∞²): S = ∫_0^h (p - 2η ∂u/∂x) dz (= ∫ -σ_xx dz, the longitudinal normal stress)
        against its hydrostatic value cos θ h²/2, and the bed shear stress τ_b = η ∂u/∂z at z = 0."""
        if not hasattr(self, "_stress_expr"):
            u, p = ufl.split(self.U)
            rf = flow.rheofields(u, p, self.case.rheology, self.k)
            self.V1 = getattr(self, "V1", None) or compat.scalar_space(self.msh, 1)
            self._Vd = compat.discontinuous_space(self.msh, 2)
            self._stress_expr = (compat.expression(p - 2.0 * rf.eta * u[0].dx(0), self._Vd),
                                 compat.expression(rf.eta * (u[0].dx(1) + u[1].dx(0)), self._Vd))
        sxx, txz = fem.Function(self._Vd), fem.Function(self._Vd)
        sxx.interpolate(self._stress_expr[0])
        txz.interpolate(self._stress_expr[1])
        n, ns = self.xi.size, self.s_simpson.size
        i = np.repeat(np.minimum(np.arange(n), self.nx - 1), ns)
        # the last column node belongs to the last cell column: sample it from inside
        xs = np.minimum(np.repeat(self.xi, ns), self.xi[-1] - 1e-12 * (1 + abs(self.xi[-1])))
        pts = np.column_stack([xs, (self.h[:, None] * self.s_simpson[None, :]).ravel()])
        S = self.h * (self.locator(sxx, i, np.tile(self.s_simpson, n), pts)[:, 0].reshape(n, ns) @ self.w_simpson)
        tb = self.locator(txz, np.minimum(np.arange(n), self.nx - 1), np.full(n, 1e-12),
                          np.column_stack([xs[::ns], np.zeros(n)]))[:, 0]
        return {"S": S, "S_hydrostatic": 0.5 * math.cos(self.case.theta) * self.h**2, "tau_b": tb}

    # ------------------------------------------------------------ checkpoints
    def save_checkpoint(self, directory, case_dict: dict) -> None:
        """Everything the march needs to continue exactly: t, the next and previous steps,
        h, the BDF2 levels U_n, U_{n-1}, the mesh velocity, the mass budget and the history.
        One file per rank (its owned values, keyed independently of the partition), written to
        a temporary name and renamed, so that an interruption leaves the previous one."""
        import json
        import os
        from pathlib import Path

        from continuum.fem import checkpoint as ck

        d = Path(directory)
        r = self.comm.rank
        tmp = d / f"checkpoint.{r}.tmp.npz"
        # the fields keyed independently of the partition (continuum.fem.checkpoint); h and the
        # mass budget are the same on every rank
        np.savez(tmp, h=self.h, mass0=self.mass0, inflow=getattr(self, "_inflow_total", 0.0),
                 **ck.save_groups(*self._checkpoint_groups()))
        os.replace(tmp, d / f"checkpoint.{r}.npz")
        if r == 0:
            meta = {"t": self.t, "dt_next": self.dt_next, "dt_prev": self.dt_prev, "ranks": self.comm.size,
                    "case": case_dict, "history": {k: (list(v) if isinstance(v, (list, tuple)) else v)
                                                   for k, v in self.history.items()}}
            with open(d / "checkpoint.tmp.json", "w") as fh:
                json.dump(meta, fh)
            os.replace(d / "checkpoint.tmp.json", d / "checkpoint.json")
        self.comm.Barrier()

    def _checkpoint_groups(self):
        from continuum.fem import checkpoint as ck
        if not hasattr(self, "_ckpt_groups"):
            self._ckpt_groups = ck.mixed_groups(self.W, "W") + [ck.plain_group(self.w.function_space, "w")]
        arrays = {"W0": {"U_n": self.U_n.x.array, "U_nm1": self.U_nm1.x.array},
                  "w": {"w": self.w.x.array}}
        arrays["W1"] = arrays["W0"]
        return self._ckpt_groups, arrays

    def load_checkpoint(self, directory) -> dict:
        """Restore a `save_checkpoint` state on any number of ranks; returns its metadata
        (t, steps, history)."""
        import json
        from pathlib import Path

        d = Path(directory)
        with open(d / "checkpoint.json") as fh:
            meta = json.load(fh)
        from continuum.fem import checkpoint as ck

        parts = [np.load(d / f"checkpoint.{r}.npz") for r in range(meta["ranks"])]
        z = parts[0]
        self.h = np.array(z["h"])
        self._place_nodes(self.h)          # the keys are the coordinates of the moved mesh
        ck.load_groups(*self._checkpoint_groups(), parts, str(d))
        self.U.x.array[:] = self.U_n.x.array
        self.mass0, self._inflow_total = float(z["mass0"]), float(z["inflow"])
        self.t, self.dt_next, self.dt_prev = meta["t"], meta["dt_next"], meta["dt_prev"]
        return meta

    def output_fields(self) -> dict:
        """Degree-1 Functions (nondimensional) for the writers: lab-frame u, p, I, η."""
        if not hasattr(self, "_derived"):
            u, p = ufl.split(self.U)
            rf = flow.rheofields(u, p, self.case.rheology, self.k)
            self.V1 = compat.scalar_space(self.msh, 1)
            self._derived = {n: compat.expression(e, self.V1) for n, e in
                             (("I", rf.I), ("eta", rf.eta), ("gamma_dot", rf.gamma_dot))}
        # lab frame: the velocity plus c
        return flow.degree1_fields(self.V1v, self.V1, self.velocity(), self.U.sub(1).collapse(),
                                   self._derived, u_shift=self.c)


def plain_case(case: FrontCase) -> dict:
    """The case as JSON-comparable data (what a checkpoint must match)."""
    import json

    from continuum.io.results import plain
    return json.loads(json.dumps(plain(case.to_dict())))


def _drift(hist: dict, c: float):
    """dξ(H = 1/2)/dt over the last fifth of the run, over c (0 for a front moving at c)."""
    t, x = np.asarray(hist.get("t", [])), np.asarray(hist.get("xi_half", []))
    if t.size < 5 or t[-1] <= t[0]:
        return None
    m = t >= t[-1] - 0.2 * (t[-1] - t[0])
    if m.sum() < 2 or t[m][-1] <= t[m][0]:
        return None
    return float((x[m][-1] - x[m][0]) / (t[m][-1] - t[m][0]) / c)


def theory_comparison(case: FrontCase, cols: dict) -> tuple[dict, list]:
    """The simulated H(ξ) against the depth-averaged fronts (aligned at H = 1/2): the wave over
    the same film (`travelling.FilmFront`, when the film is subcritical) and the seed's front
    without film, each with α = 1 and 5/4. Returns (metrics, curves for the figure)."""
    from continuum.physics import travelling as tr

    xi, H = cols["xi"], cols["h"]
    hf = case.h_film / case.h
    metrics, curves = {}, []
    for a in (1.0, 1.25):
        film = case.film_theory(a)
        if film is not None:
            X, Hh = film.profile()
            lev = (0.2, 0.8) if hf < 0.1 else (hf + 0.2 * (1 - hf), hf + 0.8 * (1 - hf))
            metrics[f"film_alpha_{a:g}"] = tr.compare_with_profile(xi, H, X, Hh, h_lo=max(0.1, hf + 0.05),
                                                                   h_hi=0.95, levels=lev)
            curves.append((X, Hh, f"depth-averaged over the film, alpha = {a:g}"))
        if hf < 0.1:
            th = case.theory(a)
            metrics[f"seed_alpha_{a:g}"] = tr.compare_with_theory(xi, H, th)
            Xt, Ht = th.profile(0.01 if th.has_tail else 0.0, 0.99, 800)
            x = Xt / th.slope_excess
            curves.append((x - tr._crossing(x, Ht, 0.5), Ht, f"seed's front (no film), alpha = {a:g}"))
    film = case.film_theory(1.25)
    if film is not None:
        # case 4: the depth-averaged wave with the α(h) measured here
        a_h, da_h = tr.alpha_of_h_from_columns(H, cols["alpha"], hf * 1.001)
        var = tr.FilmFront(case.rheo, case.theta, case.froude_number, hf, case.d / case.h, 1.25,
                           case.phi, alpha_of_h=a_h, dalpha_of_h=da_h)
        X, Hh = var.profile()
        lev = (0.2, 0.8) if hf < 0.1 else (hf + 0.2 * (1 - hf), hf + 0.8 * (1 - hf))
        metrics["film_alpha_measured"] = tr.compare_with_profile(xi, H, X, Hh, h_lo=max(0.1, hf + 0.05),
                                                                 h_hi=0.95, levels=lev)
        curves.append((X, Hh, "depth-averaged over the film, measured alpha(h)"))
        # case 3: front rheometry with α = 1, 5/4 and the local α(ξ), against the imposed law
        o = np.argsort(xi)
        q = float(np.mean(cols["q_lab"] - film.c * H))       # front-frame flux (uniform when steady)
        band = (H[o] > hf + 0.1 * (1 - hf)) & (H[o] < 0.95)
        rheo = {}
        for name, a in (("1", 1.0), ("1.25", 1.25), ("local", cols["alpha"][o])):
            I, mu = tr.front_rheometry(xi[o], H[o], a, q, film.c, case.theta, case.d / case.h, case.phi)
            b = band[1:-1]
            err = mu[b] - case.rheo.mu(I[b])
            rheo[f"alpha_{name}"] = {"rms_mu_error": float(np.sqrt(np.mean(err**2))),
                                     "max_mu_error": float(np.max(np.abs(err))),
                                     "I_range": [float(I[b].min()), float(I[b].max())]}
        # what the depth-resolved flow actually has at the bed: μ(I_bed). The gap between the
        # rheometry with the local α and μ(I_bed) is what the Saint-Venant balance leaves out
        # (non-hydrostatic pressure, longitudinal stresses); μ(Ī) - μ(I_bed) is the error of
        # the Bagnold closure of the basal friction
        b = band[1:-1]
        I, mu_loc = tr.front_rheometry(xi[o], H[o], cols["alpha"][o], q, film.c, case.theta,
                                       case.d / case.h, case.phi)
        mu_bed = case.rheo.mu(cols["I_bed"][o][1:-1][b])
        # the gap closed: the exact depth-integrated balance differs from the Saint-Venant one by
        # d/dξ[S - cos θ h²/2]/(h cos θ) (non-hydrostatic and deviatoric normal stress) and by the
        # bed shear τ_b against μ(I_bed) times the hydrostatic bed pressure
        st = cols.get("stress")
        if st is not None:
            ct = math.cos(case.theta)
            xo, Ho = xi[o], H[o]
            corr = np.gradient(st["S"][o] - st["S_hydrostatic"][o], xo) / (Ho * ct)
            mu_tb = st["tau_b"][o] / (Ho * ct)          # τ_b over the hydrostatic bed pressure
            rheo["exact_balance"] = {
                "rms_rheometry_local_alpha_minus_normal_stress_term_minus_tau_b":
                    float(np.sqrt(np.mean((mu_loc[b] - corr[1:-1][b] - mu_tb[1:-1][b]) ** 2))),
                "rms_normal_stress_term": float(np.sqrt(np.mean(corr[1:-1][b] ** 2))),
                "rms_tau_b_over_p_hydro_minus_mu_bed": float(np.sqrt(np.mean((mu_tb[1:-1][b] - mu_bed) ** 2)))}
        rheo["basal"] = {"rms_rheometry_local_alpha_minus_mu_bed": float(np.sqrt(np.mean((mu_loc[b] - mu_bed) ** 2))),
                         "rms_mu_Ibar_minus_mu_bed": float(np.sqrt(np.mean((case.rheo.mu(I[b]) - mu_bed) ** 2))),
                         "mean_mu_Ibar_minus_mu_bed": float(np.mean(case.rheo.mu(I[b]) - mu_bed))}
        metrics["rheometry"] = rheo
    return metrics, curves


def write_front_figures(out, case: FrontCase, cols: dict, curves: list, prof: dict) -> list:
    """front_comparison.png (H(ξ) with the theories), front_alpha.png (α, Ī, Fr along ξ),
    front_profiles.png (lab-frame u(z)/ū at stations)."""
    from continuum.io import plots
    from continuum.physics import travelling as tr

    xi = tr.align_at_half(cols["xi"], cols["h"])
    sel = (xi > -25) & (xi < 12)
    fig, ax = plots.new_figure()
    ax = ax[0][0]
    ax.plot(xi[sel], cols["h"][sel], "k.-", ms=3, label="depth-resolved mu(I) (this run)")
    for X, Hh, lab in curves:
        m = (X > -25) & (X < 12)
        ax.plot(X[m], Hh[m], label=lab)
    ax.set_xlabel("xi / h_inf (H = 1/2 at 0)")
    ax.set_ylabel("H = h / h_inf")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(f"travelling front, Fr = {case.froude_number:.3g}, h_f = {case.h_film_over_d:g} d", fontsize=9)
    paths = [plots.save(fig, str(out / "front_comparison.png"))]
    fig, axs = plots.new_figure(3, (12, 3.4))
    for a, key, lab in zip(axs[0], ("alpha", "I_mean", "froude_local"), ("alpha = h<u^2>/<u>^2", "mean I", "local Fr")):
        a.plot(xi[sel], cols[key][sel], "k.-", ms=3)
        if key == "alpha":
            a.axhline(1.25, color="C1", lw=0.8, label="Bagnold 5/4")
            a.legend(fontsize=7)
        a.set_xlabel("xi / h_inf")
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
    paths.append(plots.save(fig, str(out / "front_alpha.png")))
    fig, ax = plots.new_figure()
    ax = ax[0][0]
    for x0, (z, u) in prof.items():
        hz = z[-1]
        ax.plot(u / np.mean(u), z / hz, label=f"xi = {x0:.2f} h_inf, h = {hz:.2f}")
    paths.append(plots.finish_profiles(ax, str(out / "front_profiles.png")))
    return paths


def run_front_script(case: FrontCase, outdir, comm=MPI.COMM_WORLD) -> tuple[int, dict | None]:
    """`run_front` for the validation scripts: (exit code, summary); a run that does not finish
    prints why (rank 0) and gives code 1, as does one that ends unsteady."""
    try:
        s = run_front(case, outdir, comm)
    except SolveError as e:
        if comm.rank == 0:
            print(f"not converged: {e}")
        return 1, None
    return (0 if s["steady"] else 1), s


def run_front(case: FrontCase, outdir, comm=MPI.COMM_WORLD, progress=True, resume=None,
              checkpoint_every: int = 50) -> dict:
    """March a case to its steady state (or t_end) and write results/<case>/ (rank 0).

    Writes front_profile.csv (xi, h in m; alpha; q, I, Fr local), history.csv and
    summary.json with ``steady`` saying whether the steady-state criteria were met; an
    unconverged run is written as such, with the reason.
    """
    from continuum.io import results

    out = results.prepare(outdir, comm)
    wall0 = time.perf_counter()
    fr = TravellingFront(case, comm)
    fr.initial_state()
    start = {}
    if resume is not None:
        import json
        from pathlib import Path

        with open(Path(resume) / "checkpoint.json") as fh:
            saved = json.load(fh)["case"]
        # t_end may change (a run is continued further); nothing else may
        if {k: v for k, v in saved.items() if k != "t_end"} != \
                {k: v for k, v in plain_case(case).items() if k != "t_end"}:
            raise SolveError(f"checkpoint in {resume} is of another case: resume with the case file "
                             f"and flags of the interrupted run", {})
        meta = fr.load_checkpoint(resume)
        start = dict(t0=meta["t"], dt0=meta["dt_next"], dt_prev=meta["dt_prev"], history=meta["history"])
    sc = case.scales
    log = (lambda *a: print(*a, flush=True)) if (progress and comm.rank == 0) else (lambda *a: None)
    log(f"front: {fr.xi.size} columns x {fr.nz} layers, {fr.ndofs} dofs, Fr = {case.froude_number:.3f}, "
        f"c = {case.c:.4g} m/s, domain [{-case.length_up:g}, {case.length_down:g}] h_inf")

    def cb(t, n, dg, info, _):
        if checkpoint_every and n % checkpoint_every == 0:
            fr.save_checkpoint(out, plain_case(case))
        if n % 10 == 0:
            el = time.perf_counter() - wall0
            log(f"  t = {t:8.3f} ({t * sc['time']:.3g} s)  step {n:5d}  newton {info['newton']:2d}  "
                f"|u.n|/c = {dg['kinematic_residual']:.2e}  flux spread = {dg['flux_nonuniformity']:.2e}  "
                f"xi(H=1/2) = {dg['xi_half']:.3f}  wall {el:.0f} s, "
                f"<= {el * (case.t_end - t) / max(t, 1e-9):.0f} s left to t_end")

    failure = None
    try:
        kw = dict(t0=0.0, dt0=case.dt, dt_prev=None, history=None)
        kw.update(start)
        hist = fr.march(case.t_end, kw.pop("dt0"), case.dt_max, steady_tol=case.steady_tol,
                        flux_tol=case.flux_tol, callback=cb, criterion=case.steady_criterion, **kw)
    except SolveError as e:
        failure = str(e)
        hist = dict(getattr(fr, "history", {}), reached_steady=False)
        hist["steps"] = len(hist.get("dt", []))
        hist["t_final"] = hist["t"][-1] if hist.get("t") else 0.0
    cols = fr.columns()
    cols["stress"] = fr.stress_columns()
    dg = fr.diagnostics()
    if hist.get("t"):
        # the criteria as the march evaluated them: on the geometry of the last solve (after it
        # the surface moved by one step, and u has not been recomputed there)
        dg["kinematic_residual"] = hist["kinematic_residual"][-1]
        dg["flux_nonuniformity"] = hist["flux_nonuniformity"][-1]
    summary = {
        "case": case.to_dict(), "c": case.c, "h_inf": case.h, "froude": case.froude_number,
        "steady": bool(hist.get("reached_steady")) and failure is None,
        "steady_criterion": case.steady_criterion,
        "failure": failure, "kinematic_residual": dg["kinematic_residual"],
        "surface_speed": hist["surface_speed"][-1] if hist.get("surface_speed") else None,
        "acceleration": hist["acceleration"][-1] if hist.get("acceleration") else None,
        "front_drift_over_c": _drift(hist, fr.c), "flux_error": dg["flux_error"],
        "flux_nonuniformity": dg["flux_nonuniformity"],
        "mass_error": fr.mass_error(0.0), "dofs": fr.ndofs,
        "columns": int(fr.xi.size), "layers": fr.nz,
        "steps": hist.get("steps"), "t_reached": hist.get("t_final"),
        "wall_time_s": time.perf_counter() - wall0, "timings": fr.timings,
        "upstream_alpha": float(cols["alpha"][1]), "upstream_h": float(cols["h"][1]),
        "xi_half_m": fr.xi_at(0.5) * case.h,
    }
    if summary["steady"]:
        metrics, curves = theory_comparison(case, cols)
        summary["comparison"] = metrics
        summary["alpha_min"] = float(np.nanmin(cols["alpha"][1:-1]))
        summary["xi_alpha_min"] = float((cols["xi"] - fr.xi_at(0.5))[1:-1][np.nanargmin(cols["alpha"][1:-1])])
        xh = fr.xi_at(0.5)
        stations = [xh + d for d in (-10.0, -4.0, -2.0, 0.0, 1.0, 2.0)
                    if fr.xi[0] < xh + d < fr.xi[-1]]
        prof = fr.profiles(stations)
        if comm.rank == 0:
            write_front_figures(out, case, cols, curves, {k - xh: v for k, v in prof.items()})
            results.write_table(out / "profiles.csv",
                                {f"{name}_{i}": arr for i, (x0, (z, u)) in enumerate(prof.items())
                                 for name, arr in (("z", z * case.h), ("u", u * sc["velocity"]))}, comm=None)
    # the fields for ParaView / `continuum inspect` (written also for an unfinished run: the
    # summary says whether it is steady)
    results.write_fields(out / "fields.xdmf", fr.msh, fr.output_fields(), sc, comm=comm)
    results.write_table(out / "front_profile.csv",
                        {"xi": cols["xi"] * case.h, "h": cols["h"] * case.h, "alpha": cols["alpha"],
                         "q_lab": cols["q_lab"] * case.h * sc["velocity"], "I_mean": cols["I_mean"],
                         "froude_local": cols["froude_local"]}, comm=comm)
    if hist.get("t"):
        results.write_table(out / "history.csv", {k: hist[k] for k in ("t", "dt", "newton", "kinematic_residual",
                                                                          "surface_speed", "acceleration", "flux_nonuniformity",
                                                                          "xi_half", "mass_error")},
                            comm=comm)
    results.write_summary(out / "summary.json", summary, comm=comm)
    if summary["steady"] and comm.rank == 0:
        # the pictures (velocity, p, I, and the front coloured by I with streamlines) by
        # `continuum inspect` in a separate process: VTK's renderer crashed inside this one
        # (next to PETSc/MPI), and pyvista is the optional [view] extra
        import subprocess
        import sys
        r = subprocess.run([sys.executable, "-m", "continuum", "inspect", str(out)], capture_output=True,
                           text=True, timeout=600)
        if r.returncode != 0:
            log(f"  (no pictures: continuum inspect failed: {r.stderr.strip().splitlines()[-1:]})")
    if failure:
        raise SolveError(f"front run did not finish: {failure}; state written to {out}", summary)
    return summary
