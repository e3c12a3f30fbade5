"""Exact orthographic projections with hidden lines, by OCCT's hidden-line removal on the B-rep.

``HLRBRep_Algo`` works on the exact solids (not a mesh): it returns the visible
and the hidden parts of every sharp edge and of every silhouette (outline) of a
curved face. :func:`project` discretises those edges into polylines in the
view's own 2-D coordinates (mm, X to the view's right, Y up). Pure: no files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .views import ViewDirection


@dataclass(frozen=True)
class Projection:
    view: ViewDirection
    visible: list = field(default_factory=list)  # [(n, 2) array], mm in the view's coordinates
    hidden: list = field(default_factory=list)

    def extents(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) mm of every line, visible and hidden."""
        pts = np.vstack(self.visible + self.hidden)
        return float(pts[:, 0].min()), float(pts[:, 1].min()), float(pts[:, 0].max()), float(pts[:, 1].max())


def _polylines(compound, deflection: float) -> list[np.ndarray]:
    """Polylines (n, 2) of the edges of an HLR result compound (edges in the view's XY plane)."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepLib import BRepLib
    from OCP.GCPnts import GCPnts_TangentialDeflection
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    if compound is None or compound.IsNull():
        return []
    BRepLib.BuildCurves3d_s(compound, 1e-6)  # HLR edges come with 2-D curves only
    out = []
    explorer = TopExp_Explorer(compound, TopAbs_EDGE)
    while explorer.More():
        edge = TopoDS.Edge_s(explorer.Current())
        curve = BRepAdaptor_Curve(edge)
        disc = GCPnts_TangentialDeflection(curve, 0.1, deflection)
        pts = np.array([[disc.Value(i).X(), disc.Value(i).Y()] for i in range(1, disc.NbPoints() + 1)])
        if len(pts) >= 2 and np.ptp(pts, axis=0).max() > 1e-9:
            out.append(pts)
        explorer.Next()
    return out


def project(solids: Mapping[str, object], view: ViewDirection, deflection: float = 0.02) -> Projection:
    """Hidden-line projection of ``solids`` (CadQuery solids, mm) seen along ``view``."""
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
    from OCP.HLRAlgo import HLRAlgo_Projector
    from OCP.HLRBRep import HLRBRep_Algo, HLRBRep_HLRToShape

    algo = HLRBRep_Algo()
    for solid in solids.values():
        algo.Add(solid.wrapped)
    axes = gp_Ax2(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(*map(float, view.towards_eye)), gp_Dir(*map(float, view.right)))
    algo.Projector(HLRAlgo_Projector(axes))
    algo.Update()
    algo.Hide()
    shapes = HLRBRep_HLRToShape(algo)
    visible = _polylines(shapes.VCompound(), deflection) + _polylines(shapes.OutLineVCompound(), deflection)
    hidden = _polylines(shapes.HCompound(), deflection) + _polylines(shapes.OutLineHCompound(), deflection)
    return Projection(view, visible, hidden)
