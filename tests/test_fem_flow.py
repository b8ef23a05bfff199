"""The UFL pieces of the μ(I) forms against their numpy definitions (dolfinx, serial or MPI)."""
import math

import numpy as np
import pytest

dolfinx = pytest.importorskip("dolfinx")
import ufl  # noqa: E402
from dolfinx import fem, mesh  # noqa: E402
from mpi4py import MPI  # noqa: E402

from continuum.fem import compat, flow  # noqa: E402
from continuum.physics.rheology import SEED_FITS, make_rheology  # noqa: E402

pytestmark = pytest.mark.fem


@pytest.fixture(scope="module")
def unit_square():
    return mesh.create_unit_square(MPI.COMM_WORLD, 2, 2)


def _integral(msh, expr):
    f = compat.form(expr * ufl.dx(domain=msh, metadata={"quadrature_degree": 2}))
    return msh.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM)


@pytest.mark.parametrize("law", ["fractional", "exponential", "linear"])
def test_ufl_rheology_equals_numpy_law(unit_square, law):
    """μ(I) built with fem.Constant parameters equals the numpy law, and follows a change."""
    k = flow.FlowConstants.create(unit_square)
    I = compat.constant(unit_square, 0.0)
    mu = flow.ufl_rheology(law, k).mu(I)
    for rheo in (SEED_FITS[law], make_rheology(law, 0.3, 0.5, 0.2)):
        k.set_rheology(rheo)
        for Iv in (0.01, 0.15, 2.0):
            I.value = Iv
            assert _integral(unit_square, mu) == pytest.approx(float(rheo.mu(Iv)), rel=1e-13)


def test_regularisations(unit_square):
    """|γ̇|_ε = sqrt(2 D:D + ε²) for a simple shear, p₊ = (p + sqrt(p²+δ²))/2."""
    msh = unit_square
    x = ufl.SpatialCoordinate(msh)
    eps, delta = compat.constant(msh, 0.3), compat.constant(msh, 0.2)
    u = ufl.as_vector((2.0 * x[1], 0.0))            # du/dz = 2: |γ̇| = 2
    assert _integral(msh, flow.shear_rate(u, eps)) == pytest.approx(math.sqrt(4 + 0.09), 1e-13)
    for p in (-1.0, 0.0, 0.5):
        pp = _integral(msh, flow.positive_part(compat.constant(msh, p), delta))
        assert pp == pytest.approx(0.5 * (p + math.sqrt(p * p + 0.04)), rel=1e-13)
        assert pp > 0


def test_bdf2_coefficients_exact_for_quadratics():
    """Variable-step BDF2 differentiates t² exactly; BE is first order; steady is zero."""
    class C:  # stand-in for fem.Constant
        def __init__(self):
            self.value = None
    k = flow.FlowConstants(*(C() for _ in range(13)))
    for w in (0.5, 1.0, 1.7):
        dt, dt_prev, t = 0.1, 0.1 / w, 1.0
        k.set_step(dt, dt_prev, "bdf2")
        f = lambda s: 3 * s * s - s + 2  # noqa: E731
        approx = k.inv_dt.value * (k.a0.value * f(t) + k.a1.value * f(t - dt)
                                   + k.a2.value * f(t - dt - dt_prev))
        assert approx == pytest.approx(6 * t - 1, rel=1e-12)
    k.set_step(0.1, None, "bdf2")
    assert (k.a0.value, k.a1.value, k.a2.value) == (1.0, -1.0, 0.0)
    k.set_steady()
    assert k.inv_dt.value == 0.0


def test_compat_basics(unit_square):
    """The compat layer: Taylor–Hood sizes, constants read without float(), version guard."""
    msh = unit_square
    W = compat.taylor_hood_space(msh, 2)
    n = W.dofmap.index_map.size_global * W.dofmap.index_map_bs
    assert n == 2 * 25 + 9                       # P2 vector on 2x2 squares (5x5 nodes) + P1
    c = compat.constant(msh, 2)
    assert compat.constant_value(c) == 2.0
    assert compat.DOLFINX_VERSION < (0, 10)
    assert compat.cell_name(msh) == "triangle"
    assert np.asarray(compat.interpolation_points(compat.scalar_space(msh, 1))).shape[1] == 2
