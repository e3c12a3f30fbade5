"""Simulation-ready export for DEM engines (LIGGGHTS, EDEM, Yade, Chrono DEM-Engine).

- :mod:`.remesh`: a DEM-quality mesher (no slivers; watertight; within the deflection).
- :mod:`.mesh_quality`: the checks LIGGGHTS makes when it loads a mesh, done before it does.
- :mod:`.inertia`: mass, centre of mass and inertia tensors from the CAD kernel.
- :mod:`.manifest`: ``manifest.json``, the units, frame, motion and materials of a build.
- :mod:`.liggghts`: a runnable LIGGGHTS input deck for a build folder.

``opener-cad dem run`` and ``dem calibrate`` (docs/dem.md, "Evaluating a design in the open"):

- :mod:`.soilmodel`: the ``[dem]`` section of a soil file (contact model, constants, time step);
- :mod:`.soilbin`: the bin's size and the named bins; :mod:`.decks`, :mod:`.passdeck`: the bed and pass decks;
- :mod:`.particles`: particle dumps, data files, the surface probe, trimming; :mod:`.engine`: running LIGGGHTS;
- :mod:`.analysis`: the steady window, Y1 by batch means, the station depths, Y2 (eqs. 21-23), axle torques;
- :mod:`.figures`: forces.png and furrow.png; :mod:`.run`: the bed cache and the run; :mod:`.calibrate`: k.
"""
