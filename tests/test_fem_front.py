"""Components of the moving-layer front (the march itself does not reach a steady state yet,
docs/front.md): exact column fluxes, point location, the implicit surface update, mass
conservation, and MPI equality. Coarse meshes: a few seconds each."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("dolfinx")
from continuum.fem.front import TravellingFront  # noqa: E402
from continuum.fem.probes import Probe  # noqa: E402
from continuum.front_case import FrontCase  # noqa: E402
from continuum.errors import SolveError  # noqa: E402

pytestmark = pytest.mark.fem
COARSE = dict(froude=2.0, dx_front=1.0, dx_max=4.0)
ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
       "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1"}


@pytest.fixture(scope="module")
def front4():
    f = TravellingFront(FrontCase(nz=4, **COARSE))
    f.initial_state("bagnold")
    return f


def flux_error(f):
    """Column flux of the interpolated local Bagnold state against h(ū(h) - c), units c h∞."""
    q = f.column_flux()
    hm = 0.5 * (f.h[1:] + f.h[:-1])
    return np.max(np.abs(q - hm * (0.6 * f.bagnold_u(hm, hm) - f.c))) / f.c


def test_column_flux_converges_to_the_bagnold_flux(front4):
    """Simpson on the mid-lines is exact for Q2, so the error is the Q2 interpolation error of
    (h - z)^{3/2}: it must fall by about 2^2.5 per halving of the layer cells."""
    e4 = flux_error(front4)
    f8 = TravellingFront(FrontCase(nz=8, **COARSE))
    f8.initial_state("bagnold")
    e8 = flux_error(f8)
    assert e4 < 1e-3
    assert 4.0 < e4 / e8 < 8.0


def test_locator_agrees_with_geometric_probe(front4):
    f = front4
    u = f.velocity()
    for i in (3, f.nx // 2, f.nx - 3):
        hm = 0.5 * (f.h[i] + f.h[i + 1])
        s = np.linspace(0.05, 0.95, 7)
        pts = np.column_stack([np.full(7, f.xi_mid[i]), s * hm])
        a = Probe(f.msh, pts)(u)
        b = f.locator(u, np.full(7, i), s, pts)
        assert np.max(np.abs(a - b)) < 1e-13


def test_implicit_increment_solves_its_linear_balance(front4):
    f = front4
    rng = np.random.default_rng(0)
    q = rng.standard_normal(f.nx)
    dt = 0.3
    d = f.implicit_increment(q, dt)
    dxf = np.diff(f.xi)
    a, K = f.da_flux_derivatives(0.5 * (f.h[1:] + f.h[:-1]), np.diff(f.h) / dxf)
    F = q + a * (d[:-1] + d[1:]) / 2 - K * (d[1:] - d[:-1]) / dxf
    res = d[1:-1] / dt + (F[1:] - F[:-1]) / (0.5 * (f.xi[2:] - f.xi[:-2]))
    assert d[0] == d[-1] == 0.0
    assert np.max(np.abs(res)) < 1e-12 * np.max(np.abs(q)) / dt * 10


def test_mass_is_conserved_to_round_off():
    f = TravellingFront(FrontCase(nz=4, **COARSE))
    f.initial_state()
    hist = f.march(0.2, 0.05, 0.05)
    assert hist["steps"] == 4
    assert max(abs(m) for m in hist["mass_error"]) < 1e-12
    # and the surface moved: this is not a trivial check
    assert np.max(np.abs(f.h - f.initial_height())) > 1e-4


SCRIPT = """
import json, numpy as np
from mpi4py import MPI
from continuum.fem.front import TravellingFront
from continuum.front_case import FrontCase
f = TravellingFront(FrontCase(nz=4, froude=2.0, dx_front=1.0, dx_max=4.0))
f.initial_state()
f.march(0.1, 0.05, 0.05)
q = f.column_flux()  # collective: every rank calls it
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({"h": f.h.tolist(), "q": q.tolist()}))
"""


def test_two_ranks_equal_serial():
    runs = []
    for cmd in ([sys.executable, "-c", SCRIPT], ["mpirun", "-n", "2", sys.executable, "-c", SCRIPT]):
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=ENV)
        assert p.returncode == 0, p.stderr[-2000:]
        runs.append(json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("{")][-1]))
    for k in ("h", "q"):
        a, b = np.array(runs[0][k]), np.array(runs[1][k])
        assert np.max(np.abs(a - b)) < 1e-8 * np.max(np.abs(a))


def test_unfinished_run_is_reported_as_not_steady(tmp_path):
    """A march that stops at t_end before the criteria are met is written with steady: false."""
    from continuum.fem.front import run_front
    from continuum.io.results import read_summary

    case = FrontCase(nz=4, t_end=0.1, dt=0.05, dt_max=0.05, **COARSE)
    s = run_front(case, tmp_path / "r", progress=False)
    assert s["steady"] is False and s["failure"] is None
    disk = read_summary(tmp_path / "r" / "summary.json")
    for key in ("c", "h_inf", "froude", "steady", "kinematic_residual", "mass_error", "dofs", "wall_time_s"):
        assert key in disk
    assert disk["steady"] is False and abs(disk["mass_error"]) < 1e-12
    assert disk["c"] == pytest.approx(case.c, rel=1e-14)
    prof = (tmp_path / "r" / "front_profile.csv").read_text().splitlines()[0].split(",")
    assert prof[:3] == ["xi", "h", "alpha"]


# ---------------------------------------------------------------- a steady travelling front
STEADY = dict(froude=0.3, h_film_over_d=2.0, film_bed="lab", dx_front=0.5, dx_max=4.0, nz=4,
              eps_gamma=1e-3, delta_p=1e-3, dt=0.1, dt_max=4.0, t_end=3000.0,
              steady_criterion="stationary", flux_tol=3e-4)


@pytest.fixture(scope="module")
def steady_front(tmp_path_factory):
    from continuum.fem.front import run_front

    out = tmp_path_factory.mktemp("front") / "fr03"
    return run_front(FrontCase(**STEADY), out, progress=False), out


def test_coarse_front_reaches_its_travelling_state(steady_front):
    """Fr = 0.3 over a subcritical film (2 d = 0.31 h∞): steady in about 1000 h∞/sqrt(g h∞)."""
    s, out = steady_front
    assert s["steady"] and s["failure"] is None and s["steady_criterion"] == "stationary"
    assert s["surface_speed"] < 1e-3 and s["flux_nonuniformity"] < 3e-4
    # the pointwise |u.n|/c has a floor at this resolution (4.0e-3 measured; 1.0e-3 with
    # dx = 0.25, nz = 6, where the criterion is met: validation/front_film_fr03.py)
    assert s["kinematic_residual"] < 5e-3
    assert abs(s["mass_error"]) < 1e-12
    # far upstream: the Bagnold flow of depth h∞
    assert abs(s["upstream_alpha"] - 1.25) < 0.01 and abs(s["upstream_h"] - 1.0) < 0.01
    # the front moves at the flux-balance speed c: it does not drift in the frame moving at c,
    # and the column flux is the one the balance gives, h∞(ū∞ - c)
    assert abs(s["front_drift_over_c"]) < 1e-3 and s["flux_error"] < 1e-3
    import importlib.util
    pictures = ("front_I_streamlines.png", "I.png") if importlib.util.find_spec("pyvista") else ()
    for name in pictures + ("front_comparison.png", "front_alpha.png", "front_profiles.png", "fields.pvd",
                 "front_profile.csv", "profiles.csv", "history.csv"):
        assert (out / name).exists(), name


def test_coarse_front_alpha_and_comparison(steady_front):
    """Inside the front α falls below 5/4 and the depth-resolved front is steeper than both
    depth-averaged waves over the same film. Reference: the resolved run (dx = 0.25, nz = 6,
    validation/front_film_fr03.py), α_min = 1.1909 at ξ - ξ(1/2) = 1.38 h∞, and dx = 0.125,
    nz = 8 gives 1.1907: the coarse value (1.1892 measured) must be within the coarse
    discretisation gap, 3e-3, and its place within one coarse cell (0.5 h∞)."""
    s, _ = steady_front
    assert s["alpha_min"] == pytest.approx(1.1909, abs=3e-3)
    assert s["xi_alpha_min"] == pytest.approx(1.38, abs=0.5)
    cmp_ = s["comparison"]
    for a in ("1", "1.25"):
        m = cmp_[f"film_alpha_{a}"]
        assert m["front_length_sim"] < m["front_length_theory"]
        assert 0.0 < m["rms"] < 0.1
    assert cmp_["film_alpha_1"]["front_length_theory"] < cmp_["film_alpha_1.25"]["front_length_theory"]
    # the exact depth-integrated momentum balance of the simulated front closes: the friction that
    # the Saint-Venant reading (local α) gives = the normal-stress term + the bed shear stress over
    # the hydrostatic bed pressure (4.2e-4 RMS measured, against terms of 4e-3 and 1.4e-2)
    ex = cmp_["rheometry"]["exact_balance"]
    assert ex["rms_rheometry_local_alpha_minus_normal_stress_term_minus_tau_b"] < 2e-3
    assert ex["rms_normal_stress_term"] > 2e-3
    gap = cmp_["rheometry"]["basal"]["rms_rheometry_local_alpha_minus_mu_bed"]
    assert ex["rms_rheometry_local_alpha_minus_normal_stress_term_minus_tau_b"] < 0.1 * gap


def test_resume_continues_to_the_same_result(tmp_path):
    """An interrupted run continued from its checkpoint ends where an uninterrupted one does."""
    from continuum.fem.front import run_front
    from continuum.io.results import read_summary
    import csv

    base = dict(STEADY, t_end=4.0)
    run_front(FrontCase(**dict(base, t_end=2.0)), tmp_path / "a", progress=False, checkpoint_every=4)
    meta = json.loads((tmp_path / "a" / "checkpoint.json").read_text())
    assert 0.0 < meta["t"] < 2.0 and len(meta["history"]["t"]) % 4 == 0
    s_res = run_front(FrontCase(**base), tmp_path / "a", progress=False, resume=tmp_path / "a")
    s_ref = run_front(FrontCase(**base), tmp_path / "b", progress=False)
    assert s_res["steps"] == s_ref["steps"] and s_res["t_reached"] == pytest.approx(s_ref["t_reached"], rel=1e-14)

    def h(d):
        return np.array([float(r["h"]) for r in csv.DictReader(open(d / "front_profile.csv"))])
    assert np.max(np.abs(h(tmp_path / "a") - h(tmp_path / "b"))) < 1e-12 * read_summary(tmp_path / "b" / "summary.json")["h_inf"]
    assert abs(s_res["mass_error"]) < 1e-12
    # a checkpoint of another case is refused
    with pytest.raises(SolveError, match="another case"):
        run_front(FrontCase(**dict(base, nz=5)), tmp_path / "c", progress=False, resume=tmp_path / "a")


STEADY_SCRIPT = """
import json, sys
from mpi4py import MPI
from continuum.fem.front import run_front
from continuum.front_case import FrontCase
s = run_front(FrontCase(**json.loads(sys.argv[1])), sys.argv[2], progress=False)
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({k: s[k] for k in ("steady", "steps", "alpha_min", "kinematic_residual", "mass_error")}))
"""


def test_steady_front_on_two_ranks_equals_serial(steady_front, tmp_path):
    s1, _ = steady_front
    p = subprocess.run(["mpirun", "-n", "2", sys.executable, "-c", STEADY_SCRIPT, json.dumps(STEADY),
                        str(tmp_path / "np2")], capture_output=True, text=True, timeout=300, env=ENV)
    assert p.returncode == 0, p.stderr[-2000:]
    s2 = json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("{")][-1])
    assert s2["steady"] and s2["steps"] == s1["steps"]
    assert s2["alpha_min"] == pytest.approx(s1["alpha_min"], abs=1e-10)
    assert s2["kinematic_residual"] == pytest.approx(s1["kinematic_residual"], rel=1e-8)
    assert abs(s2["mass_error"]) < 1e-12
    assert (tmp_path / "np2" / "checkpoint.1.npz").exists()   # one checkpoint file per rank


def test_discontinuous_pressure_conserves_mass_cell_by_cell():
    """Q2-P1disc: ∫_K div u = 0 on every cell (constants are in the pressure space);
    Q2-Q1 (Taylor-Hood) conserves mass only weakly, cell integrals of div u are not zero."""
    import ufl
    from continuum.fem import compat
    out = {}
    for pressure in ("discontinuous", "continuous"):
        f = TravellingFront(FrontCase(**dict(STEADY, pressure=pressure)))
        f.initial_state()
        f.march(1.0, 0.1, 0.5)
        f.solver.solve(raise_on_failure=True)   # a solve on the current geometry (the march moved it)
        v = ufl.TestFunction(compat.discontinuous_space(f.msh, 0))
        from dolfinx.fem.petsc import assemble_vector    # same call in DOLFINx 0.5 and 0.9
        b = assemble_vector(compat.form(ufl.div(f.velocity()) * v * ufl.dx(metadata={"quadrature_degree": 6})))
        out[pressure] = np.max(np.abs(b.array)) / f.c
    assert out["discontinuous"] < 1e-10
    assert out["continuous"] > 1e3 * out["discontinuous"]


RESUME_SCRIPT = """
import json, sys
from mpi4py import MPI
from continuum.fem.front import run_front
from continuum.front_case import FrontCase
case, out, t_end, resume = json.loads(sys.argv[1]), sys.argv[2], float(sys.argv[3]), sys.argv[4]
s = run_front(FrontCase(**dict(case, t_end=t_end)), out, MPI.COMM_WORLD, progress=False,
              checkpoint_every=4, resume=resume or None)
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({"steps": s["steps"], "t": s["t_reached"]}))
"""


def test_resume_on_two_ranks_from_a_two_rank_checkpoint(tmp_path):
    """The checkpoint is keyed independently of the partition, which differs between runs on
    two ranks: the first half on two ranks, the rest resumed on two ranks (another partition),
    against a serial run without interruption."""
    import csv
    import shutil
    mpirun = shutil.which("mpirun") or shutil.which("mpiexec")
    assert mpirun is not None, "mpirun is missing: scripts/setup installs openmpi-bin"
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1"}

    def run(prefix, out, t_end, resume=""):
        p = subprocess.run([*prefix, sys.executable, "-c", RESUME_SCRIPT, json.dumps(STEADY), str(out),
                            str(t_end), str(resume)], env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
        return json.loads(p.stdout.strip().splitlines()[-1])
    run([mpirun, "-n", "2"], tmp_path / "a", 2.0)
    r = run([mpirun, "-n", "2"], tmp_path / "a", 4.0, tmp_path / "a")
    s = run([], tmp_path / "b", 4.0)
    assert r["steps"] == s["steps"] and r["t"] == pytest.approx(s["t"], rel=1e-12)

    def h(d):
        return np.array([float(x["h"]) for x in csv.DictReader(open(d / "front_profile.csv"))])
    ha, hb = h(tmp_path / "a"), h(tmp_path / "b")
    assert np.max(np.abs(ha - hb)) < 1e-9 * np.max(hb)
