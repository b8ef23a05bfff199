"""The two-phase (level-set) front's solver, checked by independent routes: the flat layer
against the exact solution of the smoothed model (quadrature, `physics.twophase`), serial and
on 2 ranks; re-initialisation and volume correction against exact distances and volumes; the
contact-line treatment against the air film it exists to prevent (measured behaviour)."""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import trapezoid  # np.trapz is deprecated in NumPy 2 (Debian 13)

pytest.importorskip("dolfinx")
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings  # noqa: E402
from continuum.front_case import FrontCase  # noqa: E402

pytestmark = pytest.mark.fem
MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
       "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1",
       "PYTHONPATH": os.pathsep.join([REPO, os.environ.get("PYTHONPATH", "")])}

LAYER_SCRIPT = """
import json, sys
import numpy as np
from mpi4py import MPI
from scipy.integrate import trapezoid
from continuum.front_case import FrontCase
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
from continuum.fem.probes import Probe
from continuum.physics import bagnold
from continuum.physics.twophase import layer_velocity
nz, slip_zone, extra = int(sys.argv[1]), float(sys.argv[2]), json.loads(sys.argv[3])
case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
s = TwoPhaseSettings(length_down=4.0, dx_front=0.5, nz=nz, eta_air=1e-3, rho_ratio=1e-3,
                     slip_zone=slip_zone, bed_refine=1, **extra)
tp = TwoPhaseFront(case, s, layer=True)
tp.initial_layer()
rep = tp.march_to_steady(dt_max=2.0, max_steps=400)
z = np.linspace(0.0, 1.5, 61)
u = Probe(tp.msh, np.c_[np.full_like(z, 2.0), z])(tp.U.sub(0).collapse())
ue = layer_velocity(z, tp.theta, tp.rheo, tp.d_over_h, case.phi, s.ls_width / nz, s.rho_ratio,
                    s.eta_air, case.eps_gamma, case.delta_p)
ub = bagnold.velocity_profile(np.clip(z, 0, 1), 1.0, tp.theta, tp.d_over_h, tp.rheo, case.phi,
                              g=1.0 - s.rho_ratio)
g = z <= 1.0
st = tp.stress_columns()      # collective: the depth-integrated balance (case 3)
k = slice(2, -2)              # away from the layer's ends
hg, wt = st["h_grains"][k], st["weight"]
bal = {"tau_b": float(np.abs(st["tau_b"][k] / (wt * np.sin(tp.theta) * hg) - 1.0).max()),
       "p_bed": float(np.abs(st["p_bed"][k] / (wt * np.cos(tp.theta) * hg) - 1.0).max()),
       "S": float(np.abs(st["S"][k] / st["S_hydrostatic"][k] - 1.0).max()),
       "A": float(np.abs(st["A"][k]).max()), "h": float(np.abs(hg - 1.0).max())}
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({"converged": rep["converged"], "u": u[:, 0].tolist(), "w": u[:, 1].tolist(),
                      "err_smoothed": float(np.abs(u[:, 0] - ue).max() / ue.max()),
                      "flux_ratio": float(trapezoid(u[g, 0], z[g]) / trapezoid(ub[g], z[g])),
                      "balance": bal}))
"""

FRONT_SCRIPT = """
import json
import numpy as np
from mpi4py import MPI
from continuum.front_case import FrontCase
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
from continuum.fem.probes import Probe
case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
s = TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
                     rho_ratio=1e-3, eta_air=1e-3)       # the defaults: slip zone, correction
tp = TwoPhaseFront(case, s)
tp.initial_state()
dt, dt_prev, n = 0.005, None, 0
while tp.t < 0.5:
    n += 1
    dt = min(1.2 * dt, 0.05) if n > 1 else dt
    tp.step(dt, dt_prev, "bdf2" if n > 1 else "be")
    tp.accept(dt, n)
    dt_prev = dt
xs, zs = np.linspace(-4.0, 5.0, 37), np.linspace(0.0, 1.2, 13)
P = Probe(tp.msh, np.array([[x, z] for x in xs for z in zs]))
col = tp.columns()          # collective, like the probes and the volume
phi, u, vol = P(tp.phi), P(tp.U.sub(0).collapse()), tp.volume()
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({"phi": phi.tolist(), "u": u.tolist(), "h": col["h"].tolist(),
                      "volume": vol, "target": tp.V_target, "steps": n}))
"""


def _layer(tmp_path, prefix, nz=40, slip_zone=0.0, **extra):
    script = tmp_path / "layer.py"
    script.write_text(LAYER_SCRIPT)
    p = subprocess.run(prefix + [sys.executable, str(script), str(nz), str(slip_zone),
                                 json.dumps(extra)], env=ENV,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def serial_layer(tmp_path_factory):
    return _layer(tmp_path_factory.mktemp("layer"), [])


def test_flat_layer_matches_the_smoothed_exact_solution(serial_layer):
    a = serial_layer
    assert a["converged"]
    # the FEM solves the smoothed model: error 9.7e-4 at nz = 40 (3.0e-4 at nz = 80)
    assert a["err_smoothed"] < 1.2e-3
    # and the smoothed model is the Bagnold layer (weight in the light fluid) to 2e-4 in flux
    assert abs(a["flux_ratio"] - 1.0) < 1e-3
    _assert_flat_balance(a["balance"])


def _assert_flat_balance(b):
    # `stress_columns` on the steady flat layer: the bed carries the column's weight, τ_b =
    # (1 - r) sin θ h and p_b = (1 - r) cos θ h (measured 6e-6 to 1.5e-4 and 1.4e-7), the
    # normal stress is hydrostatic to the smoothed interface's spread (8.2e-5), and there is
    # no convective momentum (2.9e-6: the march's stopping tolerance)
    assert b["h"] < 1e-12
    assert b["tau_b"] < 5e-4 and b["p_bed"] < 1e-6 and b["S"] < 2e-4 and b["A"] < 1e-5


@pytest.mark.mpi
@pytest.mark.skipif(MPIRUN is None, reason="no mpirun")
def test_flat_layer_two_ranks_equal_serial(serial_layer, tmp_path):
    b = _layer(tmp_path, [MPIRUN, "-n", "2"])
    ua, ub = np.array(serial_layer["u"]), np.array(b["u"])
    assert b["converged"]
    assert np.max(np.abs(ua - ub)) <= 1e-8 * np.max(np.abs(ua))


def test_slip_zone_penalty_is_no_slip_away_from_the_interface(serial_layer, tmp_path):
    # the flat layer's bed is 1 h_inf from its interface, beyond any slip zone: the penalised
    # no-slip gives the Dirichlet layer's profile shifted by the slip tau_b / beta, with the
    # bed stress tau_b = (1 - r) sin(theta) (the weight of the column, exactly)
    b = _layer(tmp_path, [], nz=40, slip_zone=0.25)
    ua, ub = np.array(serial_layer["u"]), np.array(b["u"])
    assert b["converged"]
    s = TwoPhaseSettings()
    slip = (1.0 - 1e-3) * math.sin(FrontCase(froude=2.0).theta) / s.bed_penalty
    assert ub[0] == pytest.approx(slip, rel=1e-3)           # measured 4.5356e-5 vs 4.5354e-5
    # the rest is the pseudo-time march's stopping tolerance (1.4e-7 = 4e-8 of u, growing
    # from the bed to the top like an unfinished approach)
    assert np.max(np.abs(ub - ua - slip)) < 1e-7 * np.max(np.abs(ua)) + 1e-8
    assert np.max(np.abs(np.array(b["w"]) - np.array(serial_layer["w"]))) < 1e-8
    _assert_flat_balance(b["balance"])      # τ_b: the weak form's penalty traction


def test_slip_zone_coulomb_sliding_is_exact_on_a_flat_layer(serial_layer, tmp_path):
    # a zone longer than the layer's depth (l = 2.2: the bed at phi = 1 is all in it) makes the
    # whole layer slide on Coulomb friction mu_b p_+ with the regularised direction
    # s = (u + c)/sqrt((u + c)^2 + eps^2): with mu_b > tan(theta) the steady layer is the
    # no-slip one shifted by the creep u_s = eps s/sqrt(1 - s^2), s = tau_b/(mu_b p_+(p_b)),
    # tau_b = (1 - r) sin(theta), p_b = (1 - r) cos(theta) (the weight of the column)
    mu_b, eps, r, dp = 0.76, 0.05, 1e-3, 1e-3
    b = _layer(tmp_path, [], nz=40, slip_zone=2.2, phi_cap=3.5, slip_friction=mu_b, slip_eps=eps)
    assert b["converged"]
    th = FrontCase(froude=2.0).theta
    pb = (1.0 - r) * math.cos(th)
    s = (1.0 - r) * math.sin(th) / (mu_b * 0.5 * (pb + math.sqrt(pb * pb + dp * dp)))
    slide = eps * s / math.sqrt(1.0 - s * s)
    ua, ub = np.array(serial_layer["u"]), np.array(b["u"])
    # both to the discretisation error (the layer's own error is 9.7e-4 at nz = 40): measured
    # u_s 1.0e-4 above the exact creep and the shape 4.5e-5 of max u off the no-slip layer's at
    # nz = 40; -1.1e-5 and 1.1e-6 at nz = 80 (so it is the mesh, converging)
    assert ub[0] == pytest.approx(slide, rel=1e-3)
    assert np.max(np.abs(ub - ua - ub[0])) < 1e-4 * np.max(np.abs(ua))
    _assert_flat_balance(b["balance"])      # τ_b: the weak form's Coulomb traction μ_b p₊ s


def test_stress_columns_time_term_closes_an_accelerating_layer():
    # a flat layer slowed to half its speed (lab frame) and let go: nothing varies along ξ, so
    # the column balance is T = w h sin θ − τ_b, the time term `stress_columns(dt=...)` adds
    # for transient states and time means. With backward-Euler steps T is the solver's own
    # ρ ∂u/∂t, and the balance closes to τ_b's accuracy (1.3e-4 of the weight measured, as
    # the steady layer's 1.5e-4), while T is 8% of the weight: without it the residual is
    # all of that. (Under the runs' BDF2 the backward difference is off by 2.6-5e-4 of the
    # weight at dt = 0.01-0.05: measured, the run's O(dt).)
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_down=4.0, dx_front=0.5, nz=10, bed_refine=1,
                                              rho_ratio=1e-3), layer=True)
    tp.initial_layer()
    u = tp.U.sub(0).collapse()
    u.x.array[0::2] = 0.5 * (u.x.array[0::2] + tp.c) - tp.c
    tp.U.sub(0).interpolate(u)
    tp.U.x.scatter_forward()
    for g in (tp.U_n, tp.U_nm1):
        g.x.array[:] = tp.U.x.array
    dt = 0.02
    for _ in range(3):
        tp.k.set_step(dt, None, "be")
        tp.solver.solve()
        tp.U_nm1.x.array[:] = tp.U_n.x.array
        tp.U_n.x.array[:] = tp.U.x.array
    st = tp.stress_columns(dt=dt)
    k = slice(2, -2)                  # away from the layer's ends
    weight = st["weight"] * math.sin(tp.theta) * st["h_grains"]
    lhs = st["T"] + st["A"] + np.gradient(st["S"], tp.col_x)
    rhs = weight - st["tau_b"]
    assert np.all(st["T"][k] > 0.07 * weight[k])
    assert np.abs(lhs - rhs)[k].max() < 3e-4 * weight[k].max()
    assert "T" not in tp.stress_columns()


@pytest.fixture(scope="module")
def layer():
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_down=2.0, dx_front=0.5, nz=10, bed_refine=1),
                      layer=True)
    tp.initial_layer()
    return tp


def test_reinitialisation_gives_the_exact_distance_and_volume_correction_the_shift(layer):
    tp = layer
    tp.phi.interpolate(lambda x: 2.0 * (1.0 - x[1]) ** 3 + 0.5 * (1.0 - x[1]))   # same zero set
    tp.reinitialise()
    z = tp.L.tabulate_dof_coordinates()[:, 1]
    cap = tp.s.phi_cap
    assert np.allclose(tp.phi.x.array, np.clip(1.0 - z, -cap, cap), atol=1e-13)
    L = tp.xs[-1] - tp.xs[0]
    # a flat interface keeps its depth under the smoothed Heaviside (quadrature: 1e-10)
    assert tp.volume() == pytest.approx(L * 1.0, rel=1e-9)
    shift = tp.correct_volume(L * 1.05)
    assert shift == pytest.approx(0.05, abs=1e-10)
    assert tp.volume() == pytest.approx(L * 1.05, rel=1e-11)


def _front(contact_slip, t_end=1.0, slip_zone=0.0, slip_friction=0.0, **extra):
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    s = TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
                         contact_slip=contact_slip, rho_ratio=1e-3, eta_air=1e-3,
                         slip_zone=slip_zone, slip_friction=slip_friction, slip_eps=0.05,
                         bed_refine=1, volume_correction=False, **extra)
    tp = TwoPhaseFront(case, s)
    tp.initial_state()
    dt, dt_prev, n = 0.005, None, 0
    while tp.t < t_end:
        n += 1
        dt = min(1.2 * dt, 0.05) if n > 1 else dt
        tp.step(dt, dt_prev, "bdf2" if n > 1 else "be")
        tp.accept(dt, n)
        dt_prev = dt
    X = tp.L.tabulate_dof_coordinates()
    bed = np.abs(X[:, 1]) < 1e-12
    xb, pb = X[bed, 0], tp.phi.x.array[bed]
    o = np.argsort(xb)
    return tp, xb[o], pb[o]


def test_contact_line_slip_keeps_the_contact_point_with_the_front():
    # measured (dx 0.5, nz 8, t = 1, initial tip at ξ = 3.08): without the slip the bed's -c
    # drags the contact point back with it (to ξ = 2.0: air is pushed under the nose, which
    # becomes a film later); with it the grains touch the bed up to ξ = 3.0
    _, xb, pb = _front(1.0)
    tip = xb[pb > 0].max()
    # the node at ξ = 3 (its coordinate is 3 up to the rounding of the graded mesh: 3 - 4e-16
    # on some CPUs)
    assert tip >= 3.0 - 1e-12 and np.all(pb[xb < tip] > 0)
    _, xb0, pb0 = _front(0.0)
    assert xb0[pb0 > 0].max() <= 2.5


@pytest.mark.parametrize("mu_b", [0.0, 0.76])
def test_slip_zone_lets_the_flow_carry_the_contact_point(mu_b):
    # the level set moved by the flow's own velocity (no level-set slip): with the no-slip bed
    # the contact point recedes with it (previous test); with a zone of 0.125 h_inf (5 d) at
    # the contact line, free-slip or with Coulomb friction for the grains (the air slides
    # freely in either: it is what moves with the nose instead of being dragged under it), the
    # bed stays wet (measured at dx 0.5, nz 8, t = 1: tip 3.0, initial 3.08; without the zone
    # <= 2.5)
    tp, xb, pb = _front(0.0, slip_zone=0.125, slip_friction=mu_b)
    tip = xb[pb > 0].max()
    assert tip >= 3.0 - 1e-12 and np.all(pb[xb < tip] > 0)
    # and away from the contact line the bed is no-slip (the penalty: slip ~ tau_b / beta)
    X = tp.V0.tabulate_dof_coordinates()
    u = tp.U.sub(0).collapse().x.array.reshape(-1, 2)
    far = (np.abs(X[:, 1]) < 1e-12) & (X[:, 0] < tip - 2.0)
    assert np.max(np.abs(u[far, 0] + tp.c)) < 1e-4           # measured 4.5e-5


def test_slip_ramp_prescribes_the_bed_speed_zero_at_the_contact_point():
    # --slip-ramp: the bed's speed is -c R(φ), R = 0 in the air and at the contact point, 1 from
    # φ = ℓ on in the grains, by the penalty: tested per bed node in the weak sense,
    # ∫ (u + c R(φ)) v_i ds = -(the node's stress)/β, against ∫ c R v_i ds (measured 2.2e-5 of
    # it at dx 0.5, nz 8, t = 0.3; the downstream corner, where the inflow's air at -c meets the
    # held air, is left out). The contact point stays with the front (tip 3.0, initial 3.08) and
    # the air on the bed ahead of it is at rest in the front frame to the projection of the
    # ramp's kink (0.016 = 0.009 c measured)
    import ufl
    from dolfinx import fem
    from continuum.fem import compat
    from continuum.fem.twophase import heaviside
    ell = 0.125
    tp, xb, pb = _front(0.0, t_end=0.3, slip_zone=ell, slip_friction=0.0, slip_ramp=True,
                        interface="conservative")
    V2, _ = tp.W.sub(0).sub(0).collapse()
    v, u = ufl.TestFunction(V2), tp.U.sub(0).collapse()
    ds = tp.ds(tp.tags["bed"])
    R = heaviside(tp.phi_n - 0.5 * ell, 0.5 * ell)          # φ of the flow solve
    r = fem.assemble_vector(compat.form((u[0] + tp.c * R) * v * ds)).array
    target = fem.assemble_vector(compat.form(tp.c * R * v * ds)).array
    near = V2.tabulate_dof_coordinates()[:, 0] < 4.0
    assert np.abs(r[near]).max() < 1e-4 * np.abs(target).max()
    tip = xb[pb > 0].max()
    assert tip >= 3.0 - 1e-12 and np.all(pb[xb < tip] > 0)
    X = tp.V0.tabulate_dof_coordinates()
    ua = u.x.array.reshape(-1, 2)
    air = (np.abs(X[:, 1]) < 1e-12) & (X[:, 0] > tip + 0.2) & (X[:, 0] < tip + 1.0)
    assert air.any() and np.abs(ua[air, 0]).max() < 0.02 * tp.c


@pytest.mark.parametrize("nz", [10, 20, 40, 80])
def test_compression_converges_at_second_order_to_the_tanh_profile_conserving_volume(nz):
    # (C) alone on the flat layer (n = -e_z), from a linear ramp of the same volume, to its
    # steady state; exact: ψ = 1/(1 + exp(-(z0 - z)/ε)) with z0 fixed by the volume (the
    # profile's tail beyond z = 1.5 is cut). ε = 0.05 on every mesh. Measured max errors:
    # 1.49e-2, 4.63e-3, 1.18e-3, 2.97e-4 (ratios 3.2, 3.9, 4.0); volume kept to 2e-14
    from scipy import integrate, optimize

    from continuum.physics.twophase import cls_profile
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    s = TwoPhaseSettings(length_down=1.0, dx_front=0.5, nz=nz, bed_refine=1, interface="conservative",
                         cls_eps=0.05 * nz, cls_bed=0.0)
    tp = TwoPhaseFront(case, s, layer=True)
    tp.phi.interpolate(lambda x: np.clip(1.0 - x[1], -0.5, 0.5))
    z = tp.L.tabulate_dof_coordinates()[:, 1]
    tp.psi.x.array[:] = np.clip(0.5 + (1.0 - z) / 0.4, 0.0, 1.0)
    v0 = tp.volume()
    tp.compress(300, dtau=2.0 / nz)
    assert abs(tp.volume() - v0) < 1e-13
    z0 = optimize.brentq(lambda z0: integrate.quad(lambda zz: float(cls_profile(z0 - zz, 0.05)), 0.0, 1.5,
                                                   points=[z0], epsabs=1e-14)[0] - v0, 0.9, 1.1, xtol=1e-14)
    err = np.abs(tp.psi.x.array - cls_profile(z0 - z, 0.05)).max()
    bound = {10: 1.6e-2, 20: 5e-3, 40: 1.3e-3, 80: 3.3e-4}[nz]     # 1.49e-2 / 4^k, + 10%
    assert err < bound, err


