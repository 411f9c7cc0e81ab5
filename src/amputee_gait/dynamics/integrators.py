"""The integrators a walk can be simulated with, and the largest step each was tested at.

Light on purpose (no numba, no Pinocchio): the command line lists the choices
and checks ``--dt`` before any kernel is compiled.
"""

LINEARLY_IMPLICIT = "linearly_implicit"
RK4 = "rk4"
INTEGRATORS = (LINEARLY_IMPLICIT, RK4)
# The largest step meeting each integrator's accuracy test (tests/test_integrator_accuracy.py,
# tests/test_simulation_physics.py); a larger step is refused.
LARGEST_TESTED_STEP_S = {LINEARLY_IMPLICIT: 2e-3, RK4: 5e-4}
