"""Controller blocks: PID, LQR, any LTI controller and the team's own flight code, each with an activation window.

Every controller reads the navigation estimate and writes a roll, pitch and
yaw :class:`~gncsim.gnc.messages.ControlCommand`; each type registers in
:data:`gncsim.gnc.registry.CONTROLLERS`.
"""

from .base import ControllerBlock
from .lqr import LQRController
from .lti import LTIController, discretise
from .pid import PIDController, PIDLoop
from .signals import SIGNALS, measure
from .user import UserController
from .window import ActivationWindow

__all__ = ["ActivationWindow", "ControllerBlock", "LQRController", "LTIController", "PIDController", "PIDLoop",
           "SIGNALS", "UserController", "discretise", "measure"]
