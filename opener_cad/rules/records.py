"""The JSON form of the records the checker hands out (measures and verdicts), in one place."""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np


def jsonable(obj):
    """``obj`` with numpy scalars and arrays as Python numbers and lists, NaN and infinities as None."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None  # JSON has no NaN
    return obj


def where_measured(parts, points) -> dict:
    """The ``parts`` and ``points_mm`` entries of a JSON record (left out when there are none)."""
    out = {}
    if parts:
        out["parts"] = list(parts)
    if points and all(p is not None for p in points):
        out["points_mm"] = jsonable([[float(c) for c in p] for p in points])
    return out
