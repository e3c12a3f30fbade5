"""The paper's eqs. 1-19, one function per equation, SI units (m, kg, s, N, Pa, rad); arrays broadcast.

Per unit of width db of the projected cutting edge (the soil wedge, eqs. 1-10), per disk for
the displacement of the soil along the disk (eqs. 11-16) and the slip along its face (eq. 17),
and for the whole opener for the slip at the edge (eq. 18). docs/forces.md derives each from
the ones before it; the printed eq. 10 differs from its own derivation (see
:func:`eq10_cutting_force_printed`), and the derived form is the one used.
"""

from __future__ import annotations

import numpy as np

#: Standard gravity, m/s^2 (CGPM 1901).
G_STANDARD = 9.80665


def eq1_failure_angle(gamma):
    """alpha = pi/4 - gamma/2: the failure plane's angle with the horizontal (rad)."""
    return np.pi / 4 - np.asarray(gamma, dtype=float) / 2


def eq4_wedge_section(h, alpha):
    """A_soil = h^2 / (2 tan alpha): the wedge's side area, a right triangle of height h (m^2)."""
    return np.asarray(h, dtype=float) ** 2 / (2 * np.tan(alpha))


def eq3_wedge_weight_per_width(rho, A_soil, g=G_STANDARD):
    """dG/db = rho g A_soil (N/m)."""
    return rho * g * A_soil


def eq7_failure_area_per_width(h, alpha):
    """dA_contact/db = h / sin alpha: the failure surface per unit width (m^2/m)."""
    return np.asarray(h, dtype=float) / np.sin(alpha)


def eq6_normal_on_failure_plane(dP, dG, alpha):
    """dF = dP sin alpha + dG cos alpha."""
    return dP * np.sin(alpha) + dG * np.cos(alpha)


def eq5_shear_resistance(c, dA, dF, gamma):
    """d tau = c dA_contact + dF tan gamma."""
    return c * dA + dF * np.tan(gamma)


def eq2_residual(dP, dG, dtau, alpha):
    """dP cos alpha - dG sin alpha - d tau: zero at failure (eq. 2, the balance along the failure plane)."""
    return dP * np.cos(alpha) - dG * np.sin(alpha) - dtau


def eq10_cutting_force_per_width(c, h, rho, gamma, g=G_STANDARD):
    """dP/db solved from eqs. 2-7 (N/m), the derived form:

    dP/db = c h / (sin a (cos a - sin a tan g)) + rho g A_soil (sin a + cos a tan g) / (cos a - sin a tan g).
    """
    alpha = eq1_failure_angle(gamma)
    A = eq4_wedge_section(h, alpha)
    den = np.cos(alpha) - np.sin(alpha) * np.tan(gamma)
    return (c * h / (np.sin(alpha) * den)
            + eq3_wedge_weight_per_width(rho, A, g) * (np.sin(alpha) + np.cos(alpha) * np.tan(gamma)) / den)


def eq10_cutting_force_printed(c, h, rho, gamma, g=G_STANDARD):
    """The paper's printed eq. 10: its first denominator reads sin a (cos a - sin a), without tan gamma.

    It equals the derivation only where tan gamma = 1 (gamma = 45 deg); kept to show the difference.
    """
    alpha = eq1_failure_angle(gamma)
    A = eq4_wedge_section(h, alpha)
    den = np.cos(alpha) - np.sin(alpha) * np.tan(gamma)
    return (c * h / (np.sin(alpha) * (np.cos(alpha) - np.sin(alpha)))
            + eq3_wedge_weight_per_width(rho, A, g) * (np.sin(alpha) + np.cos(alpha) * np.tan(gamma)) / den)


def eq14_area_in_x(A, theta, delta):
    """A_X = A cos theta cos delta (m^2)."""
    return A * np.cos(theta) * np.cos(delta)


def eq13_mass_flow(rho, A_X, v):
    """dm/dt = rho A_X v (kg/s)."""
    return rho * A_X * v


def eq15_displacement_resistance(rho, A_X, v, eta):
    """F_Y = A_X rho v^2 (1 - cos eta) (N): from eq. 11 with eq. 13; the resistance F_dx on the disk."""
    return eq13_mass_flow(rho, A_X, v) * v * (1 - np.cos(eta))


def eq16_displacement_normal(rho, A_X, v, eta):
    """F_X = A_X rho v^2 sin eta (N): from eq. 12 with eq. 13; the normal pressure N on the disk."""
    return eq13_mass_flow(rho, A_X, v) * v * np.sin(eta)


def eq17_face_slip(mu, N, F_a, A_w):
    """f1 = mu N + mu F_a A_w (N): friction under the soil's push N and under the water film's
    adhesive load F_a (a pressure, Pa) over the wetted area A_w."""
    return mu * N + mu * F_a * A_w


def eq18_edge_slip(mu, mass, g=G_STANDARD):
    """f2 = mu g m_total (N): the opener's weight carried by the soil at the edge."""
    return mu * g * mass
