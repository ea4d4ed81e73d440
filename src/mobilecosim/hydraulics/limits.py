"""Accepted ranges of circuit inputs, in engineering units, without the kernels: a scenario or a study config
checks its values against them before numba is imported (the CLI reports a bad file in well under a second)."""

P_LS_MAX_BAR = 350.0  # accepted load pressure range of a steady point [0, 350] bar
PUMP_TORQUE_LIMIT_MAX_NM = 5000.0  # accepted torque-limiter setting (any setting above a pump's peak is 'off')
