"""Case 2 (coarse): start from rest with BDF2 to the steady Bagnold flow; final state = case 1."""
import math

import numpy as np
import pytest

pytest.importorskip("dolfinx")
from continuum.cases import BagnoldCase  # noqa: E402
from continuum.fem.layer import BagnoldLayer  # noqa: E402

pytestmark = pytest.mark.fem


def test_start_from_rest_reaches_case1():
    lay = BagnoldLayer(BagnoldCase(nz=8))
    lay.solve_steady()
    U_ss = lay.U.x.array.copy()
    err_ss = lay.errors()["profile_rel_L2"]
    dist = []
    hist = lay.run_transient(t_end=2000.0, dt=0.05, scheme="bdf2", dt_max=4.0, growth=1.05,
                             steady_tol=1e-10,  # ε = 1e-6 throughout: no start-up schedule
                             callback=lambda t, L: dist.append(
                                 math.sqrt(L.norm2(L.U.x.array - U_ss) / L.norm2(U_ss))))
    assert hist["reached_steady"] and hist["t"][-1] < 2000.0
    assert dist[0] == pytest.approx(1.0, abs=0.05)           # rest: far from the flow
    assert dist[-1] < 1e-7                                  # final state = case 1
    assert lay.errors()["profile_rel_L2"] == pytest.approx(err_ss, rel=1e-4)
    assert float(lay.k.eps_gamma.value) == lay.case.eps_gamma
    assert hist["retries"] == 0
    # late approach: monotone, exponential decay (constant rate within 20 %)
    d = np.array(dist)
    t = np.array(hist["t"])
    late = (d < 1e-3) & (d > 1e-8)
    assert np.all(np.diff(d[late]) < 0)
    rates = -np.diff(np.log(d[late])) / np.diff(t[late])
    assert np.std(rates) < 0.2 * np.mean(rates)
