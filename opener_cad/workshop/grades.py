"""The material and grade of each part, for the drawings, the cutting files and the bill of materials.

The paper gives one material, steel of 7865 kg/m^3 (its Table 1), which every mass of
opener-cad uses. The grades are engineering judgement, stated as such on every sheet
and in the bill: a wear-resistant boron steel for the disks, as commercial opener blades
are made, and a structural steel for the welded bracket and the baffles.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..materials import STEEL_DENSITY_KG_M3


@dataclass(frozen=True)
class Material:
    name: str
    grade: str  # the grade and its standard
    note: str

    @property
    def density_kg_m3(self) -> float:
        return STEEL_DENSITY_KG_M3


_JUDGEMENT = "grade: engineering judgement (the paper gives steel, 7865 kg/m3, only)"

DISK_STEEL = Material("steel", "30MnB5 (EN 10083-3), hardened", _JUDGEMENT)
STRUCTURAL_STEEL = Material("steel", "S355J2 (EN 10025-2)", _JUDGEMENT)
BAR_STEEL = Material("steel", "C45 (EN 10083-2), bright bar", _JUDGEMENT)

#: Part (report name) -> its material; the stub axles of the bracket are bar (:data:`BAR_STEEL`).
MATERIALS = {"disk_left": DISK_STEEL, "disk_right": DISK_STEEL, "bracket": STRUCTURAL_STEEL,
             "seed_baffle": STRUCTURAL_STEEL, "soil_baffle": STRUCTURAL_STEEL}


def material_of(part: str) -> Material:
    return MATERIALS[part]