def test_fixed_width_compression_gives_the_tanh_profile_across_a_jump_in_the_rows():
    # the flat interface z = 1 on the rows' jump (0.05 h∞ below, 0.1 above, bed_layer = 1):
    # with ε = 0.5 cells the profile is 0.025 wide below and 0.05 above, not the tanh (max
    # error 0.120 against ε = 0.05, measured); with cls_eps_abs = 0.05 it is the tanh to about
    # the uniform nz = 10 mesh's accuracy (1.49e-2 there; 1.70e-2 measured here: < +20%)
    from scipy import integrate, optimize

    from continuum.physics.twophase import cls_profile
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    errs = {}
    for eps_abs in (None, 0.05):
        s = TwoPhaseSettings(length_down=1.0, dx_front=0.5, nz=10, bed_refine=2, bed_layer=1.0,
                             interface="conservative", cls_eps=0.5, cls_eps_abs=eps_abs)
        tp = TwoPhaseFront(case, s, layer=True)
        assert np.isclose(np.diff(tp.zs)[9], 0.05) and np.isclose(np.diff(tp.zs)[-1], 0.1)
        tp.phi.interpolate(lambda x: np.clip(1.0 - x[1], -0.5, 0.5))
        z = tp.L.tabulate_dof_coordinates()[:, 1]
        tp.psi.x.array[:] = np.clip(0.5 + (1.0 - z) / 0.4, 0.0, 1.0)
        v0 = tp.volume()
        tp.compress(1200, dtau=0.05)      # the runs' Δτ = dt (0.2 oscillates on the 0.05 rows)
        # conservative to round-off: 1200 solves (1.6e-13 measured on DOLFINx 0.9)
        assert abs(tp.volume() - v0) < 1e-12
        z0 = optimize.brentq(lambda z0: integrate.quad(lambda zz: float(cls_profile(z0 - zz, 0.05)), 0.0, 1.5,
                                                       points=[z0], epsabs=1e-14)[0] - v0, 0.9, 1.1, xtol=1e-14)
        errs[eps_abs] = np.abs(tp.psi.x.array - cls_profile(z0 - z, 0.05)).max()
    assert errs[0.05] < 1.2 * 1.49e-2 and errs[None] > 0.1, errs


def test_conservative_interface_keeps_the_grain_volume_to_round_off():
    # the front to t = 1 with ψ in conservation form, no correction: ∫ψ equals the initial
    # volume minus the transport's own boundary fluxes to round-off (measured 4e-15), while
    # those fluxes change it (the inflow brings grains). The contact point (ψ = 1/2 on the bed)
    # stays with the front: 2.80 at t = 1 from 3.08 (the level set: 3.16; no slip: <= 2.5).
    # On these 0.5 h∞ cells the profile spans ε = 0.25 h∞ along the bed at the steep tip, and
    # its midpoint sits a little behind (at dx 0.25, Fr 0.5, the contact point advances)
    tp, xb, pb = _front(0.0, slip_zone=0.125, slip_friction=0.0, interface="conservative")
    assert abs(tp.volume_defect) < 1e-12
    assert abs(tp.V_target - tp.volume0) > 1e-3
    cps = tp.contact_points()
    assert len(cps) == 1 and 2.7 < cps[0] < 3.3
    assert np.all(pb[xb < cps[0]] > 0)
    lo, hi = tp.psi_bounds()
    # the CG transport's wiggles: measured -0.114, 1.001 (with (C) at Δτ = dt; -0.05 with a
    # fixed Δτ = 0.05 that sharpened the first, short steps ten times more)
    assert -0.15 < lo <= 0.0 and 1.0 <= hi < 1.1


@pytest.mark.parametrize("nz, z0, rel", [(10, 1.0, 0.08), (10, 1.03, 0.15), (40, 1.0075, 0.012)])
def test_conservative_interface_speed_is_the_contour_displacement_rate(nz, z0, rel):
    # ψ_n the flat equilibrium profile (ε = 0.05) at z0, ψ the same raised by δ: the ψ = 1/2
    # contour moves by δ in dt. The cell estimate (mean Δψ over the cell's fitted gradient)
    # converges at second order: measured 0.932 / 0.865 (z0 on / off a node) at nz = 10,
    # 0.967 / 0.961 at 20, 0.990 at 40, 0.9975 at 80
    from continuum.physics.twophase import cls_profile
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_down=1.0, dx_front=0.5, nz=nz, bed_refine=1,
                                              interface="conservative", cls_eps=0.05 * nz), layer=True)
    z = tp.L.tabulate_dof_coordinates()[:, 1]
    delta, dt = 1e-4, 0.01
    tp.psi_n.x.array[:] = cls_profile(z0 - z, 0.05)
    tp.psi.x.array[:] = cls_profile(z0 + delta - z, 0.05)
    tp.c = 1.0                  # the lab-frame layer has c = 0; the speed is in units of c
    assert tp._contour_speed(dt) == pytest.approx(delta / dt, rel=rel)


def test_initial_front_cut_to_a_dry_bed_below_initial_cut():
    # the seed's α = 5/4 front at Fr 2 has a tail thinner than any cell (H = 0.02 at 20 h∞ past
    # H = 1/2): initial_cut makes its tip a step of that height, the shape unchanged behind it
    from types import SimpleNamespace
    case = FrontCase(froude=2.0, eps_gamma=1e-2, delta_p=1e-3)
    th = case.theory(1.25)
    xs = np.linspace(-40.0, 30.0, 141)
    cut = TwoPhaseSettings(initial_alpha=1.25, initial_cut=0.15)
    obj = SimpleNamespace(xs=xs, theory0=th, s=cut)
    xi = np.linspace(-30.0, 30.0, 1201)
    h = TwoPhaseFront.initial_height(obj, xi)
    H = np.asarray(th.H_of_X(xi * th.slope_excess + float(th.X(0.5))))
    tip = xi[h > 1e-3].max()
    assert tip == pytest.approx(xi[H >= 0.15].max(), abs=0.06)    # the table's 1/20 h∞
    assert np.all(h[xi > tip + 0.06] == 0.0)
    behind = (xi > -37.0 + 3.0) & (xi < tip - 0.1)                  # past the inflow's 3 h∞ ramp
    assert np.max(np.abs(h[behind] - H[behind])) < 1e-4
    assert float(TwoPhaseFront.initial_height(obj, np.array([0.0]))[0]) == pytest.approx(0.5, abs=1e-4)


def test_conservative_interface_settings_are_checked():
    from continuum.errors import ParameterError
    for kw, name in (({"interface": "vof"}, "interface"), ({"cls_eps": 0.0}, "cls_eps"),
                     ({"cls_bed": -1.0}, "cls_bed"), ({"cls_steps": -1}, "cls_steps"),
                     ({"interface": "conservative", "reinit_keep_contact": 0.5}, "reinit_keep_contact"),
                     ({"inflow_psi": "exact"}, "inflow_psi"), ({"pressure": "dg"}, "pressure"),
                     ({"grad_div": -1.0}, "grad_div"), ({"grad_div": float("nan")}, "grad_div"),
                     ({"inflow_wave": ((0.2, 1.0),)}, "inflow_wave"),
                     ({"inflow_wave": ((0.01, -1.0),)}, "inflow_wave"),
                     ({"inflow_wave": ((0.06, 1.0), (0.06, 2.0))}, "inflow_wave"),
                     ({"initial_alpha": 0.9}, "initial_alpha"), ({"initial_cut": 0.5}, "initial_cut"),
                     ({"initial_cut": -0.1}, "initial_cut")):
        with pytest.raises(ParameterError, match=name):
            TwoPhaseSettings(**kw)
    # the inflow splits at z = 1 into the grains' and the light fluid's facets: a row must be there
    case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
    with pytest.raises(ParameterError, match="nz = 3: valid range is integers for which z = 1"):
        TwoPhaseFront(case, TwoPhaseSettings(nz=3, height=1.6, bed_refine=1))
    # graded rows end below z = 1: from 0.025 at 1.1 per row they cannot (they reach 0.1 at 1.17)
    with pytest.raises(ParameterError, match="bed_growth = 1.1: valid range is .* below z = 1"):
        TwoPhaseFront(case, TwoPhaseSettings(nz=10, bed_refine=4, bed_growth=1.1))
    # at 1.15 they can, and every inflow facet is then the grains' or the light fluid's
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_up=4.0, length_down=4.0, refine_up=2.0, dx_front=0.5,
                                              nz=10, bed_refine=4, bed_growth=1.15))
    assert np.isclose(tp.zs, 1.0, rtol=0, atol=1e-12).sum() == 1
    n_in = tp.comm.allreduce(len(tp.facets["in_grain"]) + len(tp.facets["in_air"]))
    assert n_in == len(tp.zs) - 1


@pytest.mark.mpi
@pytest.mark.skipif(MPIRUN is None, reason="no mpirun")
def test_front_two_ranks_equal_serial(tmp_path):
    # the whole front step on 2 ranks (the level set, its re-initialisation from gathered
    # segments, the volume correction, the slip zone) against the serial run
    script = tmp_path / "front.py"
    script.write_text(FRONT_SCRIPT)
    out = []
    for prefix in ([], [MPIRUN, "-n", "2"]):
        p = subprocess.run(prefix + [sys.executable, str(script)], env=ENV, capture_output=True,
                           text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        out.append(json.loads(p.stdout.strip().splitlines()[-1]))
    a, b = out
    assert a["steps"] == b["steps"]
    # the same grain volume on either layout; since the last correction (step 15 of 19) the
    # level set has lost 7.0e-4 of it (the correction restores it at the next re-initialisation)
    assert b["volume"] == pytest.approx(a["volume"], rel=1e-9)
    assert b["target"] == pytest.approx(a["target"], rel=1e-9)
    assert -1.5e-3 < a["volume"] / a["target"] - 1.0 < 0.0
    for k in ("phi", "u", "h"):
        x, y = np.array(a[k]), np.array(b[k])
        assert np.max(np.abs(x - y)) <= 1e-7 * max(np.max(np.abs(x)), 1.0), k


@pytest.mark.parametrize("args, name", [(["--slip-friction", "-1"], "slip_friction"),
                                        (["--slip-zone", "0.5"], "slip_zone"),
                                        (["--cls-eps", "-1"], "cls_eps"),
                                        (["--slip-ramp", "--slip-friction", "0.76"], "slip_friction"),
                                        (["--slip-ramp", "--slip-zone", "0"], "slip_zone"),
                                        (["--inflow-wave", "0.5:1"], "inflow_wave"),
                                        (["--inflow-wave", "0.01"], "inflow_wave"),
                                        (["--initial-cut", "0.7"], "initial_cut")])
def test_validation_script_rejects_bad_settings_in_one_line(args, name, tmp_path):
    script = os.path.join(REPO, "validation", "front_twophase.py")
    p = subprocess.run([sys.executable, script, *args, "--out", str(tmp_path)], env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    # one line of ours (the MPI stack may add its own warnings, e.g. hwloc in a chroot)
    lines = [ln for ln in p.stderr.strip().splitlines() if "front_twophase" in ln]
    assert len(lines) == 1 and f"error: {name} = " in lines[0] and "valid range" in lines[0]


def test_air_escape_marks_the_light_fluid_under_grains_and_removes_it_at_the_rate_k():
    # a layer lifted onto a film of light fluid (grains for 0.15 < z < 1): the film nodes
    # (rows z = 0, 0.1 under grain rows 0.2, 0.3 <= escape_height) are marked, 2 rows x 5
    # columns, and one solve gives int div u = -k int trapped (1 - H) exactly (q = 1 is a
    # pressure test function): the film loses volume at the rate k
    import ufl
    from dolfinx import fem
    from mpi4py import MPI
    k = 5.0
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_down=2.0, dx_front=0.5, nz=10, bed_refine=1,
                                              air_escape=k, escape_height=0.3), layer=True)
    tp.initial_layer()
    tp.phi.interpolate(lambda x: np.minimum(1.0 - x[1], x[1] - 0.15))
    tp.phi_n.x.array[:] = tp.phi.x.array
    assert tp.update_trapped() == 10
    X = tp.L.tabulate_dof_coordinates()
    assert np.array_equal(tp.trapped.x.array > 0.5, X[:, 1] < 0.15)
    tp.k.set_step(0.01, None, "be")
    tp.solver.solve()
    u = ufl.split(tp.U)[0]
    div = MPI.COMM_WORLD.allreduce(fem.assemble_scalar(fem.form(ufl.div(u) * tp.dx)), op=MPI.SUM)
    sink = MPI.COMM_WORLD.allreduce(fem.assemble_scalar(fem.form(tp.trapped * (1.0 - tp.H) * tp.dx)),
                                    op=MPI.SUM)
    assert sink > 0.05                       # the film: ~0.15 h_inf over 2 h_inf, smoothed
    assert div == pytest.approx(-k * sink, rel=1e-8)


