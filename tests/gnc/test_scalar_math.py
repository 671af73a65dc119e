"""The compiled scalar helpers give NumPy's clip, maximum and sign, NaN, infinities and signed zeros included."""

from __future__ import annotations

import itertools
import math

import numpy as np

from gncsim.gnc.scalar_math import clip, maximum, sign

VALUES = [-math.inf, -1e308, -2.5, -1e-300, -0.0, 0.0, 1e-300, 2.5, 1e308, math.inf, math.nan]


def _same(a, b):
    return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1.0, a) == math.copysign(1.0, b))


def test_sign_is_numpys():
    for x in VALUES:
        assert _same(sign(x), float(np.sign(x))), x


def test_maximum_is_numpys():
    for a, b in itertools.product(VALUES, repeat=2):
        assert _same(maximum(a, b), float(np.maximum(a, b))), (a, b)


def test_clip_is_numpys():
    for x, (low, high) in itertools.product(VALUES, [(-1.0, 1.0), (-math.inf, math.inf), (0.0, 0.0), (-2.5, 1e308)]):
        assert _same(clip(x, low, high), float(np.clip(x, low, high))), (x, low, high)
