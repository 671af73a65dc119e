"""What every section model of the rocket file shares: strict models, and integers given as 4 or 4.0."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict

__all__ = ["StrictModel", "Integer", "whole_number"]


def whole_number(v):
    """A float with an integral value (4.0) as the integer it is; anything else unchanged for strict checking."""
    if isinstance(v, float) and v.is_integer() and abs(v) < 2**63:
        return int(v)
    return v


Integer = Annotated[int, BeforeValidator(whole_number)]
"""An integer: an int, or a float with an integral value; never a boolean or text."""


class StrictModel(BaseModel):
    """A section model: unknown keys refused, frozen, strict types, finite numbers, defaults validated too."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, strict=True, allow_inf_nan=False)