def test_validation_settling_of_a_run(tmp_path):
    # three snapshots of a tanh front (H = 1/2 at ξ = 0) whose head (ξ > -2) grows by 0.01 then
    # 0.004, with the body still: --settling reports each pair's change, where, and the split
    xi = np.arange(-20.0, 10.0, 0.25)
    H = 0.5 * (1 - np.tanh(xi))
    head = np.exp(-((xi - 1.0) ** 2))
    with open(tmp_path / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n")
        for t, a in ((100.0, 0.0), (110.0, 0.01), (130.0, 0.014)):
            for x, h, b in zip(xi, H, head):
                f.write(f"{t},{x},{h + a * b},1.25\n")
    # the run's settings give the domain's first edge: columns of 0.25 from -20.125
    (tmp_path / "summary.json").write_text(json.dumps({"settings": {"length_up": 20.125}}))
    script = os.path.join(REPO, "validation", "front_twophase.py")
    p = subprocess.run([sys.executable, script, "--settling", str(tmp_path)], env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads((tmp_path / "settling.json").read_text())
    # the grain volume of each snapshot: Σ h Δξ, the head's bump adding 0.01 then 0.014 of its
    # area, and the least-squares rate over the three snapshots
    S, V0 = 0.25 * head.sum(), 0.25 * H.sum()
    vt = r["volume"]
    assert vt["t"] == [100.0, 110.0, 130.0]
    np.testing.assert_allclose(vt["volume"], [V0, V0 + 0.01 * S, V0 + 0.014 * S], rtol=1e-12)
    assert vt["rate_all"] == pytest.approx(np.polyfit([100.0, 110.0, 130.0], [0.0, 0.01 * S, 0.014 * S], 1)[0], rel=1e-9)
    assert "grain volume" in p.stdout
    # the head's bump raises H at ξ = 0 by 0.014/e: the crossing moves on by ~0.01
    assert r["split"] == pytest.approx(r["xi_half"] - 2.0) and 0.0 < r["xi_half"] < 0.02
    (p1, p2) = r["pairs"]
    assert (p1["t_a"], p1["t_b"], p2["t_b"]) == (100.0, 110.0, 130.0)
    assert p1["max_dH"] == pytest.approx(0.01, rel=1e-9) and p1["xi"] == 1.0
    assert p2["max_dH"] == pytest.approx(0.004, rel=1e-9) and p2["rate"] == pytest.approx(2e-4, rel=1e-9)
    assert p1["head"] == pytest.approx(0.01, rel=1e-9)
    # the body's last column is ξ = -2 (the split is -1.99): there the bump is e^{-9}
    assert p1["body"] == pytest.approx(0.01 * np.exp(-9.0), rel=1e-9)
    # the track: the first snapshot is the bare tanh, antisymmetric about its H = 1/2 node ξ = 0
    # on columns symmetric about it, so H = 0.2 and 0.8 are mirror images; the head's bump then
    # moves H = 1/2 and 0.2 on, and the speeds are over the three snapshots
    tr = r["track"]
    assert [row["t"] for row in tr] == [100.0, 110.0, 130.0]
    assert tr[0]["xi_0.5"] == pytest.approx(0.0, abs=1e-12)
    assert tr[0]["xi_0.2"] == pytest.approx(-tr[0]["xi_0.8"], abs=1e-12) and tr[0]["xi_0.2"] > 0.6
    assert tr[2]["xi_0.5"] > tr[1]["xi_0.5"] > 0.0
    v = r["track_rates"]
    assert (v["t_first"], v["t_last"]) == (100.0, 130.0) and v["xi_0.5"] > 0.0
    assert "over t 100-130" in p.stdout and "the tip from H = 1/2" in p.stdout
    missing = subprocess.run([sys.executable, script, "--settling", str(tmp_path / "none")], env=ENV,
                             capture_output=True, text=True, timeout=300)
    assert missing.returncode != 0 and "no transient_profiles.csv" in missing.stderr
    assert "Traceback" not in missing.stderr


def test_validation_compare_means_of_two_runs(tmp_path):
    # run A: a tanh front drifting through the frame (0.1 per unit time) with a wave of
    # opposite signs at its two snapshots; run B: the same shape 2 h_inf further on, its toe
    # raised by 0.02 sin²(π(ξ - 0.5)/1.5) on 0.5 < ξ < 2 (none at H = 1/2: the alignment is
    # exact), and a snapshot before its T_B that must not count. --compare A B --mean T_A T_B
    # compares the means' shapes: the toe by the bump, the body not at all
    xi = np.arange(-20.0, 10.0, 0.125)

    def front(x0):
        return 0.5 * (1 - np.tanh(xi - x0))

    def toe(x):
        return np.where((x > 0.5) & (x < 2.0), 0.02 * np.sin(np.pi * (x - 0.5) / 1.5) ** 2, 0.0)

    def wave(x):       # a roll wave in the body, moving with the front
        return 0.01 * np.sin(2.0 * np.pi * x / 3.0) * (x < -3.0)

    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        d.mkdir()
    with open(a / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n")
        for t, sgn in ((40.0, 1.0), (60.0, -1.0)):
            x0 = 0.1 * (t - 40.0)
            for x, h, w in zip(xi, front(x0), wave(xi - x0)):
                f.write(f"{t},{x},{h + sgn * w},1.25\n")
    with open(b / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n")
        for t, x0, bump in ((10.0, 0.0, 0.0), (50.0, 2.0, 1.0), (70.0, 2.0, 1.0)):
            for x, h in zip(xi, front(x0) + bump * toe(xi - x0)):
                f.write(f"{t},{x},{h},1.25\n")
    with open(b / "history.csv", "w") as f:      # the contact point, 4 h_inf ahead of H = 1/2
        f.write("t,xi_contact\n")
        for t in (45.0, 50.0, 60.0, 70.0):
            f.write(f"{t},{6.0}\n")
    script = os.path.join(REPO, "validation", "front_twophase.py")
    p = subprocess.run([sys.executable, script, "--compare", str(a), str(b), "--mean", "30", "50"],
                       env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads((a / "mean_comparison.json").read_text())
    assert r["a"]["snapshots"] == 2 and r["b"]["snapshots"] == 2 and r["b"]["t"] == [50.0, 70.0]
    assert r["a"]["contact"] is None and r["b"]["contact"] == [4.0, 4.0]
    assert r["a"]["max_std_H"] == pytest.approx(0.01, rel=1e-3)
    assert abs(r["shift"]) < 1e-12
    # the band is of max(H_a, H_b): on these columns it ends at ξ = 1.125 (H_a + bump = 0.114;
    # 0.096 at 1.25), where the bump is largest within it
    assert r["toe"]["xi"] == 1.125 and r["toe"]["max_dH"] == pytest.approx(float(toe(1.125)), rel=1e-9)
    assert r["H_gt_0.1"]["max_dH"] == r["toe"]["max_dH"]
    assert r["body"]["max_dH"] < 1e-12 and r["H_gt_0.5"]["max_dH"] < 1e-12
    # lengths 0.2-0.8: A's the tanh front's to the linear interpolation of the crossings on
    # 1/8 columns (Δξ²|H''|/8/|H'| = 2.3e-3 at each); B's bump (0.003 at H = 0.2) moves its
    # H = 0.2 crossing on by 0.003/|H'| = 0.01
    assert r["a"]["length_0.2_0.8"] == pytest.approx(2 * math.atanh(0.6), abs=5e-3)
    assert 0.005 < r["b"]["length_0.2_0.8"] - r["a"]["length_0.2_0.8"] < 0.02
    assert "toe: max |dH|" in p.stdout
    bad = subprocess.run([sys.executable, script, "--compare", str(a), str(b), "--mean", "30", "90"],
                         env=ENV, capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and "T = 90" in bad.stderr and "Traceback" not in bad.stderr
    alone = subprocess.run([sys.executable, script, "--mean", "30", "50"],
                           env=ENV, capture_output=True, text=True, timeout=300)
    assert alone.returncode == 2 and "--compare" in alone.stderr and "Traceback" not in alone.stderr
    # --until: two windows of one run (the means' own scatter): B's t = 10 snapshot alone (no
    # bump) against its 50-70 mean (the bump), aligned: the toe differs by the bump, the body not
    p = subprocess.run([sys.executable, script, "--compare", str(b), str(b), "--mean", "0", "50",
                        "--until", "10", "70"], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads((b / "mean_comparison.json").read_text())
    assert r["a"]["t"] == [10.0, 10.0] and r["b"]["t"] == [50.0, 70.0]
    assert r["toe"]["max_dH"] == pytest.approx(float(toe(1.125)), rel=1e-9) and r["body"]["max_dH"] < 1e-12
    for extra, msg in ((["--mean", "30", "50", "--until", "30", "70"], "until = 30: valid range is (T = 30, inf)"),
                       (["--until", "30", "70"], "until = 30 70: valid only with")):
        bad = subprocess.run([sys.executable, script, "--compare", str(a), str(b), *extra],
                             env=ENV, capture_output=True, text=True, timeout=300)
        assert bad.returncode == 2 and msg in bad.stderr and "Traceback" not in bad.stderr, bad.stderr


def test_compare_means_reads_a_running_or_stored_checkpoint(tmp_path):
    # the same two snapshots of a drifting tanh front, as transient_profiles.csv + history.csv
    # (a stopped run) and as checkpoint.json's loop rows alone (a stored checkpoint, or a run
    # still marching): the mean comparisons agree exactly; a stale csv (older than the
    # checkpoint's rows) gives way to the checkpoint; --out takes the report, the stored
    # directory is left as it was
    from continuum.fem.twophase_run import compare_means, run_history, run_profiles
    xi = np.arange(-20.0, 10.0, 0.125)
    snaps = [(t, 0.5 * (1 - np.tanh(xi - 0.1 * (t - 40.0))) + 0.01 * np.sin(xi) * (xi < -3))
             for t in (40.0, 50.0, 60.0)]
    prof = [[t, float(x), float(h), 1.25] for t, H in snaps for x, h in zip(xi, H)]
    hist = [{"t": t, "step": 10 * i, "xi_contact": 6.0 + 0.1 * (t - 40.0)}
            for i, t in enumerate((40.0, 45.0, 50.0, 55.0, 60.0))]
    csv, ck, stale = tmp_path / "csv", tmp_path / "ck", tmp_path / "stale"
    for d in (csv, ck, stale):
        d.mkdir()
    with open(csv / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n" + "".join(",".join(repr(v) for v in r) + "\n" for r in prof))
    with open(csv / "history.csv", "w") as f:
        f.write("t,step,xi_contact\n" + "".join(f"{r['t']!r},{r['step']},{r['xi_contact']!r}\n" for r in hist))
    (ck / "checkpoint.json").write_text(json.dumps({"loop": {"profiles": prof, "hist": hist}}))
    # the stale directory: a csv of the first snapshot only, the checkpoint of all three
    with open(stale / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n" + "".join(",".join(repr(v) for v in r) + "\n" for r in prof[:xi.size]))
    (stale / "checkpoint.json").write_text(json.dumps({"loop": {"profiles": prof, "hist": hist}}))
    for d in (ck, stale):
        p = run_profiles(d, "--compare")
        assert p.dtype.names == ("t", "xi", "h", "alpha") and p.size == 3 * xi.size
        np.testing.assert_array_equal(p["h"], np.asarray(prof)[:, 2])
        h = run_history(d)
        np.testing.assert_array_equal(h["xi_contact"], [r["xi_contact"] for r in hist])
    a = compare_means(csv, 45.0, csv, 40.0, 60.0, 50.0)
    b = compare_means(ck, 45.0, stale, 40.0, 60.0, 50.0)
    for k in ("shift", "H_gt_0.1", "toe", "body", "H_gt_0.5"):
        assert a[k] == b[k], k
    for k in ("t", "snapshots", "max_std_H", "length_0.2_0.8", "contact", "contact_motion"):
        assert a["a"][k] == b["a"][k] and a["b"][k] == b["b"][k], k
    # the windows 50-60 and 40-50 differ by the drift only (aligned): the contact point moved
    # 0.1 per unit time, as the front did, so it reads at one place in the aligned frame
    assert a["b"]["t"] == [40.0, 50.0] and a["a"]["contact_motion"]["rate"] == pytest.approx(0.1)
    assert abs(a["a"]["contact_motion"]["rate_aligned"]) < 0.01
    script = os.path.join(REPO, "validation", "front_twophase.py")
    rep = tmp_path / "report"
    p = subprocess.run([sys.executable, script, "--compare", str(ck), str(stale), "--mean", "45", "40",
                        "--until", "60", "50", "--out", str(rep)], env=ENV, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads((rep / "mean_comparison.json").read_text())["body"] == a["body"]
    assert sorted(os.listdir(ck)) == ["checkpoint.json"]
    none = subprocess.run([sys.executable, script, "--compare", str(ck), str(tmp_path / "none"), "--mean",
                           "45", "40"], env=ENV, capture_output=True, text=True, timeout=300)
    assert none.returncode != 0 and "no transient_profiles.csv" in none.stderr
    assert "checkpoint.json" in none.stderr and "Traceback" not in none.stderr
    # --bins: at each common time, where along ξ the runs differ. csv against itself shifted by
    # one snapshot (ck's t = 50 is csv's too, so pair the csv run with a copy drifted in time):
    # the drifting tanh's difference is largest at its crossing, in the bin [-10, 0) or [0, 10)
    drift = tmp_path / "drift"
    drift.mkdir()
    moved = [[t, x, float(0.5 * (1 - np.tanh(x - 0.1 * (t - 40.0) - 0.5))), al] for t, x, _, al in prof]
    (drift / "checkpoint.json").write_text(json.dumps({"loop": {"profiles": moved, "hist": hist}}))
    p = subprocess.run([sys.executable, script, "--compare", str(ck), str(drift), "--bins", "10", "--out",
                        str(rep)], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    rows = json.loads((rep / "convergence.json").read_text())
    assert [r["t_a"] for r in rows] == [40.0, 50.0, 60.0] and p.stdout.count("max |dH| by xi: [-20, -10)") == 3
    for r, (t, H) in zip(rows, snaps):
        d = np.abs(H - np.array([row[2] for row in moved if row[0] == t]))
        assert [b[0] for b in r["bins"]] == [-20.0, -10.0, 0.0]
        assert max(b[2] for b in r["bins"]) == pytest.approx(d.max(), rel=1e-12)
        assert sum(b[3] for b in r["bins"]) == xi.size
    bad = subprocess.run([sys.executable, script, "--compare", str(ck), str(drift), "--mean", "45", "40",
                          "--bins", "10"], env=ENV, capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "error: bins = 10: valid only with --compare" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_validation_average_of_a_run(tmp_path):
    # the seed's alpha = 5/4 front at Fr = 2 written as two snapshots with opposite waves: the
    # average is the front itself (RMS ~ 0 against alpha = 5/4, its length), the std the wave's
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    th = case.theory(1.25)
    xi = np.arange(-39.875, 25.0, 0.25)
    H = np.asarray(th.H_of_X(xi * th.slope_excess + float(th.X(0.5))))
    # the wave away from H = 1/2, so that both snapshots align alike (--average aligns at 1/2)
    wave = 0.01 * np.sin(2.0 * np.pi * xi / 3.0) * (H > 0.6)
    with open(tmp_path / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n")
        for t, sgn in ((40.0, 1.0), (60.0, -1.0)):
            for x, h, w in zip(xi, H, wave):
                f.write(f"{t},{x},{h + sgn * w},1.25\n")
    (tmp_path / "summary.json").write_text(json.dumps({"froude": case.froude_number}))
    script = os.path.join(REPO, "validation", "front_twophase.py")
    p = subprocess.run([sys.executable, script, "--average", str(tmp_path), "30"], env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads((tmp_path / "average.json").read_text())
    assert r["times"] == [40.0, 60.0]
    assert r["balance_snapshots"] == 0        # no transient_stress.csv: no balance
    assert (tmp_path / "average_comparison.png").stat().st_size > 10_000
    assert r["aligned_at_half"] and abs(r["drift"]) < 1e-12
    # a wave of 12 columns is not the grid-scale mode: no warning
    assert r["grid_mode_max"] < 1e-3 and "warning" not in p.stderr
    assert r["max_std_H"] == pytest.approx(np.abs(wave[H > 0.1]).max(), rel=1e-9)
    assert r["alpha_1.25"]["rms"] < 1e-3
    assert r["alpha_1.25"]["front_length_sim"] == pytest.approx(
        r["alpha_1.25"]["front_length_theory"], rel=2e-3)
    assert r["alpha_1"]["rms"] > 0.1
    # the tabulated comparisons: the same RMS at H = 1/2, the seed's inflection-tangent
    # convention, and the front with the measured α(H) (here 5/4 everywhere: the 5/4 front)
    tab = r["tabulated"]
    assert tab["alpha_1.25"]["rms"] == pytest.approx(r["alpha_1.25"]["rms"], abs=2e-4)
    assert tab["alpha_1.25"]["rms_inflection_tangent"] < 2e-3
    assert tab["alpha_measured"]["rms"] < 1e-3 and tab["alpha_measured"]["rms_inflection_tangent"] < 2e-3
    assert tab["alpha_1"]["rms_inflection_tangent"] > 0.1
    # the same snapshots as a stored checkpoint (checkpoint.json's settings and rows, no
    # summary, no csv), averaged into --out: the same numbers, the checkpoint left alone
    ck, rep = tmp_path / "ck", tmp_path / "rep"
    ck.mkdir()
    rows = [[t, float(x), float(h + sgn * w), 1.25] for t, sgn in ((40.0, 1.0), (60.0, -1.0))
            for x, h, w in zip(xi, H, wave)]
    (ck / "checkpoint.json").write_text(json.dumps({"settings": {"froude": case.froude_number},
                                                    "loop": {"profiles": rows, "hist": []}}))
    p = subprocess.run([sys.executable, script, "--average", str(ck), "30", "--out", str(rep)], env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    rc = json.loads((rep / "average.json").read_text())
    assert sorted(os.listdir(ck)) == ["checkpoint.json"] and (rep / "average_comparison.png").is_file()
    assert rc["times"] == r["times"] and rc["max_std_H"] == r["max_std_H"]
    for k in ("alpha_1", "alpha_1.25"):
        for q in ("rms", "front_length_sim", "front_length_theory"):
            assert rc[k][q] == pytest.approx(r[k][q], rel=1e-9), (k, q)


def where_differs(path, x, y) -> tuple:
    """For a failed comparison of two CSV tables: the file, the largest |x - y|, its column's name
    and x's row there."""
    d = np.abs(x - y)
    row, col = np.unravel_index(np.nanargmax(d), d.shape)
    header = path.read_text().split("\n", 1)[0].split(",")
    return path.name, float(d[row, col]), header[col], x[row].tolist()


@pytest.mark.parametrize("ranks, interface", [(1, "levelset"), (2, "levelset"), (1, "conservative")])
def test_validation_resume_continues_to_the_same_result(tmp_path, ranks, interface):
    # a serial run to t = 0.6 in one go, and the same run stopped at 0.3 then resumed (the
    # snapshot at 0.3 makes both land on it). ranks = 1: all serial, the same profiles,
    # snapshots and history bit for bit. ranks = 2: the first half on two ranks, the resume on
    # one (the checkpoint is stored by node coordinates, so the partition, which differs from
    # run to run, does not matter): the same to round-off
    assert ranks == 1 or MPIRUN is not None, "mpirun is missing: scripts/setup installs openmpi-bin"
    script = os.path.join(REPO, "validation", "front_twophase.py")
    common = ["--dx", "0.5", "--nz", "8", "--length-up", "12", "--length-down", "10",
              "--snap", "0.3,0.45,0.6", "--checkpoint-every", "0", "--interface", interface, "--no-pictures"]

    def run(prefix, *extra, check=True):
        p = subprocess.run([*prefix, sys.executable, script, *common, *extra], env=ENV,
                           capture_output=True, text=True, timeout=600)
        assert not check or p.returncode == 0, p.stderr[-3000:] + p.stdout[-2000:]
        return p
    a, b = tmp_path / "a", tmp_path / "b"
    run([], "--t-end", "0.6", "--out", str(a))
    run([] if ranks == 1 else [MPIRUN, "-n", str(ranks)], "--t-end", "0.3", "--out", str(b))
    if interface == "conservative":
        # --start-from with the same settings is the resume's state and stepping: the same
        # front; a different mesh is refused in one line
        c = tmp_path / "c"
        run([], "--t-end", "0.6", "--start-from", str(b), "--out", str(c))
        x, y = (np.genfromtxt(d / "front_profile.csv", delimiter=",", skip_header=1) for d in (a, c))
        assert np.array_equal(x, y, equal_nan=True)
        sc = json.loads((c / "summary.json").read_text())
        assert sc["started_from"] == str(b)
        # the run's column budget: closed to round-off, and the criterion is its flux
        cb = np.genfromtxt(c / "column_budget.csv", delimiter=",", names=True)
        assert np.abs(cb["closure"]).max() < 1e-12 and sc["column_flux"]["budget"]["closure"] < 1e-12
        wet = cb["h"] > 0.01
        assert sc["last"]["flux_max"] == pytest.approx(np.abs(cb["flux"][wet]).max(), rel=1e-6)
        assert sc["criteria"]["column_flux"] == (sc["last"]["flux_max"] < 1e-3 * sc["c_nondim"])
        # a run started past every --snap time still snaps its end state, for --compare --last
        from continuum.fem.twophase_run import compare_transients
        e = tmp_path / "e"
        run([], "--t-end", "0.45", "--start-from", str(b), "--snap", "0.3", "--out", str(e))
        te = np.genfromtxt(e / "transient_profiles.csv", delimiter=",", names=True)
        assert np.allclose(np.unique(te["t"]), [0.45])
        r = compare_transients(a, e, last=True)
        assert len(r) == 1 and r[0]["t_b"] == pytest.approx(0.45) and r[0]["max_dH"] > 0
        # --mist-return from a state: a setting --start-from may change; the mist put back is
        # counted, and this run's mass error is its own (from the state it started from)
        f = tmp_path / "f"
        run([], "--t-end", "0.45", "--start-from", str(b), "--mist-return", "--out", str(f))
        sf = json.loads((f / "summary.json").read_text())
        assert sf["settings"]["mist_return"] is True and sf["mist_returned"] > 0
        out = sf["grain_outflow"]
        assert out["since_t"] == pytest.approx(0.3)
        # the volume's change is what left by the boundaries, to the closure's round-off
        assert sf["mass_error"] * sf["volume_start"] == pytest.approx(
            -sum(v for k, v in out.items() if k != "since_t"), rel=1e-9, abs=1e-13)
        assert json.loads((e / "summary.json").read_text())["mist_returned"] == 0.0
        # the return is a piece of the column budget of its own: the closure stays at round-off
        cf = np.genfromtxt(f / "column_budget.csv", delimiter=",", names=True)
        assert np.abs(cf["mist_return"]).max() > 0 and np.abs(cf["closure"]).max() < 1e-12
        assert sf["column_flux"]["budget"]["closure"] < 1e-12
        # a taller domain from the state (--remap --height): the new rows are light fluid, so the
        # grain volume gains only the first new row's share of the old top's ψ (the profile's far
        # tail, 1/(1 + e^8) = 3.4e-4 here; Q1: the trapezoid dz_1 ∫ψ(ξ, 1.5) dξ / 2, exact), and
        # the run's volume change is again its boundaries' outflow
        g = tmp_path / "g"
        p = run([], "--t-end", "0.45", "--start-from", str(b), "--remap", "--height", "2.5", "--top-growth", "1.2",
                "--mist-return", "--mist-droplets", "--out", str(g))
        assert "the light fluid continued from z = 1.5 to 2.5 h_inf" in p.stdout
        sg = json.loads((g / "summary.json").read_text())
        assert sg["settings"]["height"] == 2.5 and sg["settings"]["top_growth"] == 1.2
        # (the start-up sheds no droplet: all that is returned is far mist)
        assert sg["settings"]["mist_droplets"] is True and sg["droplets_returned"] == 0.0 < sg["mist_returned"]
        from continuum.physics.twophase import top_rows
        parts = [np.load(b / f) for f in sorted(os.listdir(b)) if f.startswith("checkpoint.") and f.endswith(".npz")]
        K = np.concatenate([z["L__keys"] for z in parts])
        psi = np.concatenate([z["L__psi"] for z in parts]).ravel()
        top = np.isclose(K[:, 1], 1.5)
        o = np.argsort(K[top, 0])
        gain = 0.5 * (top_rows(1.5, 2.5, 1.0 / 8, 1.2)[1] - 1.5) * trapezoid(psi[top][o], K[top, 0][o])
        assert gain > 0
        assert sg["remap_volume_change"] == pytest.approx(gain / (sg["volume_start"] - gain), rel=1e-9)
        assert sg["mass_error"] * sg["volume_start"] == pytest.approx(
            -sum(v for k, v in sg["grain_outflow"].items() if k != "since_t"), rel=1e-9, abs=1e-13)
        # case 3's balance on the time mean (--average): transient_stress.csv has the time term
        # T = ∫ρ ∂u/∂t at each snapshot, and with it the mean of this start-up transient closes
        # where H > 0.5 to 0.0034 (measured; the backward difference's O(dt) against the
        # solver's BDF2), against a reading that is off by 0.083 there; without T the single
        # snapshot at t = 0.6 leaves 0.04-0.17 per column (measured)
        p = subprocess.run([sys.executable, script, "--average", str(a), "0.3"], env=ENV,
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
        av = json.loads((a / "average.json").read_text())
        assert av["balance_snapshots"] == 3
        body = av["rheometry"]["balance"]["H_gt_0.5"]
        assert body["rms_residual"] < 0.005 and body["rms_total"] > 0.05
        # the contact points over the window, from history.csv, in the aligned frame
        hist = np.genfromtxt(a / "history.csv", delimiter=",", names=True)
        assert len(av["rheometry"]["balance"]["contact"]) >= 1
        assert np.all(np.abs(np.array(av["rheometry"]["balance"]["contact"])) < np.nanmax(np.abs(hist["xi_contact"])) + 1.0)
        st = np.genfromtxt(a / "transient_stress.csv", delimiter=",", names=True)
        assert np.allclose(np.unique(st["t"]), [0.3, 0.45, 0.6])
        p = run([], "--t-end", "0.6", "--start-from", str(b), "--out", str(c), "--nz", "10", check=False)
        lines = [ln for ln in p.stderr.strip().splitlines() if "front_twophase" in ln]
        assert p.returncode == 2 and "Traceback" not in p.stderr
        assert len(lines) == 1 and "error: nz = 10: valid range is 8" in lines[0]
    if ranks == 1 and interface == "levelset":
        # the flags not given are the run's own: --resume DIR --t-end T alone continues it
        p = subprocess.run([sys.executable, script, "--t-end", "0.6", "--resume", str(b), "--no-pictures"], env=ENV,
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
    else:
        run([], "--t-end", "0.6", "--resume", str(b))
    tol = 0.0 if ranks == 1 else 1e-6
    # transient_stress.csv (case 3's balance at each snapshot) is carried by the checkpoint too
    for name in ("front_profile.csv", "transient_profiles.csv", "transient_stress.csv"):
        x = np.genfromtxt(a / name, delimiter=",", skip_header=1)
        y = np.genfromtxt(b / name, delimiter=",", skip_header=1)
        assert x.shape == y.shape, name
        assert np.allclose(x, y, rtol=tol, atol=tol * np.nanmax(np.abs(x)), equal_nan=True), \
            where_differs(a / name, x, y)
    ha = np.genfromtxt(a / "history.csv", delimiter=",", names=True)
    hb = np.genfromtxt(b / "history.csv", delimiter=",", names=True)
    for k in ("t", "step", "dt", "halvings", "xi_tip", "n_contacts", "volume_defect", "q_max"):
        assert np.allclose(ha[k], hb[k], rtol=tol, atol=tol, equal_nan=True), k
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa["steps"] == sb["steps"] == 21 and sa["t"] == sb["t"]
    # the outflow by boundary is carried by the checkpoint: the resumed run's count is the
    # straight run's
    assert sa["mass_error"] == pytest.approx(sb["mass_error"], rel=1e-9, abs=1e-14)
    if interface == "conservative":
        assert sa["grain_outflow"]["since_t"] == sb["grain_outflow"]["since_t"] == 0.0
        for k in ("in", "top", "down", "bed"):
            assert sb["grain_outflow"][k] == pytest.approx(sa["grain_outflow"][k], rel=1e-9, abs=1e-14), k
    if interface == "conservative" and ranks == 1:
        # a resume at its own t takes no step and writes the outputs of the loaded state: the
        # diagnostics that read the advecting velocity read the state's (they read 0 before).
        # The inflow's incoming flux is the Dirichlet profile's, the same to round-off; the
        # contour's crossing is the end velocity's instead of the last step's start (O(dt))
        import shutil
        b0 = tmp_path / "b0"
        shutil.copytree(b, b0)
        run([], "--t-end", "0.6", "--resume", str(b0))
        s0 = json.loads((b0 / "summary.json").read_text())
        assert s0["steps"] == 21
        bb, b0b = sb["boundary_budget"], s0["boundary_budget"]
        assert bb["in_grain_in"] < -0.1 and b0b["in_grain_in"] == pytest.approx(bb["in_grain_in"], rel=1e-10)
        assert b0b["in_grain_out"] == pytest.approx(bb["in_grain_out"], rel=0.05)
        nb, nb0 = sb["normal_velocity_binned"]["max_away"], s0["normal_velocity_binned"]["max_away"]
        assert nb > 0 and nb0 == pytest.approx(nb, rel=0.2)
    # the snapshot between the resume point and the end is there (a resume without --snap once
    # fell back to the default times and left it out)
    tb = np.unique(np.genfromtxt(b / "transient_profiles.csv", delimiter=",", names=True)["t"])
    assert np.allclose(tb, [0.3, 0.45, 0.6])
    # a different setting is refused in one line
    p = run([], "--t-end", "0.9", "--resume", str(b), "--nz", "10", check=False)
    lines = [ln for ln in p.stderr.strip().splitlines() if "front_twophase" in ln]
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert len(lines) == 1 and "error: nz = 10: valid range is 8" in lines[0]
    # a checkpoint written before the Newton settings existed ran with exact Newton at 1e-10:
    # today's defaults given as flags are refused, naming the setting; without them the resume
    # takes the run's own (the old defaults)
    ck = json.loads((b / "checkpoint.json").read_text())
    for k in ("newton_rtol", "lag"):
        del ck["settings"][k]
    (b / "checkpoint.json").write_text(json.dumps(ck))
    p = run([], "--t-end", "0.9", "--resume", str(b), "--newton-rtol", "1e-6", check=False)
    assert p.returncode == 2 and "error: newton_rtol = 1e-06: valid range is 1e-10" in p.stderr
    run([], "--t-end", "0.9", "--resume", str(b))
    ck = json.loads((b / "checkpoint.json").read_text())
    assert ck["settings"]["newton_rtol"] == 1e-10 and ck["settings"]["lag"] == 1


def test_reinitialisation_can_leave_the_contact_corner_alone():
    # the same φ (doubled: not a distance) re-initialised with r = 0.5 and with r = 0: within r
    # of the bed's contact point φ is kept, elsewhere it is the r = 0 distance exactly
    from dataclasses import replace
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    r = 0.5
    s = TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
                         bed_refine=1, reinit_keep_contact=r)
    tp, t0 = TwoPhaseFront(case, s), TwoPhaseFront(case, replace(s, reinit_keep_contact=0.0))
    t0.initial_state()
    start = 2.0 * t0.phi.x.array
    cps = t0.contact_points()
    assert len(cps) == 1
    for f in (tp, t0):
        f.phi.x.array[:] = start
        f.reinitialise()
    X = tp.L.tabulate_dof_coordinates()
    near = np.hypot(X[:, 0] - cps[0], X[:, 1]) < r
    assert near.sum() >= 3
    assert np.array_equal(tp.phi.x.array[near], start[near])
    assert np.array_equal(tp.phi.x.array[~near], t0.phi.x.array[~near])
    assert not np.allclose(t0.phi.x.array[near], start[near])     # r = 0 does change them
    from continuum.errors import ParameterError
    with pytest.raises(ParameterError, match="reinit_keep_contact"):
        TwoPhaseSettings(reinit_keep_contact=-1.0)


def _march(options, steps=12):
    from continuum.fem.solver import SolverOptions  # noqa: F401  (the options' type)
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    s = TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
                         bed_refine=1, slip_zone=0.125)
    tp = TwoPhaseFront(case, s, options=options)
    tp.initial_state()
    dt, dt_prev, reps = 0.005, None, []
    for n in range(1, steps + 1):
        dt = min(1.2 * dt, 0.05) if n > 1 else dt
        reps.append(tp.step(dt, dt_prev, "bdf2" if n > 1 else "be"))
        tp.accept(dt, n)
        dt_prev = dt
    return tp, reps


def test_lagged_lu_gives_the_exact_newton_solution():
    # the same march, to the same tight tolerance, with a new LU every Newton iteration and
    # with one every 5 (GMRES on the last LU in between): the same states to the tolerance
    from continuum.fem.solver import SolverOptions
    exact, r1 = _march(SolverOptions(max_it=40, rtol=1e-10, lag=1))
    lagged, r5 = _march(SolverOptions(max_it=40, rtol=1e-10, lag=5))
    u1, u5 = exact.U.x.array, lagged.U.x.array
    assert np.abs(u5 - u1).max() < 1e-7 * np.abs(u1).max()
    assert np.abs(lagged.phi.x.array - exact.phi.x.array).max() < 1e-8
    assert all(r["converged"] and not r["exact_retry"] for r in r5)
    # the lagged iterations used the old LU: more than one GMRES iteration somewhere
    assert max(max(r["linear_iterations"]) for r in r5) > 1
    assert max(max(r["linear_iterations"]) for r in r1) == 1


def test_lagged_lu_falls_back_to_exact_newton_when_gmres_fails():
    # GMRES asked for 1e-14 in 60 iterations on an old LU fails; the solve is repeated from
    # its initial guess with exact Newton, which converges, and the report says so
    from continuum.fem.solver import SolverOptions
    exact, _ = _march(SolverOptions(max_it=40, rtol=1e-10, lag=1), steps=3)
    tp, reps = _march(SolverOptions(max_it=40, rtol=1e-10, lag=5, lag_ksp_rtol=1e-14), steps=3)
    assert all(r["converged"] for r in reps)
    retried = [r for r in reps if r["exact_retry"]]
    assert retried and all(r["lagged_attempt"]["reason"] == "DIVERGED_LINEAR_SOLVE" for r in retried)
    assert np.abs(tp.U.x.array - exact.U.x.array).max() < 1e-7 * np.abs(exact.U.x.array).max()
    with pytest.raises(ValueError, match="lag = 0"):
        SolverOptions(lag=0).petsc_options()
    with pytest.raises(ValueError, match="lag = 3"):
        SolverOptions(lag=3, linear="iterative").petsc_options()


def _synthetic_run(d, froude, times=(40.0, 60.0), amp=0.01):
    # the seed's alpha = 5/4 front at `froude` as snapshots with opposite waves (mean: the front)
    case = FrontCase(froude=froude, eps_gamma=1e-3, delta_p=1e-3)
    th = case.theory(1.25)
    xi = np.arange(-59.875, 25.0, 0.25)
    H = np.asarray(th.H_of_X(xi * th.slope_excess + float(th.X(0.5))))
    wave = amp * np.sin(2.0 * np.pi * xi / 3.0) * (H > 0.6)    # away from H = 1/2 (alignment)
    d.mkdir()
    with open(d / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n")
        for k, t in enumerate(times):
            for x, h, w in zip(xi, H, wave):
                f.write(f"{t},{x},{h + (-1) ** k * w},1.25\n")
    model = {"interface": "conservative", "cls_eps": 0.4, "slip_zone": 0.125, "slip_friction": 0.76,
             "air_escape": 5.0, "pressure": "discontinuous", "rho_ratio": 1e-3, "nz": 10}
    (d / "summary.json").write_text(json.dumps({"froude": case.froude_number, "steady": False,
                                                "settings": model}))
    return xi, H, np.abs(wave[H > 0.1]).max()


def test_window_contact_motion_in_the_run_and_aligned_frames(tmp_path):
    # the contact point advances at 0.03 in the run's frame while H = 1/2 drifts at 0.05: the toe
    # shortens the front at 0.02 per unit time; NaN rows (no contact) and rows outside the window
    # do not count; without history.csv, None
    from continuum.fem.twophase_run import window_contact_motion
    with open(tmp_path / "history.csv", "w") as f:
        f.write("t,xi_contact\n")
        for t in np.arange(0.0, 30.1, 1.0):
            f.write(f"{t},{'nan' if t == 15 else 5.0 + 0.03 * t + (3.0 if t > 20 else 0.0)}\n")
    avg = {"times": np.array([10.0, 20.0]), "drift": 0.05}
    m = window_contact_motion(str(tmp_path), avg)
    assert m["first"] == pytest.approx(5.3) and m["last"] == pytest.approx(5.6)
    assert m["rate"] == pytest.approx(0.03, rel=1e-9) and m["rate_aligned"] == pytest.approx(-0.02, rel=1e-6)
    assert window_contact_motion(str(tmp_path / "none"), avg) is None


def test_data_rescaled_model_includes_the_mist_return():
    # the mist's return is part of the model: a summary written before its keys existed ran
    # without it, so it differs from a run with it, and the label says which
    sys.path.insert(0, os.path.join(REPO, "validation"))
    from front_data_rescaled import contact_model, model_label
    base = {"interface": "conservative", "cls_eps": 0.4, "slip_zone": 0.125, "slip_friction": 0.76,
            "air_escape": 5.0, "pressure": "discontinuous", "rho_ratio": 1e-3}
    old = contact_model({"settings": base})
    off = contact_model({"settings": {**base, "mist_return": False, "mist_droplets": False, "mist_reach": None}})
    on = contact_model({"settings": {**base, "mist_return": True, "mist_droplets": True, "mist_reach": 1.0}})
    assert old == off != on and contact_model({}) is None
    assert model_label(off) == "Coulomb zone μ_b = 0.76, ε = 0.4 cell"
    assert model_label(on) == "Coulomb zone μ_b = 0.76, ε = 0.4 cell, mist and droplets returned within 1 h∞"
    assert model_label({**on, "mist_droplets": False, "mist_reach": None}).endswith(", mist returned")


def test_data_rescaled_figure_of_time_means(tmp_path):
    # two synthetic runs, Fr 0.5 and 2, each the alpha = 5/4 front plus opposite waves: each
    # mean is compared with its own Fr's fronts (RMS ~ 0 against 5/4); bad input in one line
    script = os.path.join(REPO, "validation", "front_data_rescaled.py")
    runs = {fr: _synthetic_run(tmp_path / f"fr{fr:g}", fr) for fr in (2.0, 0.5)}
    # Fr 2's contact point recedes at 0.02 h_inf per unit time (rows before the window ignored)
    with open(tmp_path / "fr2" / "history.csv", "w") as f:
        f.write("t,xi_contact\n")
        for t in np.arange(30.0, 60.1, 2.5):
            f.write(f"{t},{12.0 - 0.02 * (t - 40.0) + (5.0 if t < 40 else 0.0)}\n")
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, script, f"{tmp_path / 'fr2'}:30", f"{tmp_path / 'fr0.5'}:30",
                        "--out", str(out)], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads((out / "summary.json").read_text())
    frs = [r["froude"] for r in s["runs"]]
    assert frs == sorted(frs) and frs[0] == pytest.approx(0.5, rel=1e-3) and frs[1] == pytest.approx(2.0, rel=1e-3)
    for r in s["runs"]:
        c = r["comparison"]
        assert r["t_window"] == [40.0, 60.0] and r["snapshots"] == 2 and r["run_steady"] is False
        assert r["max_std_H"] == pytest.approx(runs[round(r["froude"], 1)][2], rel=1e-6)
        assert c["alpha_1.25"]["rms"] < 1e-3 and c["alpha_measured"]["rms"] < 1e-3
    # the synthetic fronts do not drift; the contact point's motion is Fr 2's, in both frames
    assert s["runs"][0]["contact_motion"] is None and abs(s["runs"][1]["drift"]) < 1e-9
    cm = s["runs"][1]["contact_motion"]
    assert cm["first"] == 12.0 and cm["last"] == pytest.approx(11.6, abs=1e-12)
    assert cm["rate"] == pytest.approx(-0.02, rel=1e-9) and cm["rate_aligned"] == pytest.approx(-0.02, rel=1e-6)
    assert "the contact point at -0.02 h_inf per unit time" in p.stdout
    # each run's mass error is carried (None: not in the synthetic summaries), warned above 0.1%
    assert [r["mass_error"] for r in s["runs"]] == [None, None] and "warning" not in p.stderr
    # alpha = 1 is further from the 5/4 front at Fr 2 than at Fr 0.5 (inertia, (alpha - 1) Fr^2)
    assert s["runs"][1]["comparison"]["alpha_1"]["rms"] > 3 * s["runs"][0]["comparison"]["alpha_1"]["rms"]
    # one contact model in both runs, said so; a run with another (free slip) is named
    assert s["one_model"] and s["runs"][0]["contact_model"]["slip_friction"] == 0.76
    assert "one contact model: Coulomb zone μ_b = 0.76, ε = 0.4 cell" in p.stdout
    f = tmp_path / "fr0.5" / "summary.json"
    f.write_text(f.read_text().replace('"slip_friction": 0.76', '"slip_friction": 0.0'))
    g = tmp_path / "fr2" / "summary.json"
    g.write_text(json.dumps({**json.loads(g.read_text()), "mass_error": -3.2e-3}))
    p = subprocess.run([sys.executable, script, f"{tmp_path / 'fr2'}:30", f"{tmp_path / 'fr0.5'}:30",
                        "--out", str(out)], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and not json.loads((out / "summary.json").read_text())["one_model"]
    assert json.loads((out / "summary.json").read_text())["runs"][1]["mass_error"] == -3.2e-3
    assert "warning: Fr 2.00: the run's grain volume changed by -0.0032 (> 0.001)" in p.stderr
    assert "contact models differ: Fr 0.50 free-slip zone, ε = 0.4 cell; Fr 2.00 Coulomb zone" in p.stdout
    d = np.genfromtxt(out / "fronts.csv", delimiter=",", names=True)
    assert d.size == sum(len(x) for x, _, _ in runs.values())
    for fr, (xi, H, _) in runs.items():
        sel = np.isclose(d["fr"], fr, rtol=1e-3)
        assert np.allclose(d["h_mean"][sel], H, atol=1e-7)
    for f in ("fronts.png", "alpha.png"):
        assert (out / f).stat().st_size > 10_000
    p = subprocess.run([sys.executable, script, f"{tmp_path / 'fr2'}:70"], env=ENV,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1].startswith("front_data_rescaled: error: T_MIN = 70")
    # runs or the stored ones, one of the two
    for extra in ([], [f"{tmp_path / 'fr2'}:30", "--from-checkpoints"]):
        p = subprocess.run([sys.executable, script, *extra], env=ENV, capture_output=True, text=True,
                           timeout=120)
        assert p.returncode == 2 and "Traceback" not in p.stderr
        assert "give RUN_DIR:T_MIN arguments or --from-checkpoints" in p.stderr


@pytest.fixture(scope="module")
def simulated_twophase(tmp_path_factory):
    # `continuum simulate` on a case file with a [twophase] table (the level set), t = 0.3:
    # (the output folder, the run's stdout)
    tmp = tmp_path_factory.mktemp("simulate")
    case = tmp / "tp.toml"
    case.write_text('[front]\ntheta_deg = 27.0\nfroude = 2.0\n[twophase]\ndx = 0.5\nnz = 8\n'
                    'length_up = 12.0\nlength_down = 10.0\nt_end = 0.3\nsnap = "0.3"\n'
                    'checkpoint_every = 0\nvolume_correction = false\n'
                    'refine_window = [2.0, 4.0]\ndx_window = 0.25\npressure = "discontinuous"\n'
                    'pictures = false\n')
    out = tmp / "out"
    p = subprocess.run([sys.executable, "-m", "continuum", "simulate", str(case), "--out", str(out),
                        "--theta", "28"], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    return out, p.stdout, p.stderr


def test_simulate_runs_a_twophase_case_file_with_physics_overrides(simulated_twophase, tmp_path):
    # `continuum simulate` on a case file with a [twophase] table: the two-phase driver, its
    # options from the table, the physics from [front] and the flags (--theta overrides 27)
    out, _, stderr = simulated_twophase
    case = tmp_path / "bad.toml"
    s = json.loads((out / "summary.json").read_text())
    assert s["physics"]["theta_deg"] == 28.0 and s["physics"]["mu0"] == 0.41
    assert s["settings"]["volume_correction"] is False and s["settings"]["nz"] == 8
    assert s["steps"] == 15 and s["t"] == pytest.approx(0.3)
    # a list is a flag's values; Q2-P1disc keeps the flow's mass cell by cell
    assert s["settings"]["refine_window"] == [2.0, 4.0] and s["settings"]["pressure"] == "discontinuous"
    assert s["divergence"]["cut_max"] < 1e-12 and s["divergence"]["rest_max"] < 1e-12
    rows = np.genfromtxt(out / "contour_un.csv", delimiter=",", names=True)
    assert len(rows) > 10 and np.all(np.diff(rows["xi"]) >= 0)
    assert np.abs(rows["un_over_c"]).max() == pytest.approx(s["last"]["un_max"], rel=1e-6)
    # the lengths are the contour's: the polyline's total length is at least the layer's ξ extent
    # between the inflow and the tip; the binned crossing (away from the contact point) is at
    # most the pointwise one
    assert np.all(rows["ds"] > 0) and rows["ds"].sum() > 12.0
    b = s["normal_velocity_binned"]
    assert 0.0 <= b["max_away"] <= s["last"]["un_max"] and b["width"] == 1.0
    # `steady`: the interface at rest, the column flux uniform, the grains kept; the issue's
    # literal four criteria (the contour's pointwise crossing too) are `steady_literal`
    crit = s["criteria"]
    assert set(crit) == {"interface_speed", "column_flux", "volume", "normal_velocity"}
    assert s["steady"] == (s["failure"] is None and crit["interface_speed"] and crit["column_flux"]
                           and crit["volume"])
    assert s["steady_literal"] == (s["steady"] and crit["normal_velocity"])
    assert "stationary" not in s
    # measured again from the checkpoint (`--crossing`): the same contour, the same numbers
    p = subprocess.run([sys.executable, os.path.join(REPO, "validation", "front_twophase.py"), "--crossing",
                        str(out)], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    x = json.loads((out / "crossing.json").read_text())
    assert x["t"] == pytest.approx(0.3) and x["pointwise"]["max"] == pytest.approx(s["last"]["un_max"], rel=1e-9)
    assert x["binned"]["1"]["max"] == pytest.approx(b["max_away"], rel=1e-9, abs=1e-15)
    # the same physics, built directly: the same depth (h_inf from Fr at 28°)
    ref = FrontCase(theta_deg=28.0, froude=2.0)
    # a 12 h_inf domain holds little of the Fr 2 front's tail: the run said so before it began,
    # with the seed's α = 5/4 front's H at the inflow (from the theory directly: its H = 1/2
    # point 12 h_inf ahead of the inflow, X = ξ (tan θ - μ0) in the theory's units)
    th = ref.theory(1.25)
    h_in = float(th.H_of_X(float(th.X(0.5)) - 12.0 * th.slope_excess))
    assert h_in < 0.99 and s["theory_H_at_inflow"] == pytest.approx(h_in, rel=1e-12)
    warn = [ln for ln in stderr.splitlines() if ln.startswith("warning: length_up = 12 h_inf")]
    assert len(warn) == 1 and f"H = {h_in:.3f} there (< 0.99)" in warn[0], stderr
    assert s["h_inf"] == pytest.approx(ref.h, rel=1e-12)
    assert s["froude"] == pytest.approx(2.0, rel=1e-9)
    for body, word in (('[front]\nfroude = 2.0\nnz = 3\n[twophase]\n', "[front] nz = 3"),
                       ('[front]\nfroude = 2.0\n[twophase]\nbogus = 1\n', "[twophase] bogus = 1"),
                       ('[front]\ntheta_deg = 40.0\n[twophase]\nt_end = 0.1\n', "theta = 40"),
                       ('[front]\nfroude = 2.0\n[twophase]\nnz = true\n', "[twophase] nz = True"),
                       ('[front]\nfroude = 2.0\n[twophase]\nrefine_window = [1.0]\n',
                        "refine_window = [1.0]: valid range is a list of 2 values"),
                       ('[front]\nfroude = 2.0\n[twophase]\nvolume_correction = 3\n',
                        "volume_correction = 3: valid range is true or false")):
        case.write_text(body)
        p = subprocess.run([sys.executable, "-m", "continuum", "simulate", str(case), "--out",
                            str(tmp_path / "bad")], env=ENV, capture_output=True, text=True, timeout=120)
        # (lines from the MPI runtime's hardware probe, e.g. hwloc in a chroot, are not ours)
        lines = [ln for ln in p.stderr.strip().splitlines() if "error" in ln]
        assert p.returncode == 2 and "Traceback" not in p.stderr
        assert len(lines) == 1 and word in lines[0], p.stderr


def test_snapshot_figures_show_the_lab_velocity_interface_and_the_head(tmp_path):
    # snapshots.png and tip.png (the run's, unless --no-pictures) from a synthetic layer: a
    # tanh front ending at ξ = 3 moving at c = 1 through a fixed grid; the head's window is
    # 5 h_inf behind to 1.5 ahead of the last wet column
    from matplotlib import image as mpimg

    from continuum.fem.twophase_run import _figure
    xg, zg = np.linspace(-10.0, 6.0, 65), np.linspace(0.0, 1.5, 25)
    X, Z = np.meshgrid(xg, zg)
    ph = np.tanh(8.0 * (np.minimum(1.0, 0.5 * (3.0 - X)) - Z))
    u = np.stack([np.where(ph > 0, 0.5 * Z - 1.0, -1.0), np.zeros_like(X)], axis=-1)
    _figure(str(tmp_path / "snapshots.png"), xg, zg, [(0.5, u, ph), (1.0, u, ph)], 1.0, " (test)")
    a, b = (mpimg.imread(tmp_path / n) for n in ("snapshots.png", "tip.png"))
    assert a.shape[0] > a.shape[1] / 3 and b.shape[1] > b.shape[0]      # two panels; one wide head
    assert np.ptp(a[..., :3]) > 0.5 and np.ptp(b[..., :3]) > 0.5        # not blank


def _simpson_rows(z, f):
    """Composite Simpson on profiles.csv's samples (an even number of equal intervals per mesh
    row): exact for the cubic ψ u within a row."""
    return float(np.sum((z[2::2] - z[:-2:2]) / 6.0 * (f[:-2:2] + 4.0 * f[1:-1:2] + f[2::2])))


def test_twophase_run_writes_fields_profiles_local_numbers_and_progress(simulated_twophase, tmp_path):
    # issue 4's outputs of the two-phase front (the level set at t = 0.3 from the seed's α = 1
    # front, θ = 28°, Fr = 2): fields for ParaView, u(z) at stations, the local Ī and Fr, the
    # estimated time left, the picture
    import importlib.util
    import xml.etree.ElementTree as ET

    from continuum.physics import bagnold
    out, stdout, _ = simulated_twophase
    s = json.loads((out / "summary.json").read_text())
    case = FrontCase(eps_gamma=1e-3, delta_p=1e-3, **s["physics"])
    sc, h, c, st = case.scales, case.h, s["c_nondim"], s["settings"]
    U = sc["velocity"]
    I_inf = bagnold.inertial_number_theta(case.rheo, case.theta)
    # progress: each row has the time left to t_end at the wall time per unit simulated time
    # since the march began (at most the whole wall time's rate: the start took some), 0 at t_end
    rows = [ln for ln in stdout.splitlines() if ln.startswith("t ")]
    assert rows and all(" eta_s " in ln for ln in rows)
    hist = np.genfromtxt(out / "history.csv", delimiter=",", names=True, ndmin=1)
    assert np.all(hist["eta_s"] > 0)
    assert np.all(hist["eta_s"] <= (0.3 - hist["t"]) * hist["wall"] / hist["t"] * (1 + 1e-6))
    assert s["last"]["eta_s"] == 0.0
    # the case file's `pictures = false` is --no-pictures: the run says how to make them, and
    # leaves out the streamline snapshots (matplotlib), not the figures of the numbers
    assert f"pictures: by `continuum inspect {out}`" in stdout
    assert not (out / "snapshots.png").exists() and not (out / "tip.png").exists()
    assert (out / "front_comparison.png").stat().st_size > 10000

    # the fields, in SI, read back from fields.pvd (and named in fields.xdmf)
    from continuum.io.inspect import load_fields     # (pyvista is imported there on use)
    g = load_fields(out) if importlib.util.find_spec("pyvista") else None
    names = {e.get("Name") for e in ET.parse(out / "fields.xdmf").getroot().iter("Attribute")}
    assert names == {"velocity", "velocity_front", "pressure", "psi", "phi", "I", "eta", "gamma_dot"}
    if g is not None:
        f = {k: np.asarray(g.point_data[k]) for k in g.point_data.keys()}
        assert set(f) == names
        X = np.asarray(g.points)
        assert g.bounds[:4] == pytest.approx((-12.0 * h, 10.0 * h, 0.0, 1.5 * h), abs=1e-12 * h)
        # the lab frame is the front's plus c
        du = f["velocity"] - f["velocity_front"]
        assert np.abs(du[:, 0] - c * U).max() < 1e-12 * c * U and np.abs(du[:, 1:]).max() == 0.0
        # on the bed farther than 1.5 ℓ into the grains (the no-slip penalty's full weight) the
        # lab-frame velocity vanishes, to the penalty's slip τ_b/β ~ sin θ/1e4 (measured 2.4e-5 c);
        # in the slip zone the grains slide (2.05 c at the contact point, measured)
        bed = np.abs(X[:, 1]) < 1e-9 * h
        no_slip = bed & (f["phi"] > 1.5 * st["slip_zone"] * h)
        assert no_slip.sum() > 20 and np.abs(f["velocity"][no_slip]).max() < 1e-3 * c * U
        assert np.abs(f["velocity"][bed & ~no_slip, 0]).max() > 0.1 * c * U
        # I and η are the momentum equation's: I = (d/h∞)|γ̇|_ε/sqrt(φ p₊) at every node, η = μ(I)
        # p₊/|γ̇|_ε in the grains (H(φ) = 1) and η_a in the light fluid (H = 0), to round-off
        p, gd, eta = f["pressure"] / sc["pressure"], f["gamma_dot"] / sc["strain_rate"], f["eta"] / sc["viscosity"]
        pp = 0.5 * (p + np.sqrt(p * p + case.delta_p ** 2))
        np.testing.assert_allclose(f["I"], case.d / h * gd / np.sqrt(case.phi * pp), rtol=1e-9)
        w = st["ls_width"] / st["nz"] * h
        grains, light = f["phi"] > 1.001 * w, f["phi"] < -1.001 * w
        assert grains.sum() > 100 and light.sum() > 100
        np.testing.assert_allclose(eta[grains], (case.rheo.mu(f["I"]) * pp / gd)[grains], rtol=1e-9)
        np.testing.assert_allclose(eta[light], st["eta_air"], rtol=1e-9)
        np.testing.assert_array_equal(f["psi"][grains], 1.0)
        np.testing.assert_array_equal(f["psi"][light], 0.0)

    # front_profile.csv: ξ and h in m, the local Ī and Fr of the column's lab-frame mean ū
    fp = np.genfromtxt(out / "front_profile.csv", delimiter=",", names=True)
    assert fp.dtype.names == ("xi", "h", "alpha", "q", "I_mean", "froude_local")
    assert fp["xi"][0] == pytest.approx(-11.75 * h) and fp["h"][0] == pytest.approx(0.9915 * h, rel=1e-3)
    # upstream the uniform flow's: the first column (0.25 h∞ from the inflow) stands in the tail
    # of this short domain at H = 0.9915, and Ī ∝ ū h^(-3/2): measured Ī +0.9%, Fr +5.8e-4
    assert fp["froude_local"][0] == pytest.approx(case.froude_number, rel=3e-3)
    assert fp["I_mean"][0] == pytest.approx(I_inf, rel=2e-2)
    # everywhere Ī h/Fr = Ī∞/Fr∞ = (5/2)(d/h∞)/sqrt(φ): the same ū and h in both (Eq. defI)
    wet = fp["h"] > 0.05 * h
    np.testing.assert_allclose(fp["I_mean"][wet] * fp["h"][wet] / h / fp["froude_local"][wet],
                               I_inf / case.froude_number, rtol=1e-9)
    assert fp["I_mean"][wet].max() > 3 * I_inf          # the head shears faster

    # profiles.csv: lab-frame u(z) and ψ(z) at columns along the front (SI)
    stations = s["profile_stations"]
    assert [x["name"] for x in stations] == ["upstream", "behind_10", "behind_4", "behind_2", "half", "head"]
    assert stations[0]["column"] == 0
    assert abs(fp["xi"][stations[4]["column"]] - s["xi_half_m"]) <= 0.25 * h     # the nearest column
    pr = np.genfromtxt(out / "profiles.csv", delimiter=",", names=True)
    assert pr.dtype.names == tuple(f"{n}_{k}" for k in range(6) for n in ("z", "u", "psi"))
    worst = 0.0
    for k, x in enumerate(stations):
        i = x["column"]
        assert x["xi_m"] == pytest.approx(fp["xi"][i], rel=1e-12)
        z, u, ps = pr[f"z_{k}"] / h, pr[f"u_{k}"] / U, pr[f"psi_{k}"]
        assert z[0] == 0.0 and z[-1] == pytest.approx(1.5, rel=1e-12)
        # its depth integrals are the column's: ∫ψ = h, ∫ψ u = the lab-frame flux q + c h, to the
        # quadratures' accuracy (H(φ(z)) is not a polynomial; Gauss in `columns`, Simpson here:
        # measured 1.2e-5 and 3.1e-5 at most, in the head)
        assert abs(_simpson_rows(z, ps) - fp["h"][i] / h) < 5e-5
        worst = max(worst, abs(_simpson_rows(z, ps * u) - (fp["q"][i] + c * fp["h"][i] / h)))
    assert worst < 1e-4
    # upstream: the inflow's Bagnold profile half a column in. Measured 0.38% of its surface speed
    # below z = 0.8 h∞ (the start's exact Bagnold flow after 0.3 time units in the tail of this
    # domain, H = 0.9915), 2.5% at z = h∞, where the interface's smoothing (w = h∞/8) takes over
    z, u = pr["z_0"] / h, pr["u_0"] / U
    ub = bagnold.velocity_profile(np.clip(z, 0.0, 1.0), 1.0, case.theta, case.d / h, case.rheo, case.phi, g=1.0)
    assert np.abs(u - ub)[z <= 0.8].max() < 1e-2 * ub.max()
    assert abs(u[0]) < 1e-3 * c                              # the no-slip bed
    zh, uh = pr["z_5"] / h, pr["u_5"] / U                    # the head: not the uniform flow
    assert np.abs(uh - ub)[zh <= 0.3].max() > 0.1 * ub.max()
    # their figures, and α, Ī, Fr along ξ (matplotlib)
    for name in ("front_profiles.png", "front_alpha.png", "front_rheometry.png"):
        assert (out / name).stat().st_size > 10000, name

    # the picture: the front coloured by the grains' I, the light fluid grey, streamlines
    if g is None:
        return
    p = subprocess.run([sys.executable, "-m", "continuum", "inspect", str(out), "--png-dir", str(tmp_path)],
                       env={k: v for k, v in ENV.items() if k != "DISPLAY"}, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    assert f"wrote {tmp_path / 'front_I_streamlines.png'}" in p.stdout
    # the summary's lines: the mass error over the run and where the grains went
    summ = json.loads((out / "summary.json").read_text())
    assert f"mass error = {summ['mass_error']}" in p.stdout
    if summ["grain_outflow"] is not None:
        assert f"grain volume out since t = 0.0: in {summ['grain_outflow']['in']:.3g}" in p.stdout
    import matplotlib.image as mpimg
    img = mpimg.imread(tmp_path / "front_I_streamlines.png")[..., :3]
    assert img.shape[0] > 400 and img.shape[1] > 1000 and np.std(img) > 0.05
    # the light fluid's grey, lit: (165, 163, 157); plasma's colours
    grey = (np.ptp(img, axis=2) < 0.05) & (img[..., 0] > 0.3) & (img[..., 0] < 0.9)
    coloured = np.ptp(img, axis=2) > 0.2
    assert 0.2 < grey.mean() < 0.8 and 0.2 < coloured.mean() < 0.8, (grey.mean(), coloured.mean())


@pytest.mark.mpi
@pytest.mark.skipif(MPIRUN is None, reason="no mpirun")
def test_twophase_outputs_two_ranks_equal_serial(tmp_path):
    # the conservative interface at t = 0.2 on 1 and 2 ranks: the same front_profile.csv (Ī and Fr
    # included) and profiles.csv, and the same continuous fields on the merged pieces
    import importlib.util
    script = os.path.join(REPO, "validation", "front_twophase.py")
    common = ["--dx", "0.5", "--nz", "8", "--length-up", "12", "--length-down", "10", "--snap", "0.2",
              "--t-end", "0.2", "--checkpoint-every", "0", "--interface", "conservative", "--no-pictures"]
    dirs = []
    for ranks, prefix in ((1, []), (2, [MPIRUN, "-n", "2"])):
        d = tmp_path / f"ranks{ranks}"
        p = subprocess.run([*prefix, sys.executable, script, *common, "--out", str(d)], env=ENV,
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
        dirs.append(d)
    a, b = dirs
    for name in ("front_profile.csv", "profiles.csv"):
        x, y = (np.genfromtxt(d / name, delimiter=",", names=True) for d in (a, b))
        assert x.dtype.names == y.dtype.names
        for k in x.dtype.names:       # measured 0 (front_profile, 12 digits) and 4e-14
            assert np.nanmax(np.abs(x[k] - y[k])) <= 1e-8 * np.nanmax(np.abs(x[k])), (name, k)
    # the conservative ψ is linear in z within a cell, u quadratic: Simpson is exact, and the
    # profiles' ∫ψ and ∫ψ u are `columns`' h and q + c h to round-off
    s = json.loads((a / "summary.json").read_text())
    case = FrontCase(eps_gamma=1e-3, delta_p=1e-3, **s["physics"])
    h, U, c = case.h, case.scales["velocity"], s["c_nondim"]
    fp = np.genfromtxt(a / "front_profile.csv", delimiter=",", names=True)
    pr = np.genfromtxt(a / "profiles.csv", delimiter=",", names=True)
    for x in s["profile_stations"]:
        k, i = x["k"], x["column"]
        z, u, ps = pr[f"z_{k}"] / h, pr[f"u_{k}"] / U, pr[f"psi_{k}"]
        assert abs(_simpson_rows(z, ps) - fp["h"][i] / h) < 1e-10
        assert abs(_simpson_rows(z, ps * u) - (fp["q"][i] + c * fp["h"][i] / h)) < 1e-10
    hb = np.genfromtxt(b / "history.csv", delimiter=",", names=True, ndmin=1)
    assert np.all(hb["eta_s"] >= 0)
    if importlib.util.find_spec("pyvista") is None:
        return
    from continuum.io.inspect import load_fields
    ga, gb = load_fields(a), load_fields(b)
    assert ga.n_points == gb.n_points
    order = [np.lexsort(np.round(np.asarray(g.points)[:, :2] / h, 9).T) for g in (ga, gb)]
    assert np.allclose(np.asarray(ga.points)[order[0]], np.asarray(gb.points)[order[1]], rtol=0, atol=1e-12 * h)
    # (p, I, η, γ̇ are discontinuous across cells: their nodal values are one cell's, which
    # depends on the partition)
    for k in ("velocity", "velocity_front", "psi", "phi"):
        va, vb = (np.asarray(g.point_data[k])[o] for g, o in zip((ga, gb), order))
        assert np.abs(va - vb).max() <= 1e-8 * np.abs(va).max(), k


def test_forced_inflow_brings_the_modulated_flux():
    # `inflow_wave`: the inflow's lab-frame velocity times 1 + a sin(ω t), ψ's inflow (z < 1)
    # kept. In the front's frame the steady inflow's net grain flux is ū - c = 0; the forced one
    # brings a sin(ω t) ū more, step by step at the new time level (the implicit BC). The grains
    # the two runs took in by the inflow differ by Σ dt a sin(ω t_n+1) ū: measured 1.2e-3 below
    # it, the light fluid's outflow above z = 1 carrying ψ's tail (ψ = 0.12 at z = 1.125 there),
    # which the forced surface changes (0.8% of the instantaneous difference at t = 0.34; the
    # grains' facets alone give it to 1e-3, ψ̂ < 1 in their outflowing rows 1.2e-4)
    a, w = 0.05, 6.0
    tp0, _, _ = _front(0.0, t_end=0.3, slip_zone=0.125, slip_friction=0.0, interface="conservative")
    tp1, _, _ = _front(0.0, t_end=0.3, slip_zone=0.125, slip_friction=0.0, interface="conservative",
                       inflow_wave=((a, w),))
    assert tp1.inflow_factor(0.25) == pytest.approx(1.0 + a * math.sin(w * 0.25), abs=1e-15)
    # the steps of both runs (the same dt sequence: _front's)
    dt, t, expect = 0.005, 0.0, 0.0
    n = 0
    while t < 0.3:
        n += 1
        dt = min(1.2 * dt, 0.05) if n > 1 else dt
        t += dt
        expect += dt * a * math.sin(w * t) * tp1.c
    assert expect > 2e-3                      # the forcing's volume is not small
    gained = tp0.V_out["in"] - tp1.V_out["in"]        # V_out: what left
    assert gained == pytest.approx(expect, rel=2e-3)
    # the mass error takes the forcing's volume off (the residual: that 1.2e-3 of it)
    assert abs(tp1.V_forced - expect) < 1e-4 * expect
    assert abs(tp1.mass_error() - tp0.mass_error()) < 3e-3 * expect / tp1.volume0
    # the other boundaries did not see it (the top's loss equal to 1e-4)
    assert tp1.V_out["top"] == pytest.approx(tp0.V_out["top"], rel=1e-3)
    # the Dirichlet data at the end: the Bagnold flux times the factor, minus c
    from dolfinx import fem
    from continuum.fem import compat
    # (each run's own measure: a form mixing two meshes fails in dolfinx 0.9)
    q = [tp.comm.allreduce(fem.assemble_scalar(compat.form((tp._uin[0] + tp.c) * tp.ds(tp.tags["in_grain"]))))
         for tp in (tp0, tp1)]
    assert q[1] / q[0] == pytest.approx(tp1.inflow_factor(tp1.t), rel=1e-12)
    assert q[0] == pytest.approx(tp0.c, rel=1e-3)


def test_conservative_column_budget_closes_and_its_flux_is_the_column_mean():
    # the step's equations tested with χ_i (1 up to ξ_i, falling to 0 over column i): storage +
    # boundary + advective + SUPG + compression = 0 per column to round-off (measured 1.6e-14), and
    # the advective piece is (1/Δξ) ∫ over the column of ψ̂ u_ξ, checked by an independent
    # quadrature (cell integrals of a DG0 test function, grouped by column)
    import ufl
    from dolfinx import fem
    from continuum.fem import compat
    tp, _, _ = _front(0.0, t_end=0.3, slip_zone=0.125, slip_friction=0.0, interface="conservative")
    b = tp.column_budget()
    scale = max(np.abs(b[k]).max() for k in ("storage", "advective", "boundary"))
    assert scale > 1e-2                     # the transient's fluxes are not small
    assert np.abs(b["closure"]).max() < 1e-12 * max(scale, 1.0)
    assert np.abs(b["compression"]).max() > 1e-4     # (C) carries grains across columns
    D0 = compat.discontinuous_space(tp.msh, 0)
    v0 = ufl.TestFunction(D0)
    mid = 0.5 * (tp.psi_t + tp.psi_n)
    cells = fem.assemble_vector(compat.form(mid * tp.u_ls[0] * v0 * ufl.dx(metadata={"quadrature_degree": 4})))
    xc = compat.discontinuous_space(tp.msh, 0).tabulate_dof_coordinates()[:, 0]
    col = np.searchsorted(tp.xs, xc) - 1
    per_col = np.bincount(col, weights=cells.array, minlength=len(tp.xs) - 1) / np.diff(tp.xs)
    assert np.abs(per_col - b["advective"]).max() < 1e-12


def test_compare_of_two_runs_at_common_times_and_at_their_last_snapshots(tmp_path):
    # synthetic transient_profiles.csv: H = 1 - ξ/4 (a, at t = 1, 2), and the same raised by
    # 0.01 at t = 2 and by 0.03 at t = 5 (b): at common times max ΔH = 0.01 (t = 2 only); --last
    # compares a's t = 2 with b's t = 5 (0.03)
    from continuum.fem.twophase_run import compare_transients
    xi = np.linspace(0.0, 4.0, 9)
    rows = {"a": [(1.0, 0.0), (2.0, 0.0)], "b": [(2.0, 0.01), (5.0, 0.03)]}
    for d, rs in rows.items():
        (tmp_path / d).mkdir()
        with open(tmp_path / d / "transient_profiles.csv", "w") as f:
            f.write("t,xi,h,alpha\n")
            for t, dh in rs:
                for x in xi:
                    f.write(f"{t},{x},{1.0 - x / 4.0 + dh},1.25\n")
    common = compare_transients(tmp_path / "a", tmp_path / "b")
    assert [r["t_a"] for r in common] == [2.0] and common[0]["max_dH"] == pytest.approx(0.01)
    last = compare_transients(tmp_path / "a", tmp_path / "b", last=True)
    assert len(last) == 1 and (last[0]["t_a"], last[0]["t_b"]) == (2.0, 5.0)
    assert last[0]["max_dH"] == pytest.approx(0.03) and last[0]["max_dalpha"] == 0.0
    # a run on finer columns over a shorter range (a refined mesh): interpolated onto a's
    # columns where it has them (H linear: exact), its tip from its own columns
    (tmp_path / "c").mkdir()
    with open(tmp_path / "c" / "transient_profiles.csv", "w") as f:
        f.write("t,xi,h,alpha\n")
        for x in np.linspace(0.25, 3.75, 57):
            f.write(f"2.0,{x},{1.0 - x / 4.0 + 0.02},1.2\n")
    fine = compare_transients(tmp_path / "a", tmp_path / "c")
    assert len(fine) == 1 and fine[0]["max_dH"] == pytest.approx(0.02, abs=1e-12)
    assert fine[0]["max_dalpha"] == pytest.approx(0.05, abs=1e-12)
    # aligned at H = 1/2: c is a's front moved on by 0.08 (H linear), the same shape
    al = compare_transients(tmp_path / "a", tmp_path / "c", align=True)
    assert al[0]["shift"] == pytest.approx(-0.08, abs=1e-12) and al[0]["max_dH"] < 1e-12


def test_contour_normal_velocity_is_the_flow_through_the_interface():
    # a flat ψ = 1/2 contour at z ≈ 1.03 under the advecting velocity (0.3, 0.2 + 0.1 ξ): the
    # normal is vertical, so |u·n| = 0.2 + 0.1 ξ, largest at the last segment's midpoint
    # (ξ = 0.75, 0.275); the tangential 0.3 does not count. With u = (0.3, 0) nothing crosses
    from continuum.physics.twophase import cls_profile
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_down=1.0, dx_front=0.25, nz=10, bed_refine=1,
                                              interface="conservative"), layer=True)
    z = tp.L.tabulate_dof_coordinates()[:, 1]
    tp.psi.x.array[:] = cls_profile(1.03 - z, 0.05)
    tp.c = 1.0
    tp.u_ls.interpolate(lambda x: np.vstack([0.3 + 0.0 * x[0], 0.2 + 0.1 * x[0]]))
    r = tp.contour_normal_velocity()
    assert r["max"] == pytest.approx(0.2 + 0.1 * 0.875, rel=1e-12) and r["xi"] == pytest.approx(0.875)
    assert abs(r["z"] - 1.03) < 5e-3 and r["max_away"] == r["max"]    # no contact point
    assert (r["xi_away"], r["z_away"]) == (r["xi"], r["z"])
    # signed, the normal out of the grains (+z here): every segment's u·n is +(0.2 + 0.1 ξ)
    P = tp.contour_normal_velocity(profile=True)["profile"]
    assert np.allclose(P[:, 2], 0.2 + 0.1 * P[:, 0], rtol=1e-12)
    tp.u_ls.interpolate(lambda x: np.vstack([0.3 + 0.0 * x[0], 0.0 * x[0]]))
    assert tp.contour_normal_velocity()["max"] < 1e-14


def test_args_of_checkpoint_take_the_runs_settings_old_defaults_and_overrides(tmp_path):
    # bench/bench_newton_start.py rebuilds a run from its checkpoint.json: the saved settings,
    # the old defaults for settings added after the checkpoint (slip_ramp here), then overrides
    from continuum.fem.twophase_run import args_of_checkpoint, build_parser, run_settings, settings_from_args
    a = build_parser().parse_args(["--froude", "3", "--eps", "1e-3", "--lag", "1",
                                   "--interface", "conservative"])
    saved = run_settings(a)
    assert saved["inflow_psi"] == "sharp"             # the default now
    del saved["slip_ramp"], saved["inflow_psi"]
    (tmp_path / "checkpoint.json").write_text(json.dumps({"settings": saved}))
    b = args_of_checkpoint(str(tmp_path), {"eps": 1e-2})
    assert (b.froude, b.lag, b.interface, b.slip_ramp, b.eps) == (3.0, 1, "conservative", False, 1e-2)
    s = settings_from_args(b)
    # a run from before the sharp inflow continues with the inflow it had
    assert s.interface == "conservative" and s.slip_ramp is False and s.inflow_psi == "tanh"


def _run_script_json(tmp_path, name, text, ranks, *args):
    """Write ``text`` to tmp_path/name, run it on ``ranks`` ranks, return its last JSON line
    (PETSc may print its unused-options warning after it, on DOLFINx 0.9)."""
    assert ranks == 1 or MPIRUN is not None, "mpirun is missing: scripts/setup installs openmpi-bin"
    script = tmp_path / name
    script.write_text(text)
    prefix = [MPIRUN, "-n", str(ranks)] if ranks > 1 else []
    p = subprocess.run(prefix + [sys.executable, str(script), *args], env=ENV,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads([ln for ln in p.stdout.strip().splitlines() if ln.startswith("{")][-1])


REMAP_SCRIPT = """
import json, sys
import numpy as np
from mpi4py import MPI
from continuum.front_case import FrontCase
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
out = sys.argv[1]
case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
def bilinear(X, k):
    x, z = X[:, 0], X[:, 1]
    return np.stack([1.0 + 0.1 * k + (0.03 + 0.01 * j) * x - (0.4 + 0.1 * k) * z + 0.02 * (j + 1) * x * z
                     for j in range(2)], axis=1)
def fill(tp):
    groups, arrays = tp._checkpoint_groups()
    for name, V, m in groups:
        X = V.tabulate_dof_coordinates()[: len(m)]
        for k, (field, arr) in enumerate(sorted(arrays[name].items())):
            arr[m] = bilinear(X, k)[:, : m.shape[1]]
def error(tp, x_min=-np.inf):
    groups, arrays = tp._checkpoint_groups()
    err = 0.0
    for name, V, m in groups:
        X = V.tabulate_dof_coordinates()[: len(m)].copy()
        X[:, 0] = np.maximum(X[:, 0], x_min)      # upstream of x_min: the old inflow column's values
        for k, (field, arr) in enumerate(sorted(arrays[name].items())):
            err = max(err, float(np.abs(arr[m] - bilinear(X, k)[:, : m.shape[1]]).max()))
    return tp.comm.allreduce(err, op=MPI.MAX)
kw = dict(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8, interface="conservative",
          pressure="continuous")     # every field on the tensor grid (Q2-P1disc's: the next test)
a = TwoPhaseFront(case, TwoPhaseSettings(bed_refine=1, **kw))
a.initial_state()
fill(a)
a.V_target = a.volume()
a.save_checkpoint(out, {"loop": {}})
kw["length_down"] = 4.0
b = TwoPhaseFront(case, TwoPhaseSettings(bed_refine=3, bed_growth=1.2, refine_window=(1.0, 3.0), dx_window=0.125,
                                         **kw))
dz = np.diff(b.zs)
assert np.all(dz[1:] / dz[:-1] <= 1.2 + 1e-9) and np.isclose(dz[-1], 1.0 / 8)
b.load_checkpoint(out, remap=True)
# a longer upstream domain: refused, unless extend_upstream continues the inflow column
from continuum.errors import ParameterError
c = TwoPhaseFront(case, TwoPhaseSettings(bed_refine=1, **dict(kw, length_up=16.0)))
try:
    c.load_checkpoint(out, remap=True)
    refused = False
except ParameterError:
    refused = True
c.load_checkpoint(out, remap=True, extend_upstream=True)
err_ext = error(c, x_min=a.xs[0])
# a taller domain (graded rows above z = 1.5): refused, unless extend_top fills the new rows with
# light fluid (ψ = 0, φ = -phi_cap) under the old top row's velocity and pressure
e = TwoPhaseFront(case, TwoPhaseSettings(bed_refine=1, height=2.5, top_growth=1.2, **kw))
try:
    e.load_checkpoint(out, remap=True)
    refused_top = False
except ParameterError:
    refused_top = True
e.load_checkpoint(out, remap=True, extend_top=True)
def error_top(tp, z_top):
    groups, arrays = tp._checkpoint_groups()
    err = 0.0
    for name, V, m in groups:
        X = V.tabulate_dof_coordinates()[: len(m)].copy()
        above = X[:, 1] > z_top + 1e-9
        X[:, 1] = np.minimum(X[:, 1], z_top)
        for k, (field, arr) in enumerate(sorted(arrays[name].items())):
            want = bilinear(X, k)[:, : m.shape[1]]
            if name == "L":
                want[above] = -tp.s.phi_cap if field.startswith("phi") else 0.0
            err = max(err, float(np.abs(arr[m] - want).max()))
    return tp.comm.allreduce(err, op=MPI.MAX)
err_top = error_top(e, 1.5)
if b.comm.rank == 0:
    def exact(tp):    # ∫∫ ψ over the domain, ψ = bilinear(k = 2)[0] = 1.2 + 0.03 x - 0.6 z + 0.02 x z
        x0, x1, Z = tp.xs[0], tp.xs[-1], tp.zs[-1]
        return ((1.2 * (x1 - x0) + 0.015 * (x1**2 - x0**2)) * Z
                + (-0.6 * (x1 - x0) + 0.01 * (x1**2 - x0**2)) * Z**2 / 2)
    print(json.dumps({"error": error(b), "cells": [len(a.xs), len(b.xs), len(a.zs), len(b.zs)],
                      "refused": refused, "error_extended": err_ext, "x0": [a.xs[0], c.xs[0]],
                      "refused_top": refused_top, "error_top": err_top, "top_rows": np.diff(e.zs).tolist(),
                      "exact_change": exact(b) / exact(a) - 1.0,
                      "volume_change": b.remap_volume_change, "target": b.V_target, "volume": b.volume(),
                      "u_equal": bool(np.array_equal(b.U.x.array, b.U_n.x.array))}))
else:
    error(b), b.volume()
"""


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_remap_interpolates_a_checkpoint_onto_a_refined_mesh_exactly_for_bilinear_fields(tmp_path, ranks):
    # every field of the checkpoint (the BDF2 velocity and pressure levels, φ, ψ) set to a
    # bilinear function, which the tensor-grid interpolation reproduces exactly on a mesh with a
    # refined window, split and graded bed rows and a shorter domain; the grain integrals ∫ψ on both are
    # the exact ones of their domains (the bookkeeping restarts from the new one)
    r = _run_script_json(tmp_path, "remap.py", REMAP_SCRIPT, ranks, str(tmp_path))
    na, nb, za, zb = r["cells"]
    assert nb > na and zb > za                   # the remap is onto a different, finer mesh
    # exact up to the checkpoint's keys, coordinates rounded to 9 decimals: |∇f| 5e-10 per axis
    assert r["error"] < 2e-9
    assert r["volume_change"] == pytest.approx(r["exact_change"], abs=1e-10)
    assert r["target"] == pytest.approx(r["volume"], rel=1e-14)
    assert r["u_equal"]
    # 4 h∞ further upstream: the old inflow column's values continued there, bilinear inside
    assert r["refused"] and r["x0"] == [-12.0, -16.0] and r["error_extended"] < 2e-9
    # 1 h∞ taller: the rows below z = 1.5 kept (1/8), five graded ones above (<= 1.2 each), the
    # new layer light fluid under the old top row's velocity
    dz = np.array(r["top_rows"])
    assert np.allclose(dz[:12], 1.0 / 8) and len(dz) == 12 + 5 and np.isclose(dz.sum(), 2.5)
    assert np.all(dz[1:] / dz[:-1] <= 1.2 + 1e-9) and np.all(dz[12:] > 1.0 / 8)
    assert r["refused_top"] and r["error_top"] < 2e-9


def test_refine_window_and_remap_are_checked(tmp_path):
    from continuum.errors import ParameterError
    for kw, name in (({"refine_window": (-50.0, 1.0)}, "refine_window"),
                     ({"refine_window": (2.0, 1.0)}, "refine_window"),
                     ({"refine_window": (1.0, 2.0), "dx_window": 0.5}, "dx_window"),
                     ({"bed_growth": 1.0}, "bed_growth"),
                     ({"top_growth": 1.2}, "height"),          # the default height: nothing to grade
                     ({"top_growth": 2.5, "height": 3.0}, "top_growth")):
        with pytest.raises(ParameterError, match=name):
            TwoPhaseSettings(**kw)
    from continuum.fem.twophase_run import build_parser, run_settings, start_from_error
    saved = run_settings(build_parser().parse_args(["--length-down", "10"]))
    (tmp_path / "checkpoint.json").write_text(json.dumps({"settings": saved}))
    a = build_parser().parse_args(["--start-from", str(tmp_path), "--length-down", "10", "--bed-refine", "4"])
    assert start_from_error(a).startswith("bed_refine = 4: valid range is 2")
    a.remap = True
    assert start_from_error(a) is None
    a.length_down = 30.0
    assert start_from_error(a).startswith("length_down = 30.0: valid range is (0, 10.0]")
    a.length_down, a.froude = 10.0, 1.0
    assert start_from_error(a).startswith("froude = 1.0: valid range is 2.0")
    # a taller domain: a remap (the new rows are filled with light fluid), not a plain start
    a.froude, a.bed_refine, a.height, a.top_growth = 2.0, 2, 2.5, 1.2
    assert start_from_error(a) is None
    a.remap = False
    assert start_from_error(a).startswith("height = 2.5: valid range is 1.5")


@pytest.mark.parametrize("ranks, sig", [(1, "SIGTERM"), pytest.param(2, "SIGUSR1", marks=pytest.mark.mpi),
                                        pytest.param(2, "SIGINT", marks=pytest.mark.mpi)])
def test_an_interrupted_run_finishes_its_step_and_writes_the_checkpoint(tmp_path, ranks, sig):
    # SIGINT to mpirun reaches the ranks as SIGTERM, then SIGKILL after OpenMPI's
    # odls_base_sigkill_timeout (1 s by default: a step is longer, and the final checkpoint was
    # lost at Fr 3); SIGUSR1 is forwarded as it is. Either way the run stops after its step,
    # writes the checkpoint and the summary of that state, and exits 1. Open MPI 5's prterun
    # (Debian 13) kills the ranks on SIGINT at once, whatever odls_base_sigkill_timeout says
    # (measured; README): there the test checks that documented behaviour instead
    import signal
    assert ranks == 1 or MPIRUN is not None, "mpirun is missing: scripts/setup installs openmpi-bin"
    grace = True
    if sig == "SIGINT":
        grace = "Open MPI) 4." in subprocess.run([MPIRUN, "--version"], capture_output=True, text=True).stdout
    script = os.path.join(REPO, "validation", "front_twophase.py")
    cmd = [sys.executable, script, "--dx", "0.5", "--nz", "8", "--length-up", "12", "--length-down", "10",
           "--snap", "100", "--t-end", "100", "--checkpoint-every", "0", "--out", str(tmp_path), "--no-pictures"]
    # (a test step takes < 1 s; mpirun waits twice the timeout before it exits)
    env = {**ENV, "OMPI_MCA_odls_base_sigkill_timeout": "5"} if sig == "SIGINT" else ENV
    p = subprocess.Popen(([MPIRUN, "-n", str(ranks)] if ranks > 1 else []) + cmd, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        for line in p.stdout:                 # the first progress row: the run is stepping
            if line.startswith("t "):
                break
        p.send_signal(getattr(signal, sig))
        out, err = p.communicate(timeout=300)
    finally:                                  # a stuck run must not outlive the test
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    if not grace:
        assert p.returncode != 0 and not (tmp_path / "summary.json").exists()
        return
    assert p.returncode == 1, err[-2000:]
    summ = json.loads((tmp_path / "summary.json").read_text())
    ck = json.loads((tmp_path / "checkpoint.json").read_text())
    assert summ["failure"].startswith(f"interrupted ({'SIGTERM' if sig == 'SIGINT' else sig})")
    assert ck["front"]["t"] == summ["t"] and ck["loop"]["n"] == summ["steps"] >= 10
    assert ck["ranks"] == ranks and 0 < summ["t"] < 100
    # the fields of the state it stopped at (SI time: t h∞/sqrt(g h∞)), for ParaView
    import xml.etree.ElementTree as ET
    t_si = FrontCase(eps_gamma=1e-3, delta_p=1e-3, **summ["physics"]).scales["time"] * summ["t"]
    times = {float(e.get("Value")) for e in ET.parse(tmp_path / "fields.xdmf").getroot().iter("Time")}
    assert len(times) == 1 and times.pop() == pytest.approx(t_si, rel=1e-12)
    assert (tmp_path / "fields.pvd").is_file() and (tmp_path / "profiles.csv").is_file()


def _initial_budget(nz, inflow_psi):
    # the conservative front's initial state advected by its initial velocity (ψ_n = ψ)
    case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5,
                                              nz=nz, interface="conservative", inflow_psi=inflow_psi))
    tp.initial_state()
    tp.u_ls.interpolate(tp.U.sub(0))
    tp.psi_n.x.array[:] = tp.psi.x.array
    return tp, tp.boundary_budget()


def test_boundary_budget_splits_the_transports_boundary_flux():
    # the budget by boundary and direction sums to the transport's own boundary flux, grains
    # leave upstream along the bed (the bed moves at -c) and enter above it, and with the
    # interface's tanh profile as the inflow value the light fluid's part of the inflow
    # brings in ψ's tail above z = 1
    tp, b = _initial_budget(8, "tanh")
    assert sum(b.values()) == pytest.approx(tp.transport_flux(), abs=1e-14)
    assert b["in_grain_out"] > 0.05 and b["in_grain_in"] < -0.05 and b["in_air_in"] < -1e-3
    assert b["bed_out"] == 0.0 and b["down_in"] == 0.0


def test_grains_carried_out_through_the_top_are_a_mass_error_not_a_closure_defect():
    # ψ lifted by a prescribed uniform upward flow leaves through the top: the transport's
    # bookkeeping closes (V_target follows its boundary flux), so the closure cannot see it; the
    # outflow by boundary locates it and mass_error (the volume's change from volume0: no
    # boundary but the inflow's edge may carry grains) reports it. The Fr 2 and Fr 3 fronts
    # lost 0.3% and 0.6% of their grains that way while their closure read 1e-13
    case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
    tp = TwoPhaseFront(case, TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5,
                                              nz=8, interface="conservative"))
    tp.initial_state()
    tp.set_flow(lambda x: np.vstack([0.0 * x[0], 0.5 + 0.0 * x[0]]))
    for n in range(1, 41):
        tp.interface_step(0.05)
        tp.accept(0.05, n)
    out = tp.V_out
    assert set(out) == {"in", "top", "down", "bed"} and tp.V_out_since == 0.0
    assert out["top"] > 0.3 * tp.volume0      # lifted by 1 h∞: what was above z = 0.5 is out
    assert abs(out["in"]) < 1e-12 and abs(out["down"]) < 1e-12 and out["bed"] == 0.0
    assert sum(out.values()) == pytest.approx(tp.volume0 - tp.V_target, rel=1e-12)
    assert abs(tp.volume_defect) < 1e-12
    assert tp.mass_error() == pytest.approx(-out["top"] / tp.volume0, rel=1e-9)
    # a new count from a state (--start-from)
    tp.restart_volume_count()
    assert tp.mass_error() == 0.0 and tp.V_out == {} and tp.V_out_since == pytest.approx(2.0)


def test_the_mist_is_put_back_on_the_interface_volume_for_volume():
    # a blob of ψ = 0.3 ahead of the front, farther than phi_cap from the contour (the Fr 2
    # contact point's plume): return_mist removes it and adds its volume on the interface's band,
    # ∫ψ kept to round-off, no contour moved where ψ < 1/2 was removed, and the added part
    # δ 4ψ(1 - ψ) with δ = M / ∫4ψ(1 - ψ)
    case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
    s = TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
                         interface="conservative", mist_return=True)
    tp = TwoPhaseFront(case, s)
    tp.initial_state()
    V0 = tp.volume()
    X = tp.L.tabulate_dof_coordinates()
    far = tp.phi.x.array <= -s.phi_cap + 1e-9
    blob = far & (np.hypot(X[:, 0] - 5.0, X[:, 1] - 0.6) < 0.4)
    assert blob.sum() >= 4
    # on these coarse cells (0.5 h∞ along ξ) the contact's tanh tail reaches the far nodes next
    # to the tip: the initial state's own far part, by a separate assembly
    import ufl
    from dolfinx import fem as dfem
    own = dfem.Function(tp.L)
    own.x.array[:] = np.where(far, tp.psi.x.array, 0.0)
    M0 = dfem.assemble_scalar(dfem.form(own * ufl.dx(domain=tp.msh, metadata={"quadrature_degree": 4})))
    assert 0.0 < M0 < 0.02
    tp.psi.x.array[blob] = 0.3
    V1 = tp.volume()
    before = tp.psi.x.array.copy()
    M = tp.return_mist()
    assert M == pytest.approx(V1 - V0 + M0, rel=1e-12)
    assert tp.volume() == pytest.approx(V1, rel=1e-14)
    after = tp.psi.x.array
    assert np.all(after[far] == 0.0)
    g = np.clip(4.0 * before * (1.0 - before), 0.0, None)
    G = float(np.sum(g[~far]))  # (a nodal sum: only the shape is checked here)
    changed = ~far & (g > 0)
    delta = float(np.median((after[changed] - before[changed]) / g[changed]))
    assert delta > 0 and np.abs(after[changed] - before[changed] - delta * g[changed]).max() < 1e-15
    assert np.all(after[~far & (g == 0)] == before[~far & (g == 0)]) and G > 0
    # it counts on a step (accept) and needs the conservative interface
    tp._pending_mist = M
    tp._pending_by = {}
    tp._pending_flux, tp._speed = 0.0, 0.0
    tp.accept(0.01, 1)
    assert tp.mist_returned == M
    from continuum.errors import ParameterError
    with pytest.raises(ParameterError, match="mist_return"):
        TwoPhaseSettings(mist_return=True)


def test_a_detached_droplet_is_put_back_with_mist_droplets():
    # a droplet of ψ = 0.9 in the light fluid above the front's body (its own ψ = 1/2 contour,
    # so φ > 0 in it: no distance threshold can call it mist; at Fr 2 the rising sheet carries
    # such droplets out by the top): with mist_droplets, return_mist removes it and puts its
    # volume back on the band, ∫ψ kept, and re-initialises φ, so the next flow step has no
    # droplet; without, it stays
    case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
    kw = dict(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
              interface="conservative", mist_return=True)
    res = {}
    for drops in (False, True):
        tp = TwoPhaseFront(case, TwoPhaseSettings(mist_droplets=drops, **kw))
        tp.initial_state()
        X = tp.L.tabulate_dof_coordinates()
        blob = np.hypot(X[:, 0] + 4.0, X[:, 1] - 1.3) < 0.3
        assert blob.sum() >= 4
        tp.psi.x.array[blob] = 0.9
        tp.reinitialise()
        assert np.all(tp.phi.x.array[blob] > 0)
        V1 = tp.volume()
        M = tp.return_mist()
        assert tp.volume() == pytest.approx(V1, rel=1e-14)
        res[drops] = (tp, M, blob)
    tp, M, blob = res[True]
    assert np.all(tp.psi.x.array[blob] == 0.0) and np.all(tp.phi.x.array[blob] < 0)
    # the droplet's part: its ∫ψ over the nodes that were not far mist already
    assert tp._pending_droplets > 0.5 * 0.9 * 0.25 and M >= tp._pending_droplets
    keep, M_keep, blob = res[False]
    # (the kept droplet is on the band: it takes its share δ 4ψ(1 - ψ) of the far mist)
    assert np.all((keep.psi.x.array[blob] >= 0.9) & (keep.psi.x.array[blob] < 0.91))
    assert keep._pending_droplets == 0.0 and np.all(keep.phi.x.array[blob] > 0)
    assert M - M_keep == pytest.approx(tp._pending_droplets, rel=1e-9)
    from continuum.errors import ParameterError
    with pytest.raises(ParameterError, match="mist_droplets"):
        TwoPhaseSettings(interface="conservative", mist_droplets=True)


MIST_REACH_SCRIPT = """
import json
import numpy as np
from mpi4py import MPI
from continuum.front_case import FrontCase
from continuum.fem.twophase import TwoPhaseFront, TwoPhaseSettings
case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
s = TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0, dx_front=0.5, nz=8,
                     interface="conservative", mist_return=True, mist_reach=1.0)
tp = TwoPhaseFront(case, s)
tp.initial_state()
X = tp.L.tabulate_dof_coordinates()
far = tp.phi.x.array <= -s.phi_cap + 1e-9
tp.psi.x.array[far] = 0.0                # no other mist: the blob's return alone
blob = far & (np.hypot(X[:, 0] + 3.0, X[:, 1] - 1.5) < 1.01)     # on the top row, 1.5 h∞ wide
tp.psi.x.array[blob] = 0.3
V1, before = tp.volume(), tp.psi.x.array.copy()
M = tp.return_mist()
V2 = tp.volume()
gained = tp.psi.x.array - before
comm = tp.comm
xb = comm.allgather(X[blob, 0])
xb = np.concatenate(xb)
reach = (X[:, 0] >= xb.min() - 1.0 - 1e-9) & (X[:, 0] <= xb.max() + 1.0 + 1e-9)
out = {"M": M, "rel": V2 / V1 - 1.0, "blob_nodes": comm.allreduce(int(blob.sum())),
       "blob_gain": comm.allreduce(float(np.abs(gained[blob] + 0.3).max(initial=0.0)), op=MPI.MAX),
       "outside": comm.allreduce(float(np.abs(gained[~reach & ~blob]).max(initial=0.0)), op=MPI.MAX),
       "inside": comm.allreduce(float(gained[reach & ~blob].max(initial=0.0)), op=MPI.MAX)}
if comm.rank == 0:
    print(json.dumps(out))
"""


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_the_mist_goes_back_near_where_it_was_with_mist_reach(tmp_path, ranks):
    # a blob of ψ = 0.3 in the light fluid above the body (the initial state's own far mist
    # cleared) with mist_reach = 1: its volume goes back on the band of the columns within 1 h∞
    # of it only, ∫ψ kept to round-off, the same on 2 ranks (the columns' sums are reduced)
    r = _run_script_json(tmp_path, "reach.py", MIST_REACH_SCRIPT, ranks)
    assert r["blob_nodes"] >= 4 and r["M"] > 0 and abs(r["rel"]) < 1e-14
    assert r["blob_gain"] == 0.0 and r["outside"] == 0.0 and r["inside"] > 0
    from continuum.errors import ParameterError
    with pytest.raises(ParameterError, match="mist_reach"):
        TwoPhaseSettings(interface="conservative", mist_reach=1.0)


def test_level_set_volume_bookkeeping_takes_the_inflow_grains_below_z_1():
    # the level set's V_target follows ∫ H(φ) u·n except on the inflow, where with the sharp
    # value it is ∫_0^1 u·n: with the Dirichlet Bagnold profile exactly -Σ Simpson(u_B - c)
    # over the rows below z = 1 (the Q2 interpolant's integral), i.e. the Bagnold net flux, 0,
    # to the interpolation error. With H(φ) the tails above and below z = 1 count (initial
    # state at Fr 2: 2.9e-3 against 4.3e-5; 8.4e-3 on the main job's last state, measured)
    case = FrontCase(froude=2.0, eps_gamma=1e-3, delta_p=1e-3)
    flux = {}
    for mode in ("sharp", "tanh"):
        tp = TwoPhaseFront(case, TwoPhaseSettings(length_up=12.0, length_down=6.0, refine_up=6.0,
                                                  dx_front=0.5, nz=8, inflow_psi=mode))
        tp.initial_state()
        flux[mode] = tp.boundary_flux()
    z = tp.zs[tp.zs <= 1.0 + 1e-12]
    a, b = z[:-1], z[1:]
    simpson = (b - a) / 6.0 * (tp.bagnold_u(a) + 4.0 * tp.bagnold_u(0.5 * (a + b)) + tp.bagnold_u(b))
    assert flux["sharp"] == pytest.approx(-simpson.sum(), abs=1e-13)
    assert abs(flux["sharp"]) < 1e-4 and flux["tanh"] > 2e-3


def test_sharp_inflow_brings_the_bagnold_flux():
    # with the sharp inflow value (1 below z = 1, 0 above) the grains carried in are the
    # Bagnold inflow's, ∫(u_B - c)⁺ dz by quadrature of the exact profile, to the Q2
    # interpolation error of u (second order: 1.0e-3 at nz = 8, 2.4e-4 at 16, measured), and
    # none through the light fluid; the tanh value misses it by 13% and 6.5% (its tail below
    # z = 1, where the grains enter)
    from scipy.integrate import quad
    from scipy.optimize import brentq
    err = {}
    for nz in (8, 16):
        for mode in ("sharp", "tanh"):
            tp, b = _initial_budget(nz, mode)
            f = lambda z: float(tp.bagnold_u(np.array([z]))[0])   # noqa: E731
            exact_in = -quad(f, brentq(f, 1e-6, 1.0), 1.0)[0]
            err[nz, mode] = abs(b["in_grain_in"] / exact_in - 1.0)
            if mode == "sharp":
                assert b["in_air_in"] == 0.0
    assert err[8, "sharp"] < 1.5e-3 and err[8, "sharp"] / err[16, "sharp"] > 3.5
    assert err[8, "tanh"] > 0.1 and err[16, "tanh"] > 0.05

def test_end_state_label_names_the_failed_criteria():
    from continuum.fem.twophase_run import state_suffix
    crit = {"interface_speed": True, "column_flux": True, "volume": True, "normal_velocity": True}
    assert state_suffix({"steady": True, "criteria": crit, "failure": None}) == ""
    # the contour's crossing is not a criterion of `steady` (the scheme's floor): a steady state
    # whose contour is crossed at 0.12 c has no label
    crit["normal_velocity"] = False
    assert state_suffix({"steady": True, "criteria": crit, "failure": None, "last": {"un_max": 0.1159}}) == ""
    crit["column_flux"] = False       # at rest, but the column flux not uniform: not steady
    assert state_suffix({"steady": False, "criteria": crit, "failure": None, "last": {"un_max": 0.1159}}) == \
        " (at rest, not steady: column flux)"
    crit["volume"] = False
    assert state_suffix({"steady": False, "criteria": crit, "failure": None}) == \
        " (at rest, not steady: column flux, volume)"
    crit["column_flux"] = crit["volume"] = True
    crit["interface_speed"] = False
    assert state_suffix({"steady": False, "criteria": crit, "failure": None}) == " (transient, not a steady state)"
    crit["interface_speed"] = True
    assert state_suffix({"steady": False, "criteria": crit, "failure": "interrupted (SIGTERM)"}) == \
        " (transient, not a steady state)"
    assert state_suffix({"steady": False, "criteria": crit, "failure": "t = 1.2, step 9: the flow bursts"}) == \
        " (failed run's last state, not a steady state)"


def test_a_run_that_fails_keeps_its_last_state_and_says_why(tmp_path):
    # the burst guard at 1e-6 c stops the march after its first step (the seed's α = 1 front
    # moves at once): exit code 1, the summary says when and why, not steady, and the state
    # reached is kept (fields for ParaView, the end snapshot, the profiles; the figures' titles
    # say "failed run's last state": `state_suffix`); no checkpoint is written from a failed state
    case = tmp_path / "tp.toml"
    case.write_text('[front]\nfroude = 2.0\n[twophase]\ndx = 0.5\nnz = 8\nlength_up = 12.0\n'
                    'length_down = 10.0\nt_end = 0.3\nsnap = "0.3"\ncheckpoint_every = 0\n'
                    'pictures = false\nmax_speed = 1e-6\n')
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "continuum", "simulate", str(case), "--out", str(out)],
                       env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 1, p.stderr[-2000:]
    assert "Traceback" not in p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["steps"] == 1 and s["steady"] is False and s["steady_literal"] is False
    assert s["failure"].startswith(f"t = {s['t']:.3f}, step 1: the interface moves at ")
    assert s["failure"].endswith("(> 1e-06 c): the flow bursts")
    assert 0.0 < s["t"] < 0.3
    assert (out / "fields.xdmf").is_file() and (out / "front_profile.csv").is_file()
    assert (out / "profiles.csv").is_file() and not (out / "checkpoint.json").exists()
    tr = np.genfromtxt(out / "transient_profiles.csv", delimiter=",", names=True)
    assert np.unique(tr["t"]) == pytest.approx([s["t"]], rel=1e-12)
    # and the terminal says it too (the run's last line)
    last = json.loads(p.stdout.strip().splitlines()[-1])
    assert last["failure"] == s["failure"] and last["steady"] is False


def test_discontinuous_pressure_conserves_the_flows_mass_cell_by_cell():
    # Q2-Q1 keeps ∫ q ∇·u = 0 for continuous q only: in the cells the contour crosses, where η
    # jumps by 1e3, the cell means of ∇·u are O(0.1-1) c/h∞ (measured here 0.32, and 0.22 in
    # the other cells; 0.8 on the Fr 0.5 front). With Q2-P1disc the constants are in the
    # pressure space, so every cell mean vanishes to round-off (3e-15); the contact point moves
    # by 0.016 over these first steps
    out = {}
    for pressure in ("continuous", "discontinuous"):
        tp, xb, pb = _front(0.0, t_end=0.2, slip_zone=0.125, interface="conservative", pressure=pressure)
        out[pressure] = (tp.cell_divergence(), tp.contact_points())
    cont, disc = out["continuous"][0], out["discontinuous"][0]
    assert cont["cut_max"] > 0.1 and cont["rest_max"] > 0.05
    assert disc["cut_max"] < 1e-12 and disc["rest_max"] < 1e-12
    assert len(out["discontinuous"][1]) == 1
    assert abs(out["discontinuous"][1][0] - out["continuous"][1][0]) < 0.1


def test_remap_onto_a_discontinuous_pressure_interpolates_it_and_a_resume_keeps_it(tmp_path):
    # a continuous checkpoint whose pressure levels are linear fields, remapped onto the same mesh
    # with Q2-P1disc: the velocity and interface exactly, the pressure exactly too (linear fields
    # are in P1disc); a discontinuous checkpoint resumes on its own space exactly, and a remap
    # back to Q2-Q1 leaves the pressure to Newton (0), the velocity exact
    from continuum.fem.probes import Probe
    case = FrontCase(froude=0.5, eps_gamma=1e-3, delta_p=1e-3)
    kw = dict(length_up=6.0, length_down=3.0, refine_up=3.0, dx_front=0.5, nz=8, bed_refine=1,
              interface="conservative")
    a = TwoPhaseFront(case, TwoPhaseSettings(pressure="continuous", **kw))
    a.initial_state()
    Vp, m = a.W.sub(1).collapse()
    X = Vp.tabulate_dof_coordinates()[:len(m)]
    a.U_n.x.array[m] = 1.0 + 0.03 * X[:, 0] - 0.4 * X[:, 1]
    a.U_nm1.x.array[m] = 2.0 - 0.1 * X[:, 0]
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a.save_checkpoint(tmp_path / "a", {"loop": {}})
    b = TwoPhaseFront(case, TwoPhaseSettings(pressure="discontinuous", **kw))
    b.load_checkpoint(tmp_path / "a", remap=True)
    pts = np.array([[-5.3, 0.17], [-1.1, 0.93], [0.2, 1.31], [2.7, 0.05]])
    for f, exact in ((b.U_n, 1.0 + 0.03 * pts[:, 0] - 0.4 * pts[:, 1]), (b.U_nm1, 2.0 - 0.1 * pts[:, 0])):
        assert np.abs(np.ravel(Probe(b.msh, pts)(f.sub(1).collapse())) - exact).max() < 1e-12
    ua, ub = (np.asarray(Probe(t.msh, pts)(t.U_n.sub(0).collapse())) for t in (a, b))
    assert np.abs(ua - ub).max() < 1e-12
    assert np.array_equal(a.psi.x.array, b.psi.x.array) or np.abs(a.psi.x.array - b.psi.x.array).max() < 1e-12
    # a part left by an earlier checkpoint on more ranks goes (a resume on fewer ranks)
    np.savez(tmp_path / "b" / "checkpoint.3.npz", stale=np.zeros(1))
    b.save_checkpoint(tmp_path / "b", {"loop": {}})
    assert sorted(f.name for f in (tmp_path / "b").glob("*.npz")) == ["checkpoint.0.npz"]
    c = TwoPhaseFront(case, TwoPhaseSettings(pressure="discontinuous", **kw))
    c.load_checkpoint(tmp_path / "b")
    assert np.array_equal(c.U_n.x.array, b.U_n.x.array) and np.array_equal(c.U_nm1.x.array, b.U_nm1.x.array)
    d = TwoPhaseFront(case, TwoPhaseSettings(pressure="continuous", **kw))
    d.load_checkpoint(tmp_path / "b", remap=True)
    Vd, md = d.W.sub(1).collapse()
    assert np.all(d.U_n.x.array[md] == 0.0)
    ud = np.asarray(Probe(d.msh, pts)(d.U_n.sub(0).collapse()))
    assert np.abs(ud - ua).max() < 1e-12


def test_cell_divergence_measures_the_defect_from_the_air_escapes_intended_divergence():
    # with air escape, light fluid marked as trapped under grains is given ∇·u = D = -k (1 - H):
    # the cell means of ∇·u there are D's, by design (0.4-0.85 c/h∞ in the Fr 1 and 3 logs of
    # the fourteenth session); the defect ∇·u - D still vanishes cell by cell with Q2-P1disc
    import ufl
    from dolfinx import fem
    from continuum.fem import compat
    tp, _, _ = _front(0.0, t_end=0.05, slip_zone=0.125, interface="conservative",
                      pressure="discontinuous", air_escape=5.0)
    X = tp.L.tabulate_dof_coordinates()
    light = (tp.psi.x.array < 0.5) & (X[:, 1] < 0.3) & (X[:, 0] < 4.5)   # ahead of the tip (3.1)
    assert light.sum() > 5
    tp.trapped.x.array[:] = light.astype(float)
    report = tp.solver.solve()
    assert report["converged"]
    u = ufl.split(tp.U)[0]
    raw = fem.assemble_scalar(compat.form(ufl.div(u) * tp.trapped * ufl.dx))
    assert raw < -1e-3 * tp.c
    d = tp.cell_divergence()
    assert d["cut_max"] < 1e-10 and d["rest_max"] < 1e-10


def test_budget_summary_leaves_the_contact_zone_out_of_its_away_flux():
    # the diffuse contact point's own creep sets the contact columns' flux (docs/front.md): the
    # diagnostic takes the wet columns farther than the radius from every contact point
    from continuum.fem.twophase_run import budget_summary
    xi = np.linspace(0.0, 6.0, 25)
    h = np.where(xi < 5.1, 1.0 - xi / 6.0, 0.0)
    flux = np.where(np.abs(xi - 5.0) < 0.3, 4.8e-4, 1e-5 * np.sin(xi))
    flux[xi > 5.1] = 9.0          # dry columns never count
    flux[np.argmin(np.abs(xi - 2.0))] = -2.6e-4
    b = {k: np.zeros_like(xi) for k in ("closure", "compression", "supg", "storage")}
    b.update(xi=xi, flux=flux)
    out = budget_summary(b, {"h": h}, contact_points=[5.05], radius=0.5)
    a = out["away_from_contact"]
    assert a["flux_max_abs"] == pytest.approx(2.6e-4) and a["xi"] == pytest.approx(2.0) and a["radius"] == 0.5
    assert "away_from_contact" in budget_summary(b, {"h": h})      # no contact point: every wet column
    assert budget_summary(b, {"h": h})["away_from_contact"]["flux_max_abs"] == pytest.approx(4.8e-4)


@pytest.mark.parametrize("fr", [0.5, 2.0])
def test_front_rheometry_of_a_dry_bed_front_recovers_the_imposed_law(fr, tmp_path):
    """Case 3 on the dry-bed fronts: the seed's depth-averaged front with α = 1 (5/4), read
    with α = 1 (5/4) or with its own α(ξ), gives back μ(I) to the ODE's accuracy (measured:
    9e-8 and 2.4e-7 RMS at Fr 0.5); read with the other α it is off by the (α − 1) Fr² term
    (0.035-0.039 RMS at Fr 0.5)."""
    from continuum.fem.twophase_run import front_rheometry_of, rheometry_figure
    case = FrontCase(froude=fr, eps_gamma=1e-3, delta_p=1e-3)
    for alpha, other in ((1.0, "alpha_1.25"), (1.25, "alpha_1")):
        th = case.theory(alpha)
        X, H = th.profile(0.01 if th.has_tail else 0.0, 0.99, 2000)
        x = X / th.slope_excess
        r = front_rheometry_of(x, H, np.full_like(x, alpha), case)
        own = "alpha_1" if alpha == 1.0 else "alpha_1.25"
        assert r[own]["rms_mu_error"] < 1e-5 and r["alpha_local"]["rms_mu_error"] < 1e-5
        assert r[own]["n"] > 100 and r[own]["I_range"][0] < r[own]["I_range"][1]
        # the wrong α: the (α − 1) Fr² h∞/h h' term, larger at the larger Fr
        assert r[other]["rms_mu_error"] > (0.02 if fr == 0.5 else 0.1)
    # the balance's split, fed the seed's own front as an exact depth-averaged state (weight 1,
    # hydrostatic S, A the reading's inertia, τ_b = μ(Ī) h cos θ at I_bed = Ī): every part and
    # the residual vanish to the ODE's accuracy
    from continuum.physics.bagnold import mean_velocity
    from continuum.physics.travelling import front_rheometry
    th = case.theory(1.25)
    X, H = th.profile(0.01 if th.has_tail else 0.0, 0.99, 2000)
    x = X / th.slope_excess
    o = np.argsort(x)
    x, H = x[o], H[o]
    c = mean_velocity(1.0, case.theta, case.d / case.h, case.rheo, case.phi, g=1.0)
    I, _ = front_rheometry(x, H, 1.25, 0.0, c, case.theta, case.d / case.h, case.phi)
    I = np.r_[I[0], I, I[-1]]
    ct = math.cos(case.theta)
    stress = {"h_grains": H, "S": 0.5 * ct * H**2, "S_hydrostatic": 0.5 * ct * H**2,
              "A": np.gradient(1.25 * H * c * c, x) - c * c * np.gradient(H, x), "m1": c * H,
              "m2": 1.25 * H * c * c, "tau_b": case.rheo.mu(I) * H * ct, "p_bed": H * ct, "I_bed": I,
              "weight": 1.0, "c": c}
    r = front_rheometry_of(x[::-1], H[::-1], np.full_like(x, 1.25), case, stress={
        k: (v[::-1] if np.ndim(v) else v) for k, v in stress.items()})      # any order of columns
    b = r["balance"]["band"]
    assert b["columns"] > 100
    for k, v in b.items():
        assert k == "columns" or abs(v) < 1e-5, (k, v)
    # no contact point given: the bands away from one are the bands
    assert r["balance"]["band_away"] == b and r["balance"]["contact"] == []
    # a point force in τ_b at a contact point (ξ = x_c): the column balance fails there and
    # only there; the bands away from it (CONTACT_RADIUS) leave out exactly the columns near it
    from continuum.fem.twophase_run import CONTACT_RADIUS
    inner = (H > 0.1) & (H < 0.95)
    xc = float(x[inner][len(x[inner]) // 2])
    spiked = {**stress, "tau_b": stress["tau_b"] + np.where(np.abs(x - xc) < 0.1, 1.0, 0.0),
              "contact": [xc]}
    r2 = front_rheometry_of(x, H, np.full_like(x, 1.25), case, stress=spiked)
    near = int(np.sum(inner[1:-1] & (np.abs(x[1:-1] - xc) < CONTACT_RADIUS)))
    assert r2["balance"]["band"]["rms_residual"] > 0.1
    assert r2["balance"]["band_away"]["columns"] == r2["balance"]["band"]["columns"] - near > 0
    assert r2["balance"]["band_away"]["rms_residual"] < 1e-5
    # a column the contour wets but with no grains (light fluid under a detached sheet,
    # h_grains = 0): left out of the bands, without a division warning
    import warnings
    j = int(np.flatnonzero(inner)[len(np.flatnonzero(inner)) // 3])
    holed = {**stress, "h_grains": np.where(np.arange(x.size) == j, 0.0, stress["h_grains"])}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r3 = front_rheometry_of(x, H, np.full_like(x, 1.25), case, stress=holed)
    assert r3["balance"]["band"]["columns"] == b["columns"] - 1
    rheometry_figure(tmp_path / "r.png", r, case, "test")
    assert (tmp_path / "r.png").stat().st_size > 1000


def test_the_stored_steady_fr05_front_resumes_to_its_documented_figure(tmp_path):
    # validation/checkpoints/fr05 (the steady Fr 0.5 front of front_fr05_stationary.toml, t = 200)
    # loads in today's code and, resumed at its own t, writes its outputs; its mean over
    # t = 105-200 is Fig. data_rescaled's Fr 0.5 (docs/front.md: 0.0214 / 0.0454 from α = 1 / 5/4,
    # 8.40 h∞ long), computed from the stored snapshots: the same numbers to round-off
    import shutil
    run = tmp_path / "fr05"
    shutil.copytree(os.path.join(REPO, "validation", "checkpoints", "fr05"), run)
    script = os.path.join(REPO, "validation", "front_twophase.py")
    p = subprocess.run([sys.executable, script, "--resume", str(run), "--t-end", "200", "--no-pictures"],
                       env=ENV, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads((run / "summary.json").read_text())
    assert s["t"] == 200.0 and s["dofs"] == 58098 and s["steady"] is True and s["failure"] is None
    p = subprocess.run([sys.executable, script, "--average", str(run), "100"], env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    m = json.loads((run / "average.json").read_text())
    assert m["times"] == [105.0, 120.0, 135.0, 150.0, 165.0, 180.0, 190.0, 200.0]
    assert m["alpha_1"]["rms"] == pytest.approx(0.0214208, rel=1e-5)
    assert m["alpha_1.25"]["rms"] == pytest.approx(0.0453986, rel=1e-5)
    assert m["alpha_1"]["front_length_sim"] == pytest.approx(8.39717, rel=1e-5)
    assert abs(m["drift"]) < 1e-4          # a steady front stands in its frame
