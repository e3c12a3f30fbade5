"""Shaded pictures of the placed assembly, rendered off-screen by VTK through EGL (no display).

Pure: meshes in, PNG bytes and pixel arrays out; nothing is written here.

Every view is an orthographic (parallel) projection on a white background, each
part in its STEP colour (``opener_cad.parts.PART_COLOURS``), lit by a head light
so that a face square to the view shows its colour exactly (ambient 0.3 + diffuse
0.7, no specular: shading scales the colour, it never changes its hue). The model
is framed in the image above a band at the bottom that holds a small axis triad
(bottom left) and a scale bar (bottom right); :class:`Camera` records the
projection so that a caller can map a point of the frame to its pixel.

VTK 9.4 and newer pick the OpenGL window at run time; :func:`_render_window` asks
for the EGL window directly (no X server is probed), which Mesa's EGL serves with
its software renderer (llvmpipe) when there is no GPU. The Debian packages it
needs are :data:`EGL_PACKAGES`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from ..errors import RenderError
from .views import FRONT, ISO, SIDE, TOP_TRAVEL_UP, ViewDirection

#: What off-screen rendering needs on Debian (docs/review.md says why each one).
EGL_PACKAGES = ("libegl1", "libegl-mesa0", "libgl1-mesa-dri")

#: Light model: a face square to the view (and to the head light) shows ambient + diffuse = its colour.
AMBIENT, DIFFUSE = 0.3, 0.7
#: Colour of the feature edges drawn over the shading.
EDGE_RGB = (0.18, 0.18, 0.2)
EDGE_ANGLE_DEG = 35.0


#: The four shaded views: the drawing's front and side views, an isometric one, and a top view with
#: the travel up.
VIEWS = (ISO, FRONT, SIDE, TOP_TRAVEL_UP)
VIEW_BY_NAME = {v.name: v for v in VIEWS}


@dataclass(frozen=True)
class Camera:
    """An orthographic camera and the image it makes: the frame-to-pixel map of that image.

    ``right`` and ``up`` are unit vectors of the frame along the image's columns and
    (upwards) rows; ``centre`` (mm) is the point seen at the image's centre and
    ``mm_per_px`` the size of a pixel. Pixel (0, 0) is the top-left corner.
    """

    towards_eye: tuple[float, float, float]
    right: tuple[float, float, float]
    up: tuple[float, float, float]
    centre: tuple[float, float, float]
    mm_per_px: float
    width: int
    height: int

    def pixel(self, points) -> np.ndarray:
        """(column, row) in pixels (float, (n, 2)) of frame points (n, 3) mm."""
        p = np.atleast_2d(np.asarray(points, dtype=float)) - np.asarray(self.centre)
        col = self.width / 2 + p @ np.asarray(self.right) / self.mm_per_px
        row = self.height / 2 - p @ np.asarray(self.up) / self.mm_per_px
        return np.column_stack([col, row])

    def to_dict(self) -> dict:
        return {"towards_eye": list(self.towards_eye), "right": list(self.right), "up": list(self.up),
                "centre_mm": list(self.centre), "mm_per_px": self.mm_per_px, "width": self.width,
                "height": self.height}


@dataclass(frozen=True)
class RenderedView:
    """One rendered view: its PNG, its pixels (rows, columns, RGB uint8) and its camera."""

    name: str
    title: str
    png: bytes
    rgb: np.ndarray
    camera: Camera
    #: Pixel boxes (col0, row0, col1, row1) of the overlays (triad, scale bar), outside the model's frame.
    overlays: Mapping[str, tuple[int, int, int, int]] = field(default_factory=dict)
    scale_bar_mm: float = 0.0

    def to_dict(self) -> dict:
        return {"name": self.name, "title": self.title, "camera": self.camera.to_dict(),
                "overlays_px": {k: list(v) for k, v in self.overlays.items()}, "scale_bar_mm": self.scale_bar_mm}


def frame_camera(spec: ViewDirection, points: np.ndarray, width: int, height: int, margin_px: int,
                 band_px: int) -> Camera:
    """The camera of ``spec`` that fits ``points`` (n, 3 mm) into the image above the bottom band."""
    eye, right, up = np.asarray(spec.towards_eye), np.asarray(spec.right), spec.up
    u, v = points @ right, points @ up
    w_mm, h_mm = float(np.ptp(u)), float(np.ptp(v))
    mm_per_px = max(w_mm / (width - 2 * margin_px), h_mm / (height - band_px - 2 * margin_px))
    mid = right * (u.min() + u.max()) / 2 + up * (v.min() + v.max()) / 2
    depth = eye * float(np.mean(points @ eye))
    # the model's middle sits half a band above the image's centre
    centre = mid + depth - up * (band_px / 2) * mm_per_px
    return Camera(tuple(eye), tuple(right), tuple(up), tuple(float(c) for c in centre), float(mm_per_px),
                  width, height)


def nice_length(target_mm: float) -> float:
    """The largest of 1, 2, 5 x 10^k mm that is not above ``target_mm``."""
    k = np.floor(np.log10(target_mm))
    for m in (5.0, 2.0, 1.0):
        if m * 10 ** k <= target_mm:
            return float(m * 10 ** k)
    return float(10 ** k)


# ---------------------------------------------------------------------------- VTK


def _render_window(width: int, height: int):
    """An off-screen EGL render window, or a :class:`RenderError` saying what the machine lacks.

    VTK's own warnings while it looks for an EGL display are held back (the error says it all)."""
    from vtkmodules.vtkCommonCore import vtkLogger
    from vtkmodules.vtkRenderingOpenGL2 import vtkEGLRenderWindow

    window = vtkEGLRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(width, height)
    window.SetMultiSamples(0)
    level = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    window.GlobalWarningDisplayOff()
    try:
        usable = window.SupportsOpenGL()
    finally:
        vtkLogger.SetStderrVerbosity(vtkLogger.ConvertToVerbosity(level))
        window.GlobalWarningDisplayOn()
    if not usable:
        raise RenderError("VTK's EGL render window found no usable EGL display or OpenGL 3.2 context",
                          EGL_PACKAGES)
    return window


