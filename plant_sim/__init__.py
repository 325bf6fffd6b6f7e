"""The plant: a non-linear 3-D vehicle (chassis, four knuckles, four wheels) with TMeasy tyres, run in real time.

Configuration (params, scenario, derived, layout) imports no compiler; the compiled kernels (model, integrator,
tmeasy, driver, actuators, simulate, sensors) get numba through `common.jit`.
"""
