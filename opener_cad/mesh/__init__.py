"""Triangle meshes of the exact solids: the layer below the build (pure: no files, no printing).

- :mod:`.occt`: OCCT's tessellation at an absolute deflection (``tessellate``, and the
  per-face triangulations the re-mesher starts from);
- :mod:`.remesh`: the DEM-quality re-mesher (``dem_mesh``): no slivers, watertight,
  outward, within the deflection; every mesh the program exports comes from it;
- :mod:`.quality`: the one definition of a valid mesh (``mesh_quality``), whose
  thresholds live in :class:`~opener_cad.tolerances.Tolerances`; the report, the
  ``mesh.valid`` rule and the DEM checks all read it;
- :mod:`.mass`: exact mass, centre of mass and inertia of the solids (OCCT).
"""
