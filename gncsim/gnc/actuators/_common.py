"""What the actuator blocks share: the roll/pitch/yaw command and the lever arm from the CG."""

from __future__ import annotations

import numpy as np

from ..messages import ControlCommand

__all__ = ["axis_command", "arm_from_cg"]


def axis_command(block, message: ControlCommand, n: int) -> np.ndarray:
    """The command as ``(N, 3)`` roll, pitch, yaw; a clear error naming ``block`` otherwise."""
    values = np.asarray(message.values, dtype=float)
    if values.ndim != 2 or values.shape != (n, 3):
        raise RuntimeError(f"actuator {block.name!r} ({type(block).__name__}) expects a roll/pitch/yaw command of "
                           f"shape ({n}, 3), got {values.shape}")
    if not np.isfinite(values).all():
        raise RuntimeError(f"actuator {block.name!r} ({type(block).__name__}) received a non-finite command")
    return values


def arm_from_cg(points: np.ndarray, xcg: np.ndarray) -> np.ndarray:
    """Body-frame vectors ``(N, k, 3)`` from the CG to points given as (station, y, z), m.

    Stations are positive aft and body x points out of the nose, so the x
    component is ``xcg − station``.
    """
    points = np.asarray(points, dtype=float)
    r = np.broadcast_to(points, (xcg.shape[0],) + points.shape).copy()
    r[..., 0] = xcg[:, None] - points[None, :, 0]
    return r
