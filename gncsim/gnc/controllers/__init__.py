"""Controller blocks: PID, LQR, gain-scheduled feedback, any LTI controller and the team's own flight code, each with an activation window.

Every controller reads the navigation estimate and writes a roll, pitch and
yaw :class:`~gncsim.gnc.messages.ControlCommand`; each type registers in
:data:`gncsim.gnc.registry.CONTROLLERS`.
"""

from .base import ControllerBlock
from .lqr import LQRController
from .lti import LTIController, discretise
from .pid import PIDController, PIDLoop
from .schedule import GainSchedule, load_schedule, schedule_from_data
from .scheduled import AccumulatedVelocity, ScheduledController
from .signals import SIGNALS, measure
from .user import UserController
from .window import ActivationWindow

__all__ = ["AccumulatedVelocity", "ActivationWindow", "ControllerBlock", "GainSchedule", "LQRController",
           "LTIController", "PIDController", "PIDLoop", "SIGNALS", "ScheduledController", "UserController",
           "discretise", "load_schedule", "measure", "schedule_from_data"]
