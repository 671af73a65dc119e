"""User drag curves: Cd against Mach, power-on and power-off.

RASAero II and OpenRocket export two-column ``mach,cd`` tables; a header
line is allowed. A drag curve given in the rocket file replaces the axial
coefficient of the aerodynamic tables (the normal force and centre of
pressure still come from the estimator or DATCOM).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GncsimInputError
from ..textfile import read_numeric_table

__all__ = ["MAX_MACH", "MAX_CD", "DragCurve", "load_drag_curve", "constant_drag_curve"]


@dataclass(frozen=True)
class DragCurve:
    """Drag coefficient against Mach number (linear, held constant outside the table)."""

    mach: np.ndarray
    cd: np.ndarray
    source: str = ""

    def __call__(self, mach):
        """Cd at ``mach``."""
        return np.interp(mach, self.mach, self.cd)


def constant_drag_curve(cd: float) -> DragCurve:
    """A drag curve with the same Cd at every Mach number."""
    return DragCurve(np.array([0.0, 10.0]), np.array([cd, cd]), f"constant Cd {cd:g}")


MAX_MACH = 30.0
"""Highest Mach number accepted in a drag curve."""
MAX_CD = 10.0
"""Largest drag coefficient accepted in a drag curve (a flat plate is about 1.3)."""


def load_drag_curve(path: str | Path) -> DragCurve:
    """Read a ``mach,cd`` CSV; raises :class:`GncsimInputError` naming the file and line.

    Mach must increase strictly from row to row, within 0 to :data:`MAX_MACH`;
    Cd must lie within 0 to :data:`MAX_CD`. The file is read by
    :func:`gncsim.textfile.read_numeric_table`.
    """
    path = Path(path)
    rows = read_numeric_table(path, "drag curve", ("mach", "cd"))
    mach, cd = [], []
    for row in rows:
        m, c = row.values[:2]
        if not 0.0 <= m <= MAX_MACH:
            raise GncsimInputError(f"drag curve: Mach must be within 0 to {MAX_MACH:g}, got {m:g}", file=path, line=row.line)
        if mach and m <= mach[-1]:
            raise GncsimInputError(f"drag curve: Mach must increase ({mach[-1]:g} then {m:g})", file=path, line=row.line)
        if not 0.0 <= c <= MAX_CD:
            raise GncsimInputError(f"drag curve: Cd must be within 0 to {MAX_CD:g}, got {c:g}", file=path, line=row.line)
        mach.append(m)
        cd.append(c)
    return DragCurve(np.array(mach), np.array(cd), str(path))
