"""Navigation: pre-flight alignment on the pad and the error-state EKF (paper section VI).

:class:`PadAlignment` levels the IMU from the averaged accelerometer and finds the heading
from the compensated magnetometer (eq. (26)) over the pad time; :class:`ErrorStateEkf`
starts from it and fuses the IMU with GPS, barometer and magnetometer, N filters at once.
``navigation: {type: ekf}`` builds both (:func:`gncsim.build.build_sensing`).
"""

from .alignment import AlignmentSolution, PadAlignment, triad
from .attitude import attitude_error, quat_multiply, rotation_vector_from_quat
from .ekf import ErrorStateEkf, MassProfile

__all__ = ["AlignmentSolution", "PadAlignment", "ErrorStateEkf", "MassProfile", "triad", "attitude_error",
           "quat_multiply", "rotation_vector_from_quat"]
