"""Measuring one side and mirroring it gives what measuring both sides gives."""

import pytest

from opener_cad.build import build_design
from opener_cad.design import Design
from opener_cad.rules.measures import compute_measures


@pytest.mark.parametrize("design", [
    Design(),
    Design(disk_diameter=320, disk_angle=10, convergence_angle=55, seed_baffle_thickness=30),
    Design(bracket_thickness=40, soil_baffle_clearance=0.5),
], ids=["default", "fat seed baffle", "thick bracket"])
def test_mirrored_measures_equal_measured_ones(design):
    r = build_design(design)
    fast = compute_measures(r, mirror_symmetric=True)
    full = compute_measures(r, mirror_symmetric=False)
    assert fast.measures.keys() == full.measures.keys()
    for key, m in full.measures.items():
        f = fast.measures[key]
        if m.value is None:
            assert f.value is None, key
        else:
            assert f.value == pytest.approx(m.value, abs=1e-6), key
        assert f.parts == m.parts, key
