"""The compensator spool block (hydraulics/spool.py): its partial derivatives against central differences, the
metering geometry, and its parameter schema."""

import numpy as np
import pytest
from numba import njit

from mobilecosim.errors import ParameterError
from mobilecosim.hydraulics.spool import N_SPOOL, SpoolParams, spool_block

K_OR, DP_TR = 0.0337, 2e4
BASE = dict(
    area_m2=2e-5,
    mass_kg=0.02,
    spring_N_m=2e4,
    damping_Ns_m=4.0,
    setting_Pa=2e6,
    centre_m=3e-4,
    underlap_m=2e-5,
    width_PA_m=5e-4,
    width_AT_m=1e-3,
    stop_low_m=0.0,
    stop_high_m=1e-3,
    stop_stiffness_N_m=1e6,
    stop_damping_Ns_m=200.0,
)


@njit
def _eval(s, x, v, p_hi, p_lo, f_ext, pP, pA, pT):
    return spool_block(s, 0, x, v, p_hi, p_lo, f_ext, pP, pA, pT, K_OR, DP_TR)


def test_pack_layout_and_bad_stops():
    s = SpoolParams.from_values(BASE).pack()
    assert s.shape == (N_SPOOL,)
    with pytest.raises(ParameterError, match="bracket"):
        SpoolParams.from_values({**BASE, "centre_m": 2e-3}).pack()


def test_sits_at_its_metering_position_at_the_setting():
    s = SpoolParams.from_values(BASE).pack()
    dvdt = _eval(s, BASE["centre_m"], 0.0, 5e6 + BASE["setting_Pa"], 5e6, 0.0, 1e7, 4e6, 0.0)[0]
    assert abs(dvdt) < 1e-9
    # an external force moves the balance by f/k (a third use, e.g. a power limiter's lever force)
    f = 2.0
    x_new = BASE["centre_m"] + f / BASE["spring_N_m"]
    assert abs(_eval(s, x_new, 0.0, 5e6 + BASE["setting_Pa"], 5e6, f, 1e7, 4e6, 0.0)[0]) < 1e-6


def test_openings():
    s = SpoolParams.from_values(BASE).pack()
    u, xc = BASE["underlap_m"], BASE["centre_m"]
    r = _eval(s, xc, 0.0, 0.0, 0.0, 0.0, 1e7, 4e6, 0.0)
    assert r[4] > 0 and r[7] > 0  # both edges open by the underlap at the metering position
    r = _eval(s, xc - 2 * u, 0.0, 0.0, 0.0, 0.0, 1e7, 4e6, 0.0)
    assert r[4] == 0.0 and r[7] > 0  # P->A closed below the metering position
    r = _eval(s, xc + 2 * u, 0.0, 0.0, 0.0, 0.0, 1e7, 4e6, 0.0)
    assert r[4] > 0 and r[7] == 0.0  # A->T closed above it


@pytest.mark.parametrize("x", [-2e-5, 1e-4, 2.9e-4, 3.1e-4, 6e-4, 1.02e-3])
def test_partials_vs_central_differences(x):
    s = SpoolParams.from_values(BASE).pack()
    args = np.array([x, 0.03, 9e6, 7e6, 1.5, 1.2e7, 4e6, 3e5])
    scales = np.array([1e-9, 1e-6, 10.0, 10.0, 1e-3, 10.0, 10.0, 10.0])
    r0 = np.array(_eval(s, *args))

    def d(i, out):
        a, b = args.copy(), args.copy()
        a[i] += scales[i]
        b[i] -= scales[i]
        return (_eval(s, *a)[out] - _eval(s, *b)[out]) / (2 * scales[i])

    # acceleration: d/dx, d/dv, d/dp_hi, -d/dp_lo, d/df_ext = (d/dp_hi)/A
    assert r0[1] == pytest.approx(d(0, 0), rel=1e-6)
    assert r0[2] == pytest.approx(d(1, 0), rel=1e-6)
    assert r0[3] == pytest.approx(d(2, 0), rel=1e-6) and r0[3] == pytest.approx(-d(3, 0), rel=1e-6)
    assert r0[3] / BASE["area_m2"] == pytest.approx(d(4, 0), rel=1e-6)
    # P->A: d/dp_P = g, d/dp_A = -g, d/dx; A->T: d/dp_A = g, d/dp_T = -g, d/dx
    for q, g, dx, (iP, iA) in ((4, 5, 6, (5, 6)), (7, 8, 9, (6, 7))):
        assert r0[g] == pytest.approx(d(iP, q), rel=1e-5, abs=1e-20)
        assert -r0[g] == pytest.approx(d(iA, q), rel=1e-5, abs=1e-20)
        assert r0[dx] == pytest.approx(d(0, q), rel=1e-5, abs=1e-12)
