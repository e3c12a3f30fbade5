"""The map's closed forms against the full checker (`opener-cad check`'s code) and the sliced meshes."""

from __future__ import annotations

import numpy as np
import pytest

from opener_cad.design import Design
from opener_cad.rules import check_design
from opener_cad import closed_forms as cf
from opener_cad.design_arrays import design_arrays
from opener_cad.space.evaluate import figures_of, rule_verdicts

#: Designs that reach each branch: the default, no bevel at the paper's corner, an outlet below the
#: rim (RIM), a seed baffle too thick for its angle (interference), a narrow angle that fails 1.6 mm.
CASES = [
    {},
    {"disk_diameter": 400, "disk_angle": 20, "convergence_angle": 75, "disk_bevel_width": 0},
    {"seed_baffle_outlet_height": 0.5},
    {"seed_baffle_thickness": 30},
    {"disk_angle": 10, "seed_baffle_thickness": 20, "disk_diameter": 320},
    # a soil baffle wider than the gap reaching below the surface: the surface width's closed form does not
    # hold (it leaves the soil baffle's rim cut-outs out) and is a lower bound only
    {"disk_diameter": 266.07, "disk_angle": 52.08, "convergence_angle": 23.92, "depth": 100.08,
     "disk_thickness": 10.43, "disk_bevel_width": 2.2, "disk_edge_thickness": 0.25, "hub_diameter": 195.22,
     "hub_length": 123.82, "bore_diameter": 146.78, "bracket_thickness": 45.93, "bracket_boss_diameter": 126.34,
     "axle_diameter": 17.15, "flange_clearance": 122.82, "flange_thickness": 26.1, "flange_width": 263.01,
     "bolt_hole_diameter": 14.18, "bolt_spacing_x": 336.51, "bolt_spacing_y": 31.02, "seed_baffle_thickness": 10.82,
     "seed_baffle_outlet_height": 207.21, "seed_baffle_top_length": 318.98, "seed_baffle_outlet_length": 185.41,
     "soil_baffle_thickness": 57.0, "soil_baffle_clearance": 93.92, "soil_baffle_width": 157.73,
     "soil_baffle_lift": 154.17},
]


@pytest.mark.parametrize("values", CASES)
def test_closed_forms_agree_with_the_checker_and_the_mesh(values, default_design):
    design = Design(**values)
    result = check_design(design, with_fixes=False)
    measures = result.measures
    figs = figures_of(design_arrays(design.values()))
    exact = measures["clearance.seed_baffle.disk"].value
    method = int(figs["clearance_method"])
    if method in (cf.CORNER, cf.RIM):
        assert float(figs["clearance.seed_baffle.disk"]) == pytest.approx(exact, abs=1e-6)
    assert float(figs["clearance_lower"]) - 1e-6 <= exact <= float(figs["clearance_upper"]) + 1e-6
    # every rule the closed forms decide gets the checker's verdict
    from opener_cad.rules.deck import load_deck

    rv = rule_verdicts(load_deck(), figs)
    by_id = {v.rule_id: v.status for v in result.verdicts}
    for rule, v in rv.evaluated:
        if int(v) == -1:  # only a mesh width within two deflections of a limit may be undetermined
            assert rule.measure in ("furrow.surface_width", "furrow.bottom_width"), rule.id
            value = float(figs[rule.measure])
            assert any(lim is not None and value - 0.1 <= lim <= value + 1e-9 or not bool(figs[
                "surface_width_holds" if "surface" in rule.measure else "bottom_width_holds"])
                       for lim in (rule.min, rule.max)), rule.id
            continue
        assert ("pass" if int(v) == 1 else "fail") == by_id[rule.id], rule.id
    # furrow widths: the sliced mesh lies within the exact surface by at most one deflection per side
    tol = 2 * 0.05
    for key, holds in (("furrow.surface_width", "surface_width_holds"), ("furrow.bottom_width", "bottom_width_holds")):
        if bool(figs[holds]):
            assert float(figs[key]) == pytest.approx(measures[key].value, abs=tol), key
            assert float(figs[key]) >= measures[key].value - 1e-9  # the mesh is inside the exact solid
        else:  # parts the closed form leaves out can only widen the slice
            assert float(figs[key]) <= measures[key].value + tol, key
    assert bool(figs["surface_width_holds"]) == (values.get("soil_baffle_thickness") != 57.0)
    assert float(figs["height.m_above_surface"]) == pytest.approx(measures["height.m_above_surface"].value, abs=1e-9)
    assert float(figs["height.seed_outlet_above_bottom"]) == pytest.approx(
        measures["height.seed_outlet_above_bottom"].value, abs=1e-9)
