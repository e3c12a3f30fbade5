"""The parts of the opener, built with CadQuery from a design (pure: no files, no printing).

``build_parts(design)`` returns the five placed solids, in mm, in the frame of
docs/frame.md, keyed by the names used for files and in reports; ``build_part``
builds one of them from a layout (the design-rule fixes rebuild single parts).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterator

from ..design import Design
from ..frame import opener_frame
from ..layout import Layout, opener_layout

if TYPE_CHECKING:  # CadQuery is imported by the builders, not to list the parts
    import cadquery as cq

PART_NAMES = ("disk_left", "disk_right", "bracket", "seed_baffle", "soil_baffle")

#: RGB colours (0-1) for the STEP assembly and pictures.
PART_COLOURS = {
    "disk_left": (0.70, 0.72, 0.75),
    "disk_right": (0.70, 0.72, 0.75),
    "bracket": (0.15, 0.35, 0.65),
    "seed_baffle": (0.90, 0.60, 0.10),
    "soil_baffle": (0.20, 0.60, 0.30),
}


@dataclass(frozen=True)
class Parts:
    """The placed solids of one design (CadQuery ``Solid`` objects, mm) and their layout."""

    layout: Layout
    solids: dict[str, cq.Solid]  # by name, in the order of PART_NAMES

    def __getitem__(self, name: str):
        return self.solids[name]

    def __iter__(self) -> Iterator[str]:
        return iter(PART_NAMES)

    def items(self) -> Iterator[tuple[str, cq.Solid]]:
        return ((name, self.solids[name]) for name in PART_NAMES)


def build_part(name: str, layout: Layout):
    """One placed part (a CadQuery solid) of ``layout``: the one dispatch from a part's name to its builder."""
    from .bracket import build_bracket
    from .disk import build_disks
    from .seed_baffle import build_seed_baffle
    from .soil_baffle import build_soil_baffle

    builders = {"bracket": build_bracket, "seed_baffle": build_seed_baffle, "soil_baffle": build_soil_baffle}
    if name in builders:
        return builders[name](layout)
    left, right = build_disks(layout.frame)
    return {"disk_left": left, "disk_right": right}[name]


def build_parts(design: Design) -> Parts:
    """Build all five parts of ``design`` (the two disks from one revolved solid)."""
    from .disk import build_disks

    layout = opener_layout(design, opener_frame(design))
    left, right = build_disks(layout.frame)
    disks = {"disk_left": left, "disk_right": right}
    return Parts(layout=layout, solids={name: disks[name] if name in disks else build_part(name, layout)
                                        for name in PART_NAMES})
