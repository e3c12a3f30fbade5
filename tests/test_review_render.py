"""The shaded views: rendered off-screen (EGL, no display), not blank, every part in its colour, and the
silhouette where the exact solids project (within a few pixels)."""

from __future__ import annotations

import numpy as np
import pytest

from review_helpers import FAILING, build_of, exact_view_bounds, review_of

#: Pixels the silhouette may lie off the exact projection: anti-aliasing (FXAA) and the edge lines
#: spread it by about one pixel; the mesh lies within 0.05 mm (a tenth of a pixel) of the solids.
SILHOUETTE_TOL_PX = 2.5


def model_mask(view) -> np.ndarray:
    """Pixels that are not white background, outside the triad's and the scale bar's boxes."""
    mask = (view.rgb < 250).any(axis=2)
    for c0, r0, c1, r1 in view.overlays.values():
        mask[r0:r1, c0:c1] = False
    return mask


def chromaticity(rgb) -> np.ndarray:
    rgb = np.asarray(rgb, dtype=float)
    return rgb / np.maximum(rgb.sum(axis=-1, keepdims=True), 1e-9)


def colour_pixels(view, colour, tol=0.006) -> np.ndarray:
    """Pixels of the part colour ``colour`` (0-1), however lit: same chromaticity, darker than white."""
    target = chromaticity(np.asarray(colour) * 255)
    c = chromaticity(view.rgb)
    close = np.abs(c - target).max(axis=2) < tol
    lit = view.rgb.max(axis=2) > 40  # the chromaticity of near-black pixels means nothing
    return close & lit & model_mask(view)


@pytest.mark.parametrize("changes", [{}, FAILING], ids=["default", "seed-baffle-24mm"])
def test_views_are_not_blank(changes):
    views = review_of(changes).views
    assert [v.name for v in views] == ["iso", "front", "side", "top"]
    for v in views:
        assert v.rgb.shape == (900, 1200, 3)
        share = model_mask(v).mean()
        assert share > 0.05, f"{v.name}: only {share:.1%} of the pixels show the model"
        assert len(np.unique(v.rgb.reshape(-1, 3), axis=0)) > 200, f"{v.name}: flat image"
        assert v.png.startswith(b"\x89PNG\r\n\x1a\n")


def test_every_part_is_in_its_colour():
    from opener_cad.parts import PART_COLOURS

    views = {v.name: v for v in review_of().views}
    for part in ("bracket", "seed_baffle", "soil_baffle", "disk_left"):
        n = int(colour_pixels(views["iso"], PART_COLOURS[part]).sum())
        assert n > 200, f"{part}: {n} pixels of its colour in the isometric view"
    # the two disks share a colour: in the front view (+y to the right) one is left, one right of y = 0
    front = views["front"]
    grey = colour_pixels(front, PART_COLOURS["disk_left"])
    col_y0 = front.camera.pixel([[0.0, 0.0, 0.0]])[0, 0]
    left_of, right_of = grey[:, : int(col_y0) - 3].sum(), grey[:, int(col_y0) + 3:].sum()
    assert left_of > 2000 and right_of > 2000, (left_of, right_of)
    # and a colour no part has is absent
    assert colour_pixels(views["iso"], (0.9, 0.1, 0.9)).sum() == 0


@pytest.mark.parametrize("changes", [{}, {"disk_diameter": 400.0, "disk_angle": 20.0, "convergence_angle": 75.0}],
                         ids=["default", "D400-phi20-beta75"])
def test_silhouette_matches_the_projected_bounding_box(changes):
    result = build_of(changes)
    solids = dict(result.parts.items())
    for v in review_of(changes).views:
        cam = v.camera
        eye, right, up = (np.asarray(a, dtype=float) for a in (cam.towards_eye, cam.right, cam.up))
        x0, y0, x1, y1 = exact_view_bounds(solids, eye, right)
        # the frame-to-pixel map written out from the camera's record (not Camera.pixel)
        cu, cv = np.asarray(cam.centre) @ right, np.asarray(cam.centre) @ up
        expect = np.array([cam.width / 2 + (x0 - cu) / cam.mm_per_px, cam.width / 2 + (x1 - cu) / cam.mm_per_px,
                           cam.height / 2 - (y1 - cv) / cam.mm_per_px, cam.height / 2 - (y0 - cv) / cam.mm_per_px])
        rows, cols = np.nonzero(model_mask(v))
        # pixel i covers [i, i + 1): the silhouette's outer edges
        seen = np.array([cols.min(), cols.max() + 1, rows.min(), rows.max() + 1], dtype=float)
        assert np.abs(seen - expect).max() <= SILHOUETTE_TOL_PX, (v.name, seen, expect)


def test_scale_bar_and_triad_sit_in_the_band_below_the_model():
    for v in review_of().views:
        assert set(v.overlays) == {"triad", "scale_bar"}
        rows, _ = np.nonzero(model_mask(v))
        for c0, r0, c1, r1 in v.overlays.values():
            assert r0 >= rows.max(), f"{v.name}: an overlay reaches into the model's frame"
            box = v.rgb[r0:r1, c0:c1]
            assert (box < 128).all(axis=2).sum() > 20, f"{v.name}: an empty overlay box"
        # the bar is 1, 2 or 5 times a power of ten, between a tenth and a quarter of the width
        ratio = v.scale_bar_mm / (v.camera.width * v.camera.mm_per_px)
        assert 0.09 < ratio <= 0.22
        mantissa = v.scale_bar_mm / 10 ** np.floor(np.log10(v.scale_bar_mm))
        assert round(mantissa, 9) in (1.0, 2.0, 5.0)
