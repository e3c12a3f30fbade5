"""Tolerances of the geometry pipeline and the mesh-quality thresholds, in one object passed explicitly."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    #: Largest distance (mm) between the tessellated mesh and the exact surface
    #: (OCCT's linear deflection). A mesh figure compared with an exact one may
    #: differ by about this much per surface crossed.
    mesh_deflection: float = 0.05
    #: Largest angle (rad) between the normals of neighbouring mesh facets on a
    #: curved face (OCCT's angular deflection).
    angular_deflection: float = 0.2
    #: Distances (mm) below this count as contact, not as a gap.
    contact: float = 1e-6
    #: Step (mm) of the furrow profile w(z).
    profile_step: float = 1.0

    # --- what a valid mesh is (opener_cad.mesh.quality.mesh_quality, the one definition)
    #: Smallest angle (deg) a triangle of a valid mesh may have: LIGGGHTS-PUBLIC 3.8 warns below
    #: 0.5 deg when it loads a mesh (``fix mesh/surface``, surface_mesh_I.h) and says that the
    #: moving mesh will not parallelise well.
    min_triangle_angle: float = 0.5
    #: LIGGGHTS' default ``curvature`` (deg): it stops on a triangle with a smaller angle, and two
    #: neighbours whose normals are within this of opposite are a fold.
    curvature: float = 0.256235
    #: Most triangles that may share an edge with one triangle (LIGGGHTS stops above 5; a closed
    #: manifold mesh has 3).
    max_edge_neighbours: int = 5
    #: A triangle with less area than this (mm^2), or with two corners at one node, is degenerate.
    #: Real triangles of these meshes are above 1e-4 mm^2; single precision (STL) resolves about
    #: 1e-9 mm^2 at the opener's size.
    degenerate_area: float = 1e-12

    def __post_init__(self):
        from .errors import ParameterError

        if not (self.mesh_deflection > 0) or self.mesh_deflection > 10:
            raise ParameterError("tolerance", f"{self.mesh_deflection} mm",
                                 "the mesh deflection must lie in (0 mm, 10 mm]")
        if not (0 < self.angular_deflection <= 1.0):
            raise ParameterError("angular_tolerance", f"{self.angular_deflection} rad",
                                 "must lie in (0 rad, 1 rad]")
        if not (0 < self.profile_step <= 10):
            raise ParameterError("profile_step", f"{self.profile_step} mm", "must lie in (0 mm, 10 mm]")
        if not (0 <= self.curvature <= self.min_triangle_angle < 60):
            raise ParameterError("min_triangle_angle", f"{self.min_triangle_angle} deg",
                                 "must lie in [curvature, 60 deg)")
        if not (self.max_edge_neighbours >= 3 and self.degenerate_area >= 0):
            raise ParameterError("max_edge_neighbours", self.max_edge_neighbours,
                                 "must be at least 3 (and degenerate_area at least 0)")


DEFAULT_TOLERANCES = Tolerances()
