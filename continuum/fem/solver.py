"""Newton's method (PETSc SNES) for a mixed nonlinear problem, with one options object.

`SolverOptions` is the single place where solver settings live; they are written to PETSc's
options database under their own prefix (``continuum_`` by default) and nothing else sets
them. The default is Newton with a backtracking line search (``newtonls`` + ``bt``), stopping
when ||F|| < atol or ||F|| < rtol ||F_0||, each step solved by LU (MUMPS). An iterative
alternative (``linear="iterative"``: FGMRES with an upper Schur-complement field split, one
BoomerAMG V-cycle on the velocity block of the Jacobian and the PCD approximation of the Schur
complement, `SchurApproximation`) converges in ~35 iterations per Newton step independently
of the mesh at θ = 25–27°, but is slower than MUMPS up to 232k DOFs and fails for θ ≥ 30°, near
the lower θ limit and in the start from rest (docs/numerics.md has the numbers).

``lag = k > 1`` keeps the MUMPS LU for k Newton iterations within a solve and solves with GMRES
on it in between (an inexact Newton; a failed solve is repeated with exact Newton). On the
two-phase front it is 1.39× faster per unit time (bench/bench_twophase.py, docs/front.md).

`NewtonSolver.solve` checks PETSc's converged reason: on failure it raises `SolveError` with
a report (reason, iterations, residual history) instead of returning a wrong state. Wall
times are split into residual assembly, Jacobian assembly and linear solves.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
from petsc4py import PETSc

from continuum.errors import SolveError
from continuum.fem import compat


@dataclass(frozen=True)
class SolverOptions:
    """Newton and linear-solver settings (nondimensional residual tolerances)."""

    rtol: float = 1e-10
    atol: float = 1e-11
    stol: float = 0.0
    max_it: int = 50
    line_search: str = "bt"        # bt, basic (full steps), l2, cp
    linear: str = "mumps"          # mumps (LU) or iterative
    ksp_rtol: float = 1e-4         # for linear = iterative (inexact Newton, docs/numerics.md)
    # mumps only: refactorise every `lag` Newton iterations within a solve and, in between,
    # solve with GMRES preconditioned by the last LU to a relative `lag_ksp_rtol` (an inexact
    # Newton; 1 = exact Newton, a new LU every iteration). A solve that fails so is repeated
    # from its initial guess with exact Newton before it is reported as failed.
    lag: int = 1
    lag_ksp_rtol: float = 1e-3
    schur: str = "pcd"             # iterative: Schur preconditioner, "pcd" or "mass"
    velocity_pc: str = "boomeramg"  # iterative: velocity block, "boomeramg" or "lu" (MUMPS)
    prefix: str = "continuum_"
    extra: dict = field(default_factory=dict)  # further PETSc options, without the prefix

    def petsc_options(self) -> dict:
        o = {"snes_type": "newtonls", "snes_linesearch_type": self.line_search,
             "snes_rtol": self.rtol, "snes_atol": self.atol, "snes_stol": self.stol,
             "snes_max_it": self.max_it, "snes_max_funcs": 10 * self.max_it + 100}
        if self.lag < 1:
            raise ValueError(f"lag = {self.lag}: valid range is >= 1 (1 = a new LU every Newton "
                             f"iteration)")
        if self.lag > 1 and self.linear != "mumps":
            raise ValueError(f"lag = {self.lag}: valid range is 1 with linear = {self.linear!r} "
                             f"(a lagged preconditioner is for the MUMPS LU)")
        if self.linear == "mumps":
            o.update({"ksp_type": "preonly", "pc_type": "lu",
                      "pc_factor_mat_solver_type": "mumps",
                      # robust for the saddle point and for near-zero surface viscosity
                      "mat_mumps_icntl_14": 80, "mat_mumps_icntl_24": 1})
            if self.lag > 1:
                # within one solve only (not persisting across solves), so that a solve
                # depends on its initial guess alone and a resumed march is bitwise the same
                o.update({"ksp_type": "gmres", "ksp_rtol": self.lag_ksp_rtol, "ksp_max_it": 60,
                          "ksp_gmres_restart": 60, "snes_lag_preconditioner": self.lag,
                          "snes_lag_preconditioner_persists": False})
        elif self.linear == "iterative":
            if self.schur not in ("pcd", "mass"):
                raise ValueError(f"schur = {self.schur!r}: pcd or mass")
            # FGMRES, upper block-triangular Schur factorisation: velocity block of the
            # Jacobian by one V-cycle (or LU), the Schur complement by the operator of
            # `SchurApproximation` applied as the preconditioner (pc_type mat)
            o.update({"ksp_type": "fgmres", "ksp_rtol": self.ksp_rtol, "ksp_max_it": 1000,
                      "ksp_gmres_restart": 200,
                      "pc_type": "fieldsplit", "pc_fieldsplit_type": "schur",
                      "pc_fieldsplit_schur_fact_type": "upper",
                      "fieldsplit_u_ksp_type": "preonly",
                      "fieldsplit_p_ksp_type": "preonly", "fieldsplit_p_pc_type": "mat"})
            if self.velocity_pc == "boomeramg":
                # one V-cycle with one level of aggressive coarsening (docs/numerics.md; two
                # V-cycles per application halve the FGMRES iterations at the same cost, but
                # the V-cycle iteration diverges on the coarse 32x8 mesh: not used)
                o.update({"fieldsplit_u_pc_type": "hypre",
                          "fieldsplit_u_pc_hypre_type": "boomeramg",
                          "fieldsplit_u_pc_hypre_boomeramg_agg_nl": 1})
            elif self.velocity_pc == "lu":
                o.update({"fieldsplit_u_pc_type": "lu",
                          "fieldsplit_u_pc_factor_mat_solver_type": "mumps"})
            else:
                raise ValueError(f"velocity_pc = {self.velocity_pc!r}: boomeramg or lu")
            for blk in ("schur_mass_", "schur_laplace_", "schur_pmass_"):
                o.update({blk + "ksp_type": "preonly", blk + "pc_type": "hypre",
                          blk + "pc_hypre_type": "boomeramg"})
        else:
            raise ValueError(f"linear = {self.linear!r}: mumps or iterative")
        clash = set(self.extra) & {"snes_rtol", "snes_atol", "snes_stol", "snes_max_it",
                                   "snes_linesearch_type", "snes_lag_preconditioner"}
        if clash:  # a setting lives in one place
            raise ValueError(f"{sorted(clash)} are SolverOptions fields; set them there")
        o.update(self.extra)
        return o

    def to_dict(self) -> dict:
        return asdict(self)


class SchurApproximation:
    r"""The inverse Schur complement of the pressure, applied as a matrix (``pc_type mat``).

    For the saddle point [[A, Bᵀ + C], [B, 0]] (B = -div, A the velocity block of the
    Newton Jacobian, C its dη/dp part) the Schur complement S = -B A⁻¹ (Bᵀ + C) is
    approximated by its viscous and convective parts, on the pressure space alone:

        "mass":  S⁻¹ ≈ -M_{1/η}⁻¹,
        "pcd":   S⁻¹ ≈ -(M_{1/η}⁻¹ + M⁻¹ N L⁻¹)                                   (PCD)

    with M_{1/η} the 1/η-weighted pressure mass matrix, M the mass matrix, N = ∫ (u·∇p) q the
    pressure convection (inertia) and L = ∫ ∇p·∇q with p = 0 where the velocity's normal
    component is free under a traction-free boundary (``laplace_bcs``). Per Fourier mode
    e^{ikx} of a layer flowing at u with viscosity η, S⁻¹ = -(η + i u/k): the first term is
    the viscous part, the second the inertial one (which dominates under the free surface,
    where η → 0 and u is largest). Each inverse is one V-cycle (BoomerAMG) by default, options
    under ``<prefix>schur_mass_``, ``<prefix>schur_pmass_``, ``<prefix>schur_laplace_``.

    ``forms``: compiled bilinear forms on ``Vp`` (the collapsed pressure space): "mass_eta"
    and "convection" (state dependent, re-assembled by `update`), "mass" and "laplace"
    (assembled once). ``p_dofs``: the mixed-space local index of each ``Vp`` dof.
    """

    def __init__(self, W, Vp, p_dofs, forms: dict, laplace_bcs, kind: str = "pcd",
                 prefix: str = "continuum_"):
        self.kind, self.forms, self.laplace_bcs = kind, forms, laplace_bcs
        comm = W.mesh.comm
        n = Vp.dofmap.index_map.size_local
        imw = W.dofmap.index_map
        wdofs = np.asarray(p_dofs)[:n]
        if np.any(wdofs >= imw.size_local):  # the two spaces must own the same dofs
            raise ValueError("collapsed pressure space: ownership differs from the mixed space")
        glob = wdofs + imw.local_range[0]
        # position of each owned Vp dof in the split's vector (sorted global mixed indices)
        self.pos = np.empty(n, dtype=np.int64)
        self.pos[np.argsort(glob)] = np.arange(n)
        names = ("mass_eta", "mass", "laplace", "convection") if kind == "pcd" else ("mass_eta",)
        self.mats = {k: compat.create_matrix(forms[k]) for k in names}
        for k in names:
            if k in ("mass", "laplace"):
                self._assemble(k)
        self.ksps = {}
        for k, blk in (("mass_eta", "schur_mass_"), ("mass", "schur_pmass_"),
                       ("laplace", "schur_laplace_")):
            if k in self.mats:
                ksp = PETSc.KSP().create(comm)
                ksp.setOptionsPrefix(prefix + blk)
                ksp.setOperators(self.mats[k])
                self.ksps[k] = ksp  # options read in `set_from_options`
        self.r, self.y = self.mats["mass_eta"].createVecs()
        self.t1, self.t2, self.t3 = (self.r.duplicate() for _ in range(3))
        N = comm.allreduce(n)
        self.S = PETSc.Mat().createPython(((n, N), (n, N)), context=_ShellMult(self.apply),
                                          comm=comm)
        self.S.setUp()
        self._out = np.empty(n)

    def set_from_options(self):
        """Read the inner solvers' options (once they are in PETSc's database)."""
        for ksp in self.ksps.values():
            ksp.setFromOptions()

    def _assemble(self, k):
        A = self.mats[k]
        A.zeroEntries()
        compat.assemble_matrix(A, self.forms[k], self.laplace_bcs if k == "laplace" else [])
        A.assemble()

    def update(self):
        """Re-assemble the state-dependent matrices (after the state U changed)."""
        for k in ("mass_eta", "convection"):
            if k in self.mats:
                self._assemble(k)

    def apply(self, x, y):
        """y = Ŝ⁻¹ x (x, y in the split's ordering)."""
        self.r.setArray(x.getArray(readonly=True)[self.pos])
        self.ksps["mass_eta"].solve(self.r, self.y)
        if self.kind == "pcd":
            self.ksps["laplace"].solve(self.r, self.t1)
            self.mats["convection"].mult(self.t1, self.t2)
            self.ksps["mass"].solve(self.t2, self.t3)
            self.y.axpy(1.0, self.t3)
        self._out[self.pos] = self.y.getArray(readonly=True)
        y.setArray(-self._out)

    def destroy(self):
        for o in [*self.ksps.values(), *self.mats.values(), self.S]:
            o.destroy()


class _ShellMult:
    """petsc4py context of a shell matrix whose product is ``apply(x, y)`` (kept apart from
    the owner so that petsc4py's own ``destroy`` callback does not meet the owner's)."""

    def __init__(self, apply):
        self._apply = apply

    def mult(self, mat, x, y):
        self._apply(x, y)


def reason_name(cls, reason: int) -> str:
    for k, v in vars(cls).items():
        if not k.startswith("_") and v == reason:
            return k
    return str(reason)


class NewtonSolver:
    """SNES on F(U) = 0 with Jacobian J, Dirichlet conditions ``bcs``; U a (mixed) Function.

    ``F_form`` and ``J_form`` are compiled forms. ``splits`` (name → local dof indices) are
    given to a field-split preconditioner if the options ask for one, ``block_sizes`` (name →
    int) declares a split's dofs to come in groups (velocity components), ``schur`` (a
    `SchurApproximation`) gives the Schur-complement preconditioner; ``P_form`` an optional
    separate preconditioning matrix.
    """

    def __init__(self, F_form, J_form, U, bcs, options: SolverOptions | None = None,
                 splits: dict | None = None, P_form=None, block_sizes: dict | None = None,
                 schur: SchurApproximation | None = None):
        self.options = options or SolverOptions()
        self.F_form, self.J_form, self.U, self.bcs = F_form, J_form, U, bcs
        comm = U.function_space.mesh.comm
        self.comm = comm
        self.b = compat.create_vector(F_form)
        self.A = compat.create_matrix(J_form)
        # optional preconditioning matrix (e.g. the Jacobian plus a 1/η-weighted pressure mass
        # matrix in the empty pressure block, the Schur-complement preconditioner of "a11")
        self.P_form = P_form
        self.P = compat.create_matrix(P_form) if P_form is not None else None
        self.x = compat.petsc_vec(U).copy()
        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(self.options.prefix)
        self._write_options(self.options.petsc_options())
        opts = PETSc.Options()
        self.snes.setFunction(self._F, self.b)
        self.snes.setJacobian(self._J, self.A, self.P)
        self.snes.setFromOptions()
        ksp = self.snes.getKSP()
        if self.options.linear == "iterative" and splits:
            pc = ksp.getPC()
            pc.setType("fieldsplit")
            ises = []
            block_sizes = block_sizes or {}
            for name, dofs in splits.items():
                imap = U.function_space.dofmap.index_map
                bs = U.function_space.dofmap.index_map_bs
                owned = dofs[dofs < imap.size_local * bs]
                glob = np.sort(np.asarray(owned + imap.local_range[0] * bs, dtype=PETSc.IntType))
                iset = PETSc.IS().createGeneral(glob, comm=comm)
                nb = block_sizes.get(name, 1)
                if nb > 1:
                    # the split's dofs come in consecutive groups (e.g. (x, y) velocity pairs):
                    # checked, then declared, so that the sub-matrix has this block size
                    g = glob.reshape(-1, nb) if glob.size % nb == 0 else None
                    if g is None or np.any(g - g[:, :1] != np.arange(nb)):
                        raise ValueError(f"split {name!r}: dofs not in groups of {nb}")
                    iset.setBlockSize(nb)
                ises.append((name, iset))
            pc.setFieldSplitIS(*ises)
            pre = getattr(PETSc.PC, "FieldSplitSchurPreType", None) or PETSc.PC.SchurPreType
            if schur is not None:
                pc.setFieldSplitSchurPreType(pre.USER, schur.S)
                schur.set_from_options()
            else:  # no pressure-space operators given: PETSc's diag(A)-based approximation
                pc.setFieldSplitSchurPreType(pre.SELFP)
                opts[self.options.prefix + "fieldsplit_p_pc_type"] = "hypre"
        self.schur = schur
        ksp.setFromOptions()
        self.snes.setConvergenceHistory()
        self.times = {"residual": 0.0, "jacobian": 0.0}
        self.n_residual = self.n_jacobian = 0

    # -------------------------------------------------------------- callbacks
    def _F(self, snes, x, b):
        t0 = time.perf_counter()
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        x.copy(compat.petsc_vec(self.U))
        self.U.x.scatter_forward()
        with b.localForm() as bl:
            bl.set(0.0)
        compat.assemble_vector(b, self.F_form)
        compat.apply_lifting(b, [self.J_form], [self.bcs], [x], -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(b, self.bcs, x, -1.0)
        self.times["residual"] += time.perf_counter() - t0
        self.n_residual += 1

    def _J(self, snes, x, A, P):
        t0 = time.perf_counter()
        A.zeroEntries()
        compat.assemble_matrix(A, self.J_form, self.bcs)
        A.assemble()
        if self.P is not None:
            P.zeroEntries()
            compat.assemble_matrix(P, self.P_form, self.bcs)
            P.assemble()
        if self.schur is not None:
            self.schur.update()
        self.times["jacobian"] += time.perf_counter() - t0
        self.n_jacobian += 1

    # -------------------------------------------------------------- solve
    def solve(self, raise_on_failure: bool = True) -> dict:
        """Solve from the current U; returns the report (raises SolveError on failure).

        With a lagged LU (``options.lag > 1``) a failed solve is repeated once from the same
        initial guess with exact Newton; the report then has ``exact_retry`` True and the
        times and counts of both attempts."""
        lagged = self.options.lag > 1
        x0 = compat.petsc_vec(self.U).copy() if lagged else None   # the retry's initial guess
        report = self._solve_once()
        report["exact_retry"] = False
        if not report["converged"] and lagged:
            first = report
            x0.copy(compat.petsc_vec(self.U))
            self.U.x.scatter_forward()
            self._set_lag(1)
            try:
                report = self._solve_once()
            finally:
                self._set_lag(self.options.lag)
            report["exact_retry"] = True
            report["lagged_attempt"] = {k: first[k] for k in ("reason", "iterations", "residuals")}
            for k in ("time_total", "time_residual_assembly", "time_jacobian_assembly",
                      "time_linear_solve", "n_residual", "n_jacobian"):
                report[k] += first[k]
        if x0 is not None:
            x0.destroy()
        if not report["converged"] and raise_on_failure:
            res = ", ".join(f"{r:.3e}" for r in report["residuals"])
            raise SolveError(f"Newton did not converge ({report['reason']}) after "
                             f"{report['iterations']} iterations; residuals: [{res}]", report)
        return report

    def _write_options(self, values: dict):
        """Our options, alone under our prefix: the database is global, and keys left by an
        earlier solver with the same prefix (a lag, a GMRES tolerance) would otherwise be read
        by this one."""
        opts = PETSc.Options()
        pre = self.options.prefix
        for k in list(opts.getAll()):
            if k.startswith(pre) and k[len(pre):] not in values:
                opts.delValue(k)
        for k, v in values.items():
            opts[pre + k] = v

    def _set_lag(self, lag: int):
        # petsc4py 3.18 has no SNESSetLagPreconditioner: through the options database
        values = self.options.petsc_options()
        if "snes_lag_preconditioner" in values:
            values["snes_lag_preconditioner"] = lag
        self._write_options(values)
        self.snes.setFromOptions()

    def _solve_once(self) -> dict:
        self.times = {"residual": 0.0, "jacobian": 0.0}
        self.n_residual = self.n_jacobian = 0
        compat.petsc_vec(self.U).copy(self.x)
        self.snes.setConvergenceHistory(reset=True)
        t0 = time.perf_counter()
        try:
            self.snes.solve(None, self.x)
            error = None
        except PETSc.Error as e:  # e.g. a factorisation failure
            error = f"PETSc error {e.ierr}"
        total = time.perf_counter() - t0
        self.x.copy(compat.petsc_vec(self.U))
        self.U.x.scatter_forward()
        reason = self.snes.getConvergedReason()
        hist, lin_its = self.snes.getConvergenceHistory()
        residuals = [float(r) for r in hist]
        converged = error is None and reason > 0 and np.all(np.isfinite(residuals))
        assembly = self.times["residual"] + self.times["jacobian"]
        return {
            "converged": bool(converged),
            "reason": reason_name(PETSc.SNES.ConvergedReason, reason) if error is None
            else error,
            "iterations": int(self.snes.getIterationNumber()),
            "residuals": residuals,
            "linear_iterations": [int(i) for i in lin_its],
            "rtol": self.options.rtol, "atol": self.options.atol,
            "time_total": total,
            "time_residual_assembly": self.times["residual"],
            "time_jacobian_assembly": self.times["jacobian"],
            "time_linear_solve": max(total - assembly, 0.0),
            "n_residual": self.n_residual, "n_jacobian": self.n_jacobian,
        }

    def destroy(self):
        if self.schur is not None:
            self.schur.destroy()
        self.snes.destroy()
        self.A.destroy()
        self.b.destroy()
        self.x.destroy()


def solve_with_halving(attempt, dt: float, max_halvings: int):
    """Call ``attempt(dt)`` (one time step); on `SolveError` halve dt and retry, at most
    ``max_halvings`` times, then re-raise. Returns (result, dt used, number of retries)."""
    for retry in range(max_halvings + 1):
        try:
            return attempt(dt), dt, retry
        except SolveError:
            if retry == max_halvings:
                raise
            dt *= 0.5
