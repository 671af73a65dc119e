"""The ``design:`` section of the rocket file: trajectory optimisation and gain scheduling (``gncsim design``).

Strict and bounded like the rest of the schema. Every field has a default, so
``design: {}`` designs the nominal trajectory with the default weights.

.. code-block:: yaml

    design:
      segments: 50                 # Hermite–Simpson segments (split between the burn and the coast)
      breakpoints: 10              # on the velocity fraction, from rail exit to apogee
      objective: {control_effort: 1.0, control_rate: 0.1, tilt: 0.0, drift: 1.0}
      target_apogee_m: null        # a boundary condition when set (height above the site)
      constraints: {max_alpha_deg: 8, max_dynamic_pressure_pa: null}
      gains:
        weights: {Q: [[1000, 0], [0, 1]], R: [[1]]}   # LQR
        # or python: package.module:function   (A, B, C, D, breakpoint) -> K
        roll_weights: {Q: [[1, 0], [0, 0.0025]], R: [[4]]}   # roll LQR per breakpoint
        # or roll: [kp, kd]                                  # fixed roll gains instead
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from .strict import Integer, StrictModel

__all__ = ["DesignConfig", "ObjectiveConfig", "PathConstraintsConfig", "GainConfig", "LqrWeightsConfig",
           "RollWeightsConfig", "PolePlacementConfig",
           "SolverConfig"]


Weight = Annotated[float, Field(ge=0, le=1e9)]
Coefficient = Annotated[float, Field(ge=-1e9, le=1e9)]
Matrix = Annotated[list[Annotated[list[Coefficient], Field(min_length=1, max_length=6)]], Field(min_length=1, max_length=6)]


_Strict = StrictModel


class ObjectiveConfig(_Strict):
    """Weights of J = ∫ (w_u u² + w_u̇ u̇² + w_θ θ²) dt + w_s (s_F / 1 km)², eq. (19) for the integral."""

    control_effort: Weight = Field(1.0, description="w_u, on the yaw command squared (1/(rad²·s)).")
    control_rate: Weight = Field(0.1, description="w_u̇, on the command's rate squared: keeps the command "
                                                  "smooth enough for the mesh to resolve the attitude.")
    tilt: Weight = Field(0.0, description="w_θ, on the tilt from the vertical squared.")
    drift: Weight = Field(1.0, description="w_s, on the distance travelled along the heading at apogee (1/km²).")


class PathConstraintsConfig(_Strict):
    """Path constraints at every node and midpoint."""

    max_alpha_deg: Annotated[float, Field(gt=0, le=30)] = Field(8.0, description="|α| limit, degrees.")
    max_dynamic_pressure_pa: Annotated[float, Field(gt=0, le=1e7)] | None = Field(
        None, description="Dynamic-pressure limit, Pa (none if absent).")
    max_deflection_deg: Annotated[float, Field(gt=0, le=90)] | None = Field(
        None, description="Command limit, degrees; default the actuator's deflection limit.")
    max_rate_deg_s: Annotated[float, Field(gt=0, le=100_000)] | None = Field(
        None, description="Command rate limit, deg/s; default the actuator's rate limit.")


class LqrWeightsConfig(_Strict):
    """LQR weights on the reduced model's states (yaw_angle, yaw_rate) and the yaw command."""

    Q: Matrix = Field([[1000.0, 0.0], [0.0, 1.0]], description="State weight, 2×2 (positive semi-definite).")
    R: Matrix = Field([[1.0]], description="Command weight, 1×1 (positive).")


