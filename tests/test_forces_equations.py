"""The force model: each equation against a hand computation with pint units, the derived eq. 10
against the balance it comes from and against the printed form, the geometry against the kernel."""

from __future__ import annotations

import math

import numpy as np
import pint
import pytest

from opener_cad.design import Design
from opener_cad.forces import equations as eq
from opener_cad.forces.geometry import bracket_volume, contact_area_below_surface, disk_volume
from opener_cad.forces.model import force_components, geometry_arrays, mechanics
from opener_cad.design_arrays import design_arrays
from opener_cad.frame import frame_arrays

U = pint.UnitRegistry()
Q = U.Quantity


def test_eq10_is_the_solution_of_the_balance_and_the_printed_form_is_not():
    c, h, rho, gamma = 15e3, 0.04, 1450.0, math.radians(28.6)
    alpha = eq.eq1_failure_angle(gamma)
    dP = eq.eq10_cutting_force_per_width(c, h, rho, gamma)
    dG = eq.eq3_wedge_weight_per_width(rho, eq.eq4_wedge_section(h, alpha))
    dA = eq.eq7_failure_area_per_width(h, alpha)
    tau = eq.eq5_shear_resistance(c, dA, eq.eq6_normal_on_failure_plane(dP, dG, alpha), gamma)
    assert eq.eq2_residual(dP, dG, tau, alpha) == pytest.approx(0.0, abs=1e-9)
    printed = eq.eq10_cutting_force_printed(c, h, rho, gamma)
    tau_p = eq.eq5_shear_resistance(c, dA, eq.eq6_normal_on_failure_plane(printed, dG, alpha), gamma)
    assert abs(eq.eq2_residual(printed, dG, tau_p, alpha)) > 100  # N/m: the printed form breaks eq. 2
    # the two agree only where tan(gamma) = 1
    g45 = math.radians(45)
    assert eq.eq10_cutting_force_printed(c, h, rho, g45) == pytest.approx(
        eq.eq10_cutting_force_per_width(c, h, rho, g45))
    # closed identities: cos g / (sin a cos(a + g)) and tan(a + g)
    K1 = math.cos(gamma) / (math.sin(alpha) * math.cos(alpha + gamma))
    assert dP == pytest.approx(c * h * K1 + dG * math.tan(alpha + gamma), rel=1e-12)


def test_each_equation_by_hand_with_units():
    gamma = Q(28.6, "deg")
    alpha = (Q(45, "deg") - gamma / 2).to("rad")
    assert eq.eq1_failure_angle(gamma.to("rad").m) == pytest.approx(alpha.m)
    h, rho, g = Q(40, "mm"), Q(1450, "kg/m^3"), Q(9.80665, "m/s^2")
    A_soil = (h ** 2 / (2 * np.tan(alpha.m))).to("m^2")
    assert eq.eq4_wedge_section(0.04, alpha.m) == pytest.approx(A_soil.m)
    dG = (rho * g * A_soil).to("N/m")
    assert eq.eq3_wedge_weight_per_width(1450.0, A_soil.m) == pytest.approx(dG.m)
    assert eq.eq7_failure_area_per_width(0.04, alpha.m) == pytest.approx((h / np.sin(alpha.m)).to("m").m)
    A, v, eta = Q(6000, "mm^2"), Q(1.5, "m/s"), math.radians(30)
    theta, delta = math.radians(5.5), math.radians(3.37)
    A_X = (A * math.cos(theta) * math.cos(delta)).to("m^2")
    assert eq.eq14_area_in_x(6000e-6, theta, delta) == pytest.approx(A_X.m)
    F_Y = (rho * A_X * v ** 2 * (1 - math.cos(eta))).to("N")
    F_X = (rho * A_X * v ** 2 * math.sin(eta)).to("N")
    assert eq.eq15_displacement_resistance(1450.0, A_X.m, 1.5, eta) == pytest.approx(F_Y.m)
    assert eq.eq16_displacement_normal(1450.0, A_X.m, 1.5, eta) == pytest.approx(F_X.m)
    mu, F_a = 0.5, Q(2, "kPa")
    f1 = (mu * F_X + mu * F_a * A).to("N")
    assert eq.eq17_face_slip(mu, F_X.m, 2000.0, 6000e-6) == pytest.approx(f1.m)
    assert eq.eq18_edge_slip(mu, 12.0) == pytest.approx((mu * g * Q(12, "kg")).to("N").m)


def test_area_in_x_is_the_projection_along_y():
    """cos(plan angle) cos(lean angle) = n_y = cos(phi/2): A_X is the face projected onto the x-z plane."""
    da = design_arrays({"disk_angle": np.linspace(2, 40, 9), "convergence_angle": np.linspace(30, 80, 9)})
    k = mechanics()
    comps = force_components(geometry_arrays(da), k)
    assert np.allclose(comps["contact_area_x"] / comps["contact_area"], np.cos(np.radians(da.disk_angle) / 2))


def test_total_is_the_sum_it_says():
    k = mechanics()
    c = force_components(geometry_arrays(design_arrays(Design().values())), k)
    assert c["Y1_resistance"] == pytest.approx(c["cutting_force"] + 2 * c["displacement_resistance"]
                                              + 2 * c["face_slip"] + c["edge_slip"])
    assert c["slip_total"] == pytest.approx(2 * c["face_slip"] + c["edge_slip"])


@pytest.mark.parametrize("values", [{}, {"disk_diameter": 400, "disk_angle": 20, "convergence_angle": 75,
                                          "disk_bevel_width": 0, "bracket_thickness": 30}, {"depth": 120},
                                     {"bracket_thickness": 3, "axle_diameter": 60, "bore_diameter": 70,
                                      "hub_diameter": 120, "bracket_boss_diameter": 70}])
def test_masses_and_contact_area_against_the_kernel(values):
    from opener_cad.forces.exact import mesh_contact_area_m2
    from opener_cad.layout import opener_layout
    from opener_cad.parts.bracket import build_bracket
    from opener_cad.parts.disk import build_local_disk

    d = Design(**values)
    da = design_arrays(d.values())
    f = frame_arrays(da)
    assert float(disk_volume(da)) == pytest.approx(build_local_disk(d).Volume(), rel=1e-9)
    bv = bracket_volume(da, f)
    exact = build_bracket(opener_layout(d)).Volume()
    if "axle_diameter" in values:  # a thin plate: the axles' caps stand out of it, the overlap is estimated
        assert not bool(bv.holds)
        assert float(bv.volume) == pytest.approx(exact, rel=1e-2)
    else:
        assert bool(bv.holds)
        assert float(bv.volume) == pytest.approx(exact, rel=1e-8)
    # the mesh's inner face below z = 0 is an inscribed polygon: smaller by at most a deflection
    # times the rim's length below the surface
    closed = float(contact_area_below_surface(da, f))
    mesh = mesh_contact_area_m2(d) * 1e6
    R = d.radius
    arc = 2 * R * math.acos(min(1.0, max(-1.0, 1 - d.depth / R))) + 2 * R  # generous: arc plus chord
    assert mesh <= closed + 1e-6
    assert closed - mesh <= 0.05 * arc
