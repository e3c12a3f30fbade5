"""What the model's holes and bores imply one buys: bolts by ISO 273's clearance holes, bushes by the bore.

ISO 273 (Fasteners: clearance holes for bolts and screws) gives, for each metric thread,
the clearance hole of three series: fine (H12), medium (H13) and coarse (H14). A hole of
the model is read back to the largest thread one of whose series it equals; a hole that
equals none is read to the largest thread whose fine hole it clears, with the series it
lies between said. Pure data and functions.
"""

from __future__ import annotations

from dataclasses import dataclass

#: ISO 273:1979, Table 1, for the threads M1.6 to M42 of ISO 262's first and second choice: thread ->
#: (fine, medium, coarse) clearance hole diameters, mm.
ISO_273 = {
    "M1.6": (1.7, 1.8, 2.0), "M2": (2.2, 2.4, 2.6), "M2.5": (2.7, 2.9, 3.1), "M3": (3.2, 3.4, 3.6),
    "M4": (4.3, 4.5, 4.8), "M5": (5.3, 5.5, 5.8), "M6": (6.4, 6.6, 7.0), "M8": (8.4, 9.0, 10.0),
    "M10": (10.5, 11.0, 12.0), "M12": (13.0, 13.5, 14.5), "M14": (15.0, 15.5, 16.5),
    "M16": (17.0, 17.5, 18.5), "M18": (19.0, 20.0, 21.0), "M20": (21.0, 22.0, 24.0),
    "M22": (23.0, 24.0, 26.0), "M24": (25.0, 26.0, 28.0), "M27": (28.0, 30.0, 32.0),
    "M30": (31.0, 33.0, 35.0), "M33": (34.0, 36.0, 38.0), "M36": (37.0, 39.0, 42.0),
    "M39": (40.0, 42.0, 45.0), "M42": (43.0, 45.0, 48.0),
}
SERIES = ("fine", "medium", "coarse")
ISO_273_SOURCE = "ISO 273:1979, Fasteners - Clearance holes for bolts and screws, Table 1"
#: A hole equals a table value within this (mm): the table's values have one decimal.
MATCH_MM = 0.005


def thread_diameter(thread: str) -> float:
    return float(thread[1:])


@dataclass(frozen=True)
class BoltSize:
    thread: str  # 'M12'
    series: str  # 'fine', 'medium', 'coarse', or 'between fine and medium', ...
    exact: bool  # the hole is the series' value
    hole_mm: float

    def text(self) -> str:
        how = f"ISO 273 {self.series} series" if self.exact else f"{self.series} (no ISO 273 value)"
        return f"{self.thread}: the {self.hole_mm:g} mm hole is its {how}"


def bolt_for_hole(hole_mm: float) -> BoltSize | None:
    """The thread a clearance hole of ``hole_mm`` is for (None: smaller than M1.6's fine hole, or larger
    than M42's coarse one)."""
    exact = [(thread_diameter(t), t, SERIES[i]) for t, holes in ISO_273.items() for i, h in enumerate(holes)
             if abs(h - hole_mm) <= MATCH_MM]
    if exact:
        _, thread, series = max(exact)
        return BoltSize(thread, series, True, hole_mm)
    if hole_mm > max(h[2] for h in ISO_273.values()):
        return None
    clears = [t for t, holes in ISO_273.items() if holes[0] <= hole_mm]
    if not clears:
        return None
    thread = max(clears, key=thread_diameter)
    holes = ISO_273[thread]
    above = next((i for i, h in enumerate(holes) if h > hole_mm), None)
    series = "coarser than coarse" if above is None else f"between {SERIES[above - 1]} and {SERIES[above]}"
    return BoltSize(thread, series, False, hole_mm)