def polydata(mesh):
    """A vtkPolyData of a trimesh (mm), with point normals split at edges sharper than EDGE_ANGLE_DEG."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData

    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(mesh.vertices, dtype=np.float64), deep=True))
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    cells = vtkCellArray()
    offsets = np.arange(0, 3 * len(faces) + 1, 3, dtype=np.int64)
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(faces.ravel(), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(pts)
    poly.SetPolys(cells)
    return poly


def _part_actors(meshes: Mapping[str, object], colours: Mapping[str, Sequence[float]]):
    from vtkmodules.vtkFiltersCore import vtkFeatureEdges, vtkPolyDataNormals
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    actors = []
    for name, mesh in meshes.items():
        normals = vtkPolyDataNormals()
        normals.SetInputData(polydata(mesh))
        normals.SetFeatureAngle(EDGE_ANGLE_DEG)
        normals.SplittingOn()
        normals.ConsistencyOff()  # the meshes are wound outward already
        normals.AutoOrientNormalsOff()
        mapper = vtkPolyDataMapper()
        mapper.SetInputConnection(normals.GetOutputPort())
        mapper.ScalarVisibilityOff()
        actor = vtkActor()
        actor.SetMapper(mapper)
        prop = actor.GetProperty()
        prop.SetColor(*colours[name])
        prop.SetAmbient(AMBIENT)
        prop.SetDiffuse(DIFFUSE)
        prop.SetSpecular(0.0)
        prop.SetInterpolationToPhong()
        actors.append(actor)

        edges = vtkFeatureEdges()
        edges.SetInputData(polydata(mesh))
        edges.SetFeatureAngle(EDGE_ANGLE_DEG)
        edges.BoundaryEdgesOn()
        edges.FeatureEdgesOn()
        edges.NonManifoldEdgesOff()
        edges.ManifoldEdgesOff()
        edges.ColoringOff()
        emap = vtkPolyDataMapper()
        emap.SetInputConnection(edges.GetOutputPort())
        emap.ScalarVisibilityOff()
        # edges drawn just in front of the faces they lie on
        emap.SetResolveCoincidentTopologyToPolygonOffset()
        eact = vtkActor()
        eact.SetMapper(emap)
        eact.GetProperty().SetColor(*EDGE_RGB)
        eact.GetProperty().SetLighting(False)
        eact.GetProperty().SetLineWidth(1.0)
        actors.append(eact)
    return actors


def _scale_bar(renderer, camera: Camera, band_px: int, margin_px: int):
    """A scale bar (line with end ticks and its length) in the bottom band, right-aligned.

    Returns (length in mm, pixel box (col0, row0, col1, row1))."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkRenderingCore import vtkActor2D, vtkPolyDataMapper2D, vtkTextActor

    length_mm = nice_length(0.22 * camera.width * camera.mm_per_px)
    length_px = length_mm / camera.mm_per_px
    x1 = camera.width - margin_px
    x0 = x1 - length_px
    y = band_px * 0.35  # VTK's display y runs upwards from the bottom
    tick = max(4.0, band_px * 0.12)
    pts = vtkPoints()
    for p in ((x0, y), (x1, y), (x0, y - tick), (x0, y + tick), (x1, y - tick), (x1, y + tick)):
        pts.InsertNextPoint(p[0], p[1], 0.0)
    lines = vtkCellArray()
    for a, b in ((0, 1), (2, 3), (4, 5)):
        lines.InsertNextCell(2)
        lines.InsertCellPoint(a)
        lines.InsertCellPoint(b)
    poly = vtkPolyData()
    poly.SetPoints(pts)
    poly.SetLines(lines)
    mapper = vtkPolyDataMapper2D()
    mapper.SetInputData(poly)
    bar = vtkActor2D()
    bar.SetMapper(mapper)
    bar.GetProperty().SetColor(0.0, 0.0, 0.0)
    bar.GetProperty().SetLineWidth(2.0)
    renderer.AddViewProp(bar)
    label = vtkTextActor()
    label.SetInput(f"{length_mm:g} mm")
    tp = label.GetTextProperty()
    tp.SetFontSize(max(10, int(band_px * 0.28)))
    tp.SetColor(0.0, 0.0, 0.0)
    tp.SetJustificationToCentered()
    tp.SetVerticalJustificationToBottom()
    label.SetPosition((x0 + x1) / 2, y + tick + 2)
    renderer.AddViewProp(label)
    top_row = int(camera.height - band_px)
    return length_mm, (int(x0) - 2, top_row, camera.width, camera.height)


