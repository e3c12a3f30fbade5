"""From design to workshop: a drawing of every part, DXF cutting files of the plates, a bill of materials.

Everything here is in memory (docs/workshop.md): :mod:`.flat` flattens a planar face of
the exact B-rep into a plate's 2-D frame, :mod:`.plates` names the five plates and makes
their cutting-file records, :mod:`.features` reads the dimensions a drawing shows from the
solids, :mod:`.bom` is the bill of materials (with the fasteners and bearings the model
implies), :mod:`.drawing` and :mod:`.sheets` draw one sheet per part through the review's
exact hidden-line removal, and :mod:`.folder` puts every file of ``workshop/`` together
for :mod:`opener_cad.pipeline` to hand to the exporters.
"""
