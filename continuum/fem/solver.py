"""Newton's method (PETSc SNES) for a mixed nonlinear problem, with one options object.

`SolverOptions` is the single place where solver settings live; they are written to PETSc's
options database under their own prefix (``continuum_`` by default) and nothing else sets
them. The default is Newton with a backtracking line search (``newtonls`` + ``bt``), stopping
when ||F|| < atol or ||F|| < rtol ||F_0||, each step solved by LU (MUMPS). An iterative
alternative (``linear="iterative"``: GMRES with a Schur-complement field split, algebraic
multigrid on the velocity block) is available for large meshes, see docs/numerics.md.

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
    ksp_rtol: float = 1e-10        # for linear = iterative
    prefix: str = "continuum_"
    extra: dict = field(default_factory=dict)  # further PETSc options, without the prefix

    def petsc_options(self) -> dict:
        o = {"snes_type": "newtonls", "snes_linesearch_type": self.line_search,
             "snes_rtol": self.rtol, "snes_atol": self.atol, "snes_stol": self.stol,
             "snes_max_it": self.max_it, "snes_max_funcs": 10 * self.max_it + 100}
        if self.linear == "mumps":
            o.update({"ksp_type": "preonly", "pc_type": "lu",
                      "pc_factor_mat_solver_type": "mumps",
                      # robust for the saddle point and for near-zero surface viscosity
                      "mat_mumps_icntl_14": 80, "mat_mumps_icntl_24": 1})
        elif self.linear == "iterative":
            o.update({"ksp_type": "fgmres", "ksp_rtol": self.ksp_rtol, "ksp_max_it": 500,
                      "ksp_gmres_restart": 100,
                      "pc_type": "fieldsplit", "pc_fieldsplit_type": "schur",
                      "pc_fieldsplit_schur_fact_type": "upper",
                      "pc_fieldsplit_schur_precondition": "a11",
                      "fieldsplit_u_ksp_type": "preonly", "fieldsplit_u_pc_type": "hypre",
                      "fieldsplit_u_pc_hypre_type": "boomeramg",
                      "fieldsplit_p_ksp_type": "preonly", "fieldsplit_p_pc_type": "hypre",
                      "fieldsplit_p_pc_hypre_type": "boomeramg"})
        else:
            raise ValueError(f"linear = {self.linear!r}: mumps or iterative")
        clash = set(self.extra) & {"snes_rtol", "snes_atol", "snes_stol", "snes_max_it",
                                   "snes_linesearch_type"}
        if clash:  # a setting lives in one place
            raise ValueError(f"{sorted(clash)} are SolverOptions fields; set them there")
        o.update(self.extra)
        return o

    def to_dict(self) -> dict:
        return asdict(self)


def reason_name(cls, reason: int) -> str:
    for k, v in vars(cls).items():
        if not k.startswith("_") and v == reason:
            return k
    return str(reason)


class NewtonSolver:
    """SNES on F(U) = 0 with Jacobian J, Dirichlet conditions ``bcs``; U a (mixed) Function.

    ``F_form`` and ``J_form`` are compiled forms. ``splits`` (name → local dof indices) are
    given to a field-split preconditioner if the options ask for one.
    """

    def __init__(self, F_form, J_form, U, bcs, options: SolverOptions | None = None,
                 splits: dict | None = None, P_form=None):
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
        opts = PETSc.Options()
        for k, v in self.options.petsc_options().items():
            opts[self.options.prefix + k] = v
        self.snes.setFunction(self._F, self.b)
        self.snes.setJacobian(self._J, self.A, self.P)
        self.snes.setFromOptions()
        ksp = self.snes.getKSP()
        if self.options.linear == "iterative" and splits:
            pc = ksp.getPC()
            pc.setType("fieldsplit")
            ises = []
            for name, dofs in splits.items():
                imap = U.function_space.dofmap.index_map
                bs = U.function_space.dofmap.index_map_bs
                owned = dofs[dofs < imap.size_local * bs]
                glob = np.sort(np.asarray(owned + imap.local_range[0] * bs, dtype=PETSc.IntType))
                ises.append((name, PETSc.IS().createGeneral(glob, comm=comm)))
            pc.setFieldSplitIS(*ises)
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
        self.times["jacobian"] += time.perf_counter() - t0
        self.n_jacobian += 1

    # -------------------------------------------------------------- solve
    def solve(self, raise_on_failure: bool = True) -> dict:
        """Solve from the current U; returns the report (raises SolveError on failure)."""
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
        report = {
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
        if not converged and raise_on_failure:
            res = ", ".join(f"{r:.3e}" for r in residuals)
            raise SolveError(f"Newton did not converge ({report['reason']}) after "
                             f"{report['iterations']} iterations; residuals: [{res}]", report)
        return report

    def destroy(self):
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
