"""Actuator blocks: servo fins, tabs and canards, thrust vector control, reaction wheels and RCS thrusters.

Each type is one module and registers in :data:`gncsim.gnc.registry.ACTUATORS`.
Every actuator reads a :class:`~gncsim.gnc.messages.ControlCommand` of roll,
pitch and yaw (``values[N, 3]``; rad of virtual deflection for fins and
gimbals, N·m of moment for wheels and thrusters) and produces a plant input.
"""

from .fins import FinServoActuator, default_mixer
from .rcs import ReactionControl
from .reaction_wheel import ReactionWheel
from .servo import ServoBank
from .tvc import ThrustVectorControl, gimbal_force_moment

__all__ = ["FinServoActuator", "default_mixer", "ReactionControl", "ReactionWheel", "ServoBank",
           "ThrustVectorControl", "gimbal_force_moment"]
