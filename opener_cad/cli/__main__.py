"""``python -m opener_cad.cli``: the same as the ``opener-cad`` command."""

from . import main

main()
