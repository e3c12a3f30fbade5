"""Material parameters of the paper's DEM model (its Table 1), SI units as printed there."""

from __future__ import annotations

#: Density of steel, kg/m^3 (paper, Table 1).
STEEL_DENSITY_KG_M3 = 7865.0

#: The paper's Table 1, key -> (value, unit, description).
TABLE_1 = {
    "steel_density": (7865.0, "kg/m^3", "Density of steel"),
    "steel_shear_modulus": (7.9e10, "Pa", "Shear modulus of steel"),
    "steel_poisson_ratio": (0.3, "1", "Poisson's ratio of steel"),
    "soil_particle_density": (2290.0, "kg/m^3", "Saline-alkali soil particle density"),
    "soil_poisson_ratio": (0.32, "1", "Poisson's ratio of saline-alkali soil"),
    "soil_shear_modulus": (1e6, "Pa", "Saline-alkali soil shear modulus"),
    "soil_soil_static_friction": (0.546, "1", "Soil-soil static friction coefficient"),
    "soil_soil_rolling_friction": (0.15, "1", "Soil-soil rolling friction coefficient"),
    "soil_soil_restitution": (0.358, "1", "Soil-soil restitution coefficient"),
    "soil_steel_static_friction": (0.5, "1", "Soil-steel static friction coefficient"),
    "soil_steel_rolling_friction": (0.17, "1", "Soil-steel rolling friction coefficient"),
    "soil_steel_restitution": (0.3, "1", "Soil-steel restitution coefficient"),
    "soil_normal_bond_stiffness": (5e8, "N/m^3", "Soil normal bonding stiffness"),
    "soil_tangential_bond_stiffness": (5e8, "N/m^3", "Soil tangential bonding stiffness"),
    "soil_critical_normal_stress": (3e6, "Pa", "Soil critical normal stress"),
    "soil_critical_tangential_stress": (3e6, "Pa", "Soil critical tangential stress"),
    "soil_bond_radius": (5.16, "mm", "Soil particle bonding radius"),
}



def youngs_modulus(shear_modulus_pa: float, poisson_ratio: float) -> float:
    """E = 2 G (1 + nu) (Pa) of an isotropic elastic material from its shear modulus and Poisson's ratio.

    Table 1 gives G and nu; Hertz contacts (LIGGGHTS, EDEM) take E.
    """
    return 2.0 * shear_modulus_pa * (1.0 + poisson_ratio)


def table_1_youngs_moduli() -> dict[str, float]:
    """``{"steel": E, "soil": E}`` (Pa) from Table 1."""
    return {m: youngs_modulus(TABLE_1[f"{m}_shear_modulus"][0], TABLE_1[f"{m}_poisson_ratio"][0])
            for m in ("steel", "soil")}


#: The paper's simulation set-up.
SOIL_BIN_MM = (1500.0, 500.0, 200.0)  # length (x) x width (y) x height (z)
FORWARD_SPEED_M_S = 1.5
