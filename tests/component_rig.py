"""Small rigs for the component tests (tests/unit/test_components_*.py): a fixed-step implicit Euler with Newton
iterations on the components' own Jacobian entries, a stiff scipy reference, and central differences."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def _ie_step(fun_jac, x, h, scale, newton_tol, max_iter):
    """One implicit Euler step by Newton; None if it does not converge."""
    eye = np.eye(x.size)
    z = x.copy()
    for _ in range(max_iter):
        f, J = fun_jac(z)
        dz = np.linalg.solve(eye - h * J, -(z - x - h * f))
        z = z + dz
        if np.all(np.abs(dz) <= newton_tol * (np.abs(z) + scale)):
            return z
    return None


def implicit_euler(fun_jac, x0, t_end, h, scale, newton_tol=1e-12, max_iter=20, max_split=6):
    """Fixed-step implicit Euler x_{n+1} = x_n + h f(x_{n+1}); each step solved by Newton with the analytic
    Jacobian of ``fun_jac(x) -> (f, J)``. Returns (t, X) with X[i] the state at t[i]. Newton has converged when
    every |step| is below newton_tol (|x| + scale) (scale: each state's typical size). A step whose Newton
    iteration does not converge within max_iter (at a switch of a non-smooth element: a stop contact) is taken
    as 2, 4, ... sub-steps, as the circuit kernel re-steps; failing at 2**max_split sub-steps raises (a badly
    wrong Jacobian shows here; a slightly wrong one only slows Newton down). The number of split steps is
    returned as the third value."""
    n = int(round(t_end / h))
    x = np.array(x0, float)
    X = np.empty((n + 1, x.size))
    X[0] = x
    scale = np.asarray(scale, float)
    splits = 0
    for k in range(n):
        z = _ie_step(fun_jac, x, h, scale, newton_tol, max_iter)
        m = 1
        while z is None:
            m *= 2
            if m > 2**max_split:
                raise AssertionError(f"Newton did not converge at step {k} in {m // 2} sub-steps")
            z = x
            for _ in range(m):
                z = _ie_step(fun_jac, z, h / m, scale, newton_tol, max_iter)
                if z is None:
                    break
        splits += m > 1
        x = z
        X[k + 1] = x
    return np.arange(n + 1) * h, X, splits


def stiff_reference(fun, x0, t_end, t_eval, rtol=1e-10, atol=None, method="Radau"):
    """scipy solve_ivp (Radau by default, its own finite-difference Jacobian) at tight tolerances."""
    t_eval = np.minimum(np.asarray(t_eval, float), t_end)
    sol = solve_ivp(
        lambda t, x: fun(x),
        (0.0, t_end),
        np.asarray(x0, float),
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=atol if atol is not None else 1e-12,
    )
    assert sol.success, sol.message
    return sol.y.T


def central_differences(fn, args, i, scale):
    """(fn(args + e_i scale) - fn(args - e_i scale)) / (2 scale) for a function returning a tuple (as array)."""
    a = list(args)
    b = list(args)
    a[i] += scale
    b[i] -= scale
    return (np.array(fn(*a)) - np.array(fn(*b))) / (2.0 * scale)
