"""Mass, centre of mass and inertia tensors of the parts, from the CAD kernel (OCCT).

OCCT's ``BRepGProp.VolumeProperties_s`` integrates over the exact solid with
unit density: ``Mass()`` is the volume (mm^3), ``CentreOfMass()`` the centroid
(mm) and ``MatrixOfInertia()`` the inertia tensor about the centroid (mm^5).
Times the density (kg/m^3, paper's Table 1) and 1e-15 (mm^5 -> m^5) that is
kg m^2. The tensor is the full one (products of inertia with their minus sign),
I = integral of rho (|r|^2 E - r r^T) dV.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..materials import STEEL_DENSITY_KG_M3

MM5_TO_M5 = 1e-15
MM3_TO_M3 = 1e-9


@dataclass(frozen=True)
class MassProperties:
    """Mass properties of one solid (the units are in the names)."""

    volume_mm3: float
    mass_kg: float
    centre_of_mass_mm: np.ndarray  # (3,)
    inertia_com_kg_m2: np.ndarray  # (3, 3) about the centre of mass, frame axes

    def inertia_about_point_kg_m2(self, point_mm) -> np.ndarray:
        """Inertia tensor (3, 3) about ``point_mm``, frame axes (parallel-axis theorem)."""
        d = (self.centre_of_mass_mm - np.asarray(point_mm, dtype=float)) * 1e-3  # m
        return self.inertia_com_kg_m2 + self.mass_kg * (np.dot(d, d) * np.eye(3) - np.outer(d, d))

    def moment_about_axis_kg_m2(self, point_mm, direction) -> float:
        """Moment of inertia about the line through ``point_mm`` along ``direction``."""
        n = np.asarray(direction, dtype=float)
        n = n / np.linalg.norm(n)
        return float(n @ self.inertia_about_point_kg_m2(point_mm) @ n)


def mass_properties(solid, density_kg_m3: float = STEEL_DENSITY_KG_M3) -> MassProperties:
    """:class:`MassProperties` of a CadQuery solid (mm) of uniform density."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(solid.wrapped, props)
    volume = float(props.Mass())
    c = props.CentreOfMass()
    m = props.MatrixOfInertia()
    tensor = np.array([[m.Value(i, j) for j in (1, 2, 3)] for i in (1, 2, 3)])
    return MassProperties(
        volume_mm3=volume,
        mass_kg=volume * MM3_TO_M3 * density_kg_m3,
        centre_of_mass_mm=np.array([c.X(), c.Y(), c.Z()]),
        inertia_com_kg_m2=tensor * MM5_TO_M5 * density_kg_m3,
    )