def _triad_renderer(camera: Camera, band_px: int):
    from vtkmodules.vtkRenderingAnnotation import vtkAxesActor
    from vtkmodules.vtkRenderingCore import vtkRenderer

    ren = vtkRenderer()
    frac_w, frac_h = band_px / camera.width, band_px / camera.height
    ren.SetViewport(0.0, 0.0, frac_w, frac_h)
    ren.SetBackground(1.0, 1.0, 1.0)
    ren.InteractiveOff()
    axes = vtkAxesActor()
    axes.SetTotalLength(1.0, 1.0, 1.0)
    axes.SetShaftTypeToCylinder()
    axes.SetCylinderRadius(0.03)
    for cap in (axes.GetXAxisCaptionActor2D(), axes.GetYAxisCaptionActor2D(), axes.GetZAxisCaptionActor2D()):
        cap.GetCaptionTextProperty().SetColor(0.0, 0.0, 0.0)
        cap.GetCaptionTextProperty().ShadowOff()
        cap.GetCaptionTextProperty().ItalicOff()
    ren.AddActor(axes)
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(0.0, 0.0, 0.0)
    cam.SetPosition(*(np.asarray(camera.towards_eye) * 10.0))
    cam.SetViewUp(*camera.up)
    cam.ParallelProjectionOn()
    ren.ResetCamera(-1.3, 1.3, -1.3, 1.3, -1.3, 1.3)
    cam.SetParallelScale(1.3)
    return ren, (0, int(camera.height - band_px), int(band_px), camera.height)


def render_views(meshes: Mapping[str, object], colours: Mapping[str, Sequence[float]],
                 views: Sequence[ViewDirection] = VIEWS, width: int = 1200, height: int = 900,
                 overlays: bool = True, frame_points=None) -> list[RenderedView]:
    """Render ``meshes`` ({name: trimesh in mm}) in each of ``views``; one EGL window for all.

    ``overlays`` False leaves out the triad and the scale bar (thumbnails); ``frame_points``
    (n, 3 mm), when given, are what the camera frames instead of the meshes (pictures of
    several designs at one scale)."""
    from vtkmodules.vtkIOImage import vtkPNGWriter
    from vtkmodules.vtkRenderingCore import vtkRenderer, vtkWindowToImageFilter
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import vtkmodules.vtkRenderingFreeType  # noqa: F401  (text of the scale bar and triad)
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401

    points = np.vstack([np.asarray(m.vertices) for m in meshes.values()])
    if frame_points is not None:
        points = np.asarray(frame_points, dtype=float)
    margin = max(4, int(0.03 * min(width, height)))
    band = int(0.14 * height) if overlays else 0
    window = _render_window(width, height)
    out = []
    try:
        actors = _part_actors(meshes, colours)
        for spec in views:
            cam = frame_camera(spec, points, width, height, margin, band)
            ren = vtkRenderer()
            ren.SetBackground(1.0, 1.0, 1.0)
            ren.UseFXAAOn()
            for a in actors:
                ren.AddActor(a)
            ren.LightFollowCameraOn()
            c = ren.GetActiveCamera()
            c.ParallelProjectionOn()
            c.SetFocalPoint(*cam.centre)
            diag = float(np.ptp(points, axis=0).max()) * 4
            c.SetPosition(*(np.asarray(cam.centre) + np.asarray(cam.towards_eye) * diag))
            c.SetViewUp(*cam.up)
            c.SetParallelScale(cam.mm_per_px * height / 2)
            ren.ResetCameraClippingRange()
            window.AddRenderer(ren)
            boxes, bar_mm, extra = {}, 0.0, []
            if overlays:
                bar_mm, boxes["scale_bar"] = _scale_bar(ren, cam, band, margin)
                triad, boxes["triad"] = _triad_renderer(cam, band)
                window.AddRenderer(triad)
                extra.append(triad)
            window.Render()
            grab = vtkWindowToImageFilter()
            grab.SetInput(window)
            grab.SetInputBufferTypeToRGB()
            grab.ReadFrontBufferOff()
            grab.ShouldRerenderOff()  # rendered just above
            grab.Update()
            image = grab.GetOutput()
            w, h, _ = image.GetDimensions()
            rgb = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3].copy()
            writer = vtkPNGWriter()
            writer.WriteToMemoryOn()
            writer.SetInputConnection(grab.GetOutputPort())
            writer.Write()
            png = bytes(memoryview(writer.GetResult()))
            out.append(RenderedView(spec.name, spec.title, png, rgb, cam, boxes, bar_mm))
            window.RemoveRenderer(ren)
            for r in extra:
                window.RemoveRenderer(r)
    finally:
        window.Finalize()
    return out
