"""The soil bin of a ``dem run``: its size, the named sizes, and the check that the opener fits in it.

Frame of the bin (SI inside the decks, mm here): the soil fills x in [0, L], y in [-W/2, W/2],
z in [-H, 0]; z = 0 is the soil surface after the bed is trimmed; +x is the travel, as in
docs/frame.md. The opener's mesh files are shifted along x so that its parts below the surface
start just behind x = 0 (:mod:`opener_cad.dem.passdeck`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import ParameterError
from ..units import to_internal, QuantityError


@dataclass(frozen=True)
class SoilBin:
    """Length (x), width (y) and depth (z) of the soil, mm."""

    length_mm: float
    width_mm: float
    depth_mm: float

    @property
    def text(self) -> str:
        return f"{self.length_mm:g} x {self.width_mm:g} x {self.depth_mm:g} mm"

    @property
    def size_m(self) -> tuple[float, float, float]:
        return (self.length_mm * 1e-3, self.width_mm * 1e-3, self.depth_mm * 1e-3)


#: The named bins: the reduced default of this machine, the paper's full bin, and the tiny bin of the tests.
BINS = {
    "reduced": SoilBin(800.0, 200.0, 100.0),
    "full": SoilBin(1500.0, 500.0, 200.0),
    "tiny": SoilBin(550.0, 150.0, 80.0),
}
DEFAULT_BIN = "reduced"

_SIZE = re.compile(r"^\s*(.+?)\s*[xX×]\s*(.+?)\s*[xX×]\s*(.+?)\s*$")


def parse_bin(text: str | None) -> tuple[str, SoilBin]:
    """(name, bin) of ``--bin``: a name of :data:`BINS` or "L x W x H mm" ("800 x 200 x 100 mm",
    "0.8 m x 0.2 m x 0.1 m"); a :class:`ParameterError` otherwise."""
    if text is None:
        return DEFAULT_BIN, BINS[DEFAULT_BIN]
    t = text.strip()
    if t in BINS:
        return t, BINS[t]
    m = _SIZE.match(t)
    allowed = f"a named bin ({', '.join(BINS)}) or a size such as '800 x 200 x 100 mm'"
    if not m:
        raise ParameterError("bin", text, f"must be {allowed}")
    parts = list(m.groups())
    unit = re.sub(r"^[\d.eE+-]+\s*", "", parts[2])  # the last number's unit applies to bare numbers before it
    sizes = []
    for p in parts:
        if unit and re.fullmatch(r"[\d.eE+-]+", p):
            p = f"{p} {unit}"
        try:
            sizes.append(to_internal(p, "length", bare_number=False))
        except QuantityError as exc:
            raise ParameterError("bin", text, f"{exc.reason}; must be {allowed}") from None
    if min(sizes) <= 0:
        raise ParameterError("bin", text, "every size must be above 0 mm")
    return "custom", SoilBin(*sizes)


def check_fits(b: SoilBin, below_half_width_mm: float, depth_mm: float, diameter_mm: float) -> None:
    """Refuse a bin too narrow or too shallow for the opener (a :class:`ParameterError`); the length
    is checked by the pass plan (its steady window and stations must fit).

    ``below_half_width_mm``: the largest |y| of the parts below the surface; ``depth_mm``: the
    working depth."""
    need_w = 2 * below_half_width_mm + 4 * diameter_mm
    need_h = depth_mm + 2 * diameter_mm
    for name, have, need in (("width", b.width_mm, need_w), ("depth", b.depth_mm, need_h)):
        if have < need:
            raise ParameterError("bin", b.text, f"its {name} must be at least {need:.0f} mm for this opener "
                                 f"and {diameter_mm:g} mm particles")
