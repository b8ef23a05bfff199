"""The two-phase front's linear solves: MUMPS's LU against the iterative block solvers, on one
Jacobian of a stored run (the issue's "what would make it ten times faster").

A copy of RUN_DIR (a two-phase run's `--out` with a checkpoint, e.g. `validation/checkpoints/
fr2_reach` or a Fr 2 case-file run) is resumed serially for `--steps` steps; the Jacobian and
the residual of the last step's last Newton iterate are written to a PETSc binary file. They are
then solved, `--repeat` times each, by
- `lu`:   MUMPS's LU (the production setting's factorisation; its triangular solve is what GMRES
          applies between refactorisations, `SolverOptions.lag`);
- `ulu`:  FGMRES on the upper block-triangular Schur factorisation, velocity block by MUMPS,
          Schur complement by PETSc's selfp (A10 diag(A00)^-1 A01) with one BoomerAMG V-cycle;
- `uamg`: the same with one BoomerAMG V-cycle (one level of aggressive coarsening) on the
          velocity block, `SolverOptions(linear="iterative")`'s choice;
the block solvers to a relative residual of 1e-3, the lagged GMRES's tolerance
(`SolverOptions.lag_ksp_rtol`). It prints, as medians: the set-up (for `lu` the analysis and
numeric factorisation), the first solve, the iterations and the true relative residual, and the
ratio of each block solver's solve to the LU's triangular solve.

A Newton iteration of the production setting costs one triangular solve per GMRES iteration
(~4) plus a fifth of a factorisation; a block solver must beat that to be a lever.

Run:  python bench/bench_linear_block.py RUN_DIR [--steps 3] [--repeat 3] [--solvers lu,ulu,uamg]
(serial; the factorisation's time on 2 ranks is `bench/bench_ranks.py`'s).
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

DUMP = r'''
import sys
import numpy as np
from petsc4py import PETSc
import continuum.fem.twophase as T
from continuum.fem import twophase_run as R
out, steps = sys.argv[1], int(sys.argv[2])
orig, count = T.TwoPhaseFront.step, [0]
def step(self, dt, dt_prev=None, scheme="bdf2"):
    rep = orig(self, dt, dt_prev, scheme)
    count[0] += 1
    if count[0] == steps:   # the Jacobian at the step's last Newton iterate
        v = PETSc.Viewer().createBinary(out + "/jac.bin", "w")
        self.solver.A.view(v)
        self.solver.b.view(v)
        v.destroy()
        np.savez(out + "/jac_is.npz", u=np.asarray(self.W.sub(0).collapse()[1]),
                 p=np.asarray(self.W.sub(1).collapse()[1]))
    return rep
T.TwoPhaseFront.step = step
sys.exit(R.cli(sys.argv[3:]))
'''


def dump(run_dir: Path, steps: int, work: Path) -> Path:
    """Resume a copy of run_dir for `steps` steps; returns the directory holding jac.bin."""
    import json
    ck = json.loads((run_dir / "checkpoint.json").read_text())
    t0, dt = float(ck["front"]["t"]), float(ck["loop"]["dt_prev"])
    run = work / "run"
    shutil.copytree(run_dir, run)
    script = work / "dump.py"
    script.write_text(DUMP)
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg", PYTHONPATH=str(ROOT))
    subprocess.run([sys.executable, str(script), str(work), str(steps), "--resume", str(run),
                    "--t-end", f"{t0 + (steps + 0.5) * dt:.6f}", "--no-pictures"],
                   check=True, env=env, stdout=subprocess.DEVNULL)
    if not (work / "jac.bin").is_file():
        raise SystemExit(f"error: no Jacobian written after {steps} steps of {run_dir}")
    return work


def time_solver(work: Path, name: str, repeat: int) -> dict:
    from petsc4py import PETSc
    v = PETSc.Viewer().createBinary(str(work / "jac.bin"), "r")
    A = PETSc.Mat().load(v)
    b = PETSc.Vec().load(v)
    v.destroy()
    d = np.load(work / "jac_is.npz")
    isu = PETSc.IS().createGeneral(np.sort(d["u"]).astype(PETSc.IntType))
    isp = PETSc.IS().createGeneral(np.sort(d["p"]).astype(PETSc.IntType))
    lu = {"pc_type": "lu", "pc_factor_mat_solver_type": "mumps",
          "mat_mumps_icntl_14": 80, "mat_mumps_icntl_24": 1}
    block = {"ksp_type": "fgmres", "ksp_rtol": 1e-3, "ksp_max_it": 1000, "ksp_gmres_restart": 200,
             "pc_type": "fieldsplit", "pc_fieldsplit_type": "schur",
             "pc_fieldsplit_schur_fact_type": "upper", "pc_fieldsplit_schur_precondition": "selfp",
             "fieldsplit_u_ksp_type": "preonly", "fieldsplit_p_ksp_type": "preonly",
             "fieldsplit_p_pc_type": "hypre", "fieldsplit_p_pc_hypre_type": "boomeramg"}
    opts = {"lu": {"ksp_type": "preonly", **lu},
            "ulu": {**block, "fieldsplit_u_pc_type": "lu",
                    "fieldsplit_u_pc_factor_mat_solver_type": "mumps"},
            "uamg": {**block, "fieldsplit_u_pc_type": "hypre",
                     "fieldsplit_u_pc_hypre_type": "boomeramg",
                     "fieldsplit_u_pc_hypre_boomeramg_agg_nl": 1}}[name]
    rows = []
    for _ in range(repeat):
        o = PETSc.Options()
        for k in list(o.getAll()):
            o.delValue(k)
        for k, val in opts.items():
            o[k] = val
        ksp = PETSc.KSP().create()
        ksp.setOperators(A)
        if name != "lu":
            ksp.getPC().setType("fieldsplit")
            ksp.getPC().setFieldSplitIS(("u", isu), ("p", isp))
        ksp.setFromOptions()
        x = b.duplicate()
        t0 = time.perf_counter()
        ksp.setUp()
        t1 = time.perf_counter()
        ksp.solve(b, x)
        t2 = time.perf_counter()
        r = b.duplicate()
        A.mult(x, r)
        r.axpy(-1.0, b)
        rows.append({"setup": t1 - t0, "solve": t2 - t1, "its": ksp.getIterationNumber(),
                     "relres": r.norm() / b.norm(), "reason": ksp.getConvergedReason()})
        ksp.destroy()
    med = {k: statistics.median(row[k] for row in rows) for k in ("setup", "solve", "its", "relres")}
    med["converged"] = all(row["reason"] > 0 for row in rows)
    med["n"], med["nnz"] = A.getSize()[0], int(A.getInfo()["nz_used"])
    return med


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--solvers", default="lu,ulu,uamg")
    a = ap.parse_args(argv)
    if not (a.run_dir / "checkpoint.json").is_file():
        raise SystemExit(f"error: run_dir = {a.run_dir}: no checkpoint.json (a two-phase run's --out)")
    names = a.solvers.split(",")
    bad = set(names) - {"lu", "ulu", "uamg"}
    if bad:
        raise SystemExit(f"error: --solvers: {sorted(bad)}; valid: lu, ulu, uamg")
    with tempfile.TemporaryDirectory() as tmp:
        work = dump(a.run_dir, a.steps, Path(tmp))
        res = {n: time_solver(work, n, a.repeat) for n in names}
    first = next(iter(res.values()))
    print(f"Jacobian of {a.run_dir} after {a.steps} steps: {first['n']} DOFs, {first['nnz']} entries; "
          f"medians of {a.repeat}")
    ref = res.get("lu")
    for n, r in res.items():
        ratio = f"  solve / LU's triangular solve {r['solve'] / ref['solve']:7.1f}" if ref and n != "lu" else ""
        print(f"{n:5s} setup {r['setup']:7.3f} s  solve {r['solve']:7.3f} s  its {r['its']:5.0f}  "
              f"relres {r['relres']:.1e}  converged {r['converged']}{ratio}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
