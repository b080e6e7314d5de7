"""Reference system models for the SBMPO core: unicycle, Ackermann car, double integrator.

Each offers ``propagate`` (one control, ``(k+1, n)``), ``propagate_batch`` (all ``b`` controls of
an expansion at once, ``(b, k+1, n)``) and ``states_valid``.
"""

from locopower.planning.models.ackermann import AckermannCar
from locopower.planning.models.double_integrator import DoubleIntegrator
from locopower.planning.models.unicycle import Unicycle, wrap_angle

__all__ = ["AckermannCar", "DoubleIntegrator", "Unicycle", "wrap_angle"]
