"""The design space at a glance: maps and sweeps of the closed forms (numpy; matplotlib for the figures).

The closed forms themselves are a layer below, for one design or arrays of designs:
:mod:`opener_cad.design_arrays` (every parameter as a broadcast array, ``buildable`` by the same
relations as :class:`opener_cad.design.Design`), :func:`opener_cad.frame.frame_arrays` and
:mod:`opener_cad.closed_forms` (the seed-baffle clearance with its validity per design, the furrow
widths at any height). Here:

- :mod:`.evaluate`: every closed-form figure by its catalogue measure key, and a deck's verdicts;
- :mod:`.ranges`: the paper's ranges and the parsing of ``key=value``, ``LOW,HIGH`` and lists;
- :mod:`.grid` and :mod:`.sweep`: the map over two parameters and the Latin-hypercube sweep,
  pure functions returning data; :mod:`.figures`: matplotlib figures (nothing is written here);
- :mod:`.jobs`: from the CLI's options to data and files (written by opener_cad/exporters/).

Nothing here imports CadQuery: the exact checker is the reference these closed forms are
tested against (tests/test_space_closed_forms.py, tests/test_space_check.py).
"""
