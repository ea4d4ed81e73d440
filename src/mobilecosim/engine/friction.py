"""Chen-Flynn friction mean effective pressure (Chen & Flynn 1965).

FMEP = A + B p_max + C Sp + D Sp^2      (SI here: A [Pa], B [-], C [Pa s/m], D [Pa s^2/m^2])
"""

from numba import njit

import mobilecosim.jit  # noqa: F401  (registers the package's numba cache locator before the kernels below)


@njit(cache=True, error_model="numpy")
def chen_flynn_fmep(p_max_Pa, sp_m_s, a_Pa, b_1, c_Pa_s_m, d_Pa_s2_m2):
    """Friction mean effective pressure [Pa] from peak cylinder pressure [Pa] and mean piston speed [m/s]."""
    return a_Pa + b_1 * p_max_Pa + c_Pa_s_m * sp_m_s + d_Pa_s2_m2 * sp_m_s * sp_m_s
