"""Arrays of designs: every parameter of :mod:`opener_cad.design` as a numpy array (mm, deg).

A :class:`DesignArrays` holds one array per parameter key, each of a shape that
broadcasts to the common :attr:`DesignArrays.shape` (a parameter not given is a
0-d array of its default). The arrays are not expanded: a figure that depends only on
some parameters is computed on their shape alone (the disks' furrow width of a map
is computed once for all its seed-baffle thicknesses). ``buildable`` says, per design,
whether :class:`opener_cad.design.Design` would accept it (the allowed ranges and the
relations of :data:`opener_cad.design.RELATIONS`, the same definitions);
:func:`opener_cad.closed_forms.buildable` adds the layout's two checks. The closed forms are
computed for every design, and a design that could not be built is marked, not dropped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .design import PARAMETERS, RELATIONS, Design, parameter


@dataclass(frozen=True)
class DesignArrays:
    """One float array per parameter key (mm and deg), their shapes broadcasting to ``shape``."""

    values: Mapping[str, np.ndarray]

    @property
    def shape(self) -> tuple[int, ...]:
        return np.broadcast_shapes(*(v.shape for v in self.values.values()))

    def full(self, key: str) -> np.ndarray:
        """The values of ``key`` broadcast to :attr:`shape` (a read-only view)."""
        return np.broadcast_to(self.values[key], self.shape)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def __getattr__(self, key: str) -> np.ndarray:
        try:
            return self.__dict__["values"][key]
        except KeyError:
            raise AttributeError(key) from None

    def __getitem__(self, key: str) -> np.ndarray:
        return self.values[key]

    def flat(self) -> "DesignArrays":
        """The same designs as 1-D arrays."""
        return DesignArrays({k: self.full(k).reshape(-1) for k in self.values})

    def design(self, index, name: str = "sample") -> Design:
        """The :class:`Design` at ``index`` (raises ParameterError where it is not buildable)."""
        return Design(name=name, **{k: float(self.full(k)[index]) for k in self.values})

    def in_allowed_ranges(self) -> np.ndarray:
        """Per design: every value finite and within its parameter's allowed range (Param.contains)."""
        ok = np.ones(self.shape, dtype=bool)
        for p in PARAMETERS:
            v = self.values[p.key]
            ok &= p.contains(v) & np.isfinite(v)
        return ok

    def relations_hold(self) -> np.ndarray:
        """Per design: every relation of :data:`opener_cad.design.RELATIONS` holds."""
        ok = np.ones(self.shape, dtype=bool)
        for rel in RELATIONS:
            ok &= rel.holds(self, np.minimum)
        return ok


def design_arrays(values: Mapping[str, object] | None = None, base: Design | None = None) -> DesignArrays:
    """Arrays from ``{key: array or number}`` (mm, deg); keys not given take ``base``'s values.

    An unknown key is a :class:`ParameterError` with the nearest known keys.
    """
    base = base or Design()
    values = dict(values or {})
    for key in values:
        parameter(key)
    arrays = {p.key: np.array(values.get(p.key, getattr(base, p.key)), dtype=float) for p in PARAMETERS}
    np.broadcast_shapes(*(a.shape for a in arrays.values()))  # a ValueError here is a caller's bug
    return DesignArrays(arrays)