class RollWeightsConfig(_Strict):
    """LQR weights of the roll loop on (roll_angle, roll_rate) and the roll command, at every breakpoint.

    The defaults give k_φ = √(Q₁₁/R) = 0.5 rad of command per rad of roll at every breakpoint (the angle gain of
    an LQR on a roll axis without stiffness does not depend on the authority), and a rate gain that damps the
    loop where the tabs' authority is small (0.11 s at the fin-tab rocket's rail exit) and tends to
    √(Q₂₂/R) = 0.025 s where it is large: the largest rate weight tried whose loop, sampled at 200 Hz with the
    servo lag, stays stable with its measurement one sample late (docs/design.md).
    """

    Q: Matrix = Field([[1.0, 0.0], [0.0, 0.0025]], description="State weight on (roll_angle, roll_rate), 2×2 "
                                                              "(positive semi-definite).")
    R: Matrix = Field([[4.0]], description="Roll-command weight, 1×1 (positive).")


class PolePlacementConfig(_Strict):
    """PD gains by pole placement: the reduced model's closed-loop poles at ω_n (−ζ ± j√(1−ζ²))."""

    damping: Annotated[float, Field(gt=0, le=5)] = Field(0.7, description="ζ of the placed pair.")
    natural_frequency: Annotated[float, Field(gt=0, le=1000)] = Field(10.0, description="ω_n of the placed pair, rad/s.")


class GainConfig(_Strict):
    """How the gain of each breakpoint is made: LQR, or a function of the linear model named by its Python path.

    The in-plane (yaw) gain is designed; the pitch axis gets the same gain about a zero reference (the
    rocket is axisymmetric). The roll axis, which holds the body's roll so that the yaw and pitch signals
    stay in the planes they were designed in, gets an LQR gain per breakpoint on the roll model
    (:mod:`gncsim.design.roll`) with ``roll_weights``, and the trim that cancels the canted panels' roll;
    or, when ``roll`` is given, those fixed gains at every breakpoint and no trim (``roll`` replaces the roll
    design; a file that gives both is refused). ``pole_placement`` and ``python`` are for the yaw gain only.
    """

    weights: LqrWeightsConfig = Field(default_factory=LqrWeightsConfig, description="LQR weights (the default method).")
    pole_placement: PolePlacementConfig | None = Field(
        None, description="PD gains on (yaw_angle, yaw_rate) by pole placement instead of LQR.")
    python: Annotated[str, Field(pattern=r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*$")] | None = Field(
        None, description="package.module:function taking (A, B, C, D, breakpoint) and returning K (1×2).")
    roll_weights: RollWeightsConfig = Field(default_factory=RollWeightsConfig,
                                            description="Roll LQR weights (the default roll method).")
    roll: Annotated[list[Annotated[float, Field(ge=0, le=100)]], Field(min_length=2, max_length=2)] | None = Field(
        None, description="Fixed roll gains on [roll_angle, roll_rate] (rad per rad, rad per rad/s) instead of the "
                          "roll LQR.")

    @model_validator(mode="after")
    def _one_roll_method(self):
        if self.roll is not None and "roll_weights" in self.model_fields_set:
            raise ValueError("give roll (fixed roll gains) or roll_weights (the roll LQR), not both")
        return self


class SolverConfig(_Strict):
    """IPOPT settings."""

    max_iterations: Annotated[Integer, Field(ge=1, le=100_000)] = 500
    tolerance: Annotated[float, Field(gt=0, le=1e-2)] = Field(1e-9, description="IPOPT tol and constraint tolerance.")


class DesignConfig(_Strict):
    """Trajectory design and gain scheduling (``gncsim design``, paper section V)."""

    segments: Annotated[Integer, Field(ge=4, le=2000)] = Field(50, description="Hermite–Simpson segments in all.")
    breakpoints: Annotated[Integer, Field(ge=2, le=200)] = Field(10, description="Breakpoints on the velocity fraction.")
    objective: ObjectiveConfig = Field(default_factory=ObjectiveConfig)
    target_apogee_m: Annotated[float, Field(gt=0, le=200_000)] | None = Field(
        None, description="Apogee height above the site, m: a boundary condition when set.")
    constraints: PathConstraintsConfig = Field(default_factory=PathConstraintsConfig)
    gains: GainConfig = Field(default_factory=GainConfig)
    solver: SolverConfig = Field(default_factory=SolverConfig)
