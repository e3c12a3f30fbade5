"""The command-line interface (typer): the only code that prints.

The app is built here from the command groups, one module each; every group is a
:class:`~opener_cad.cli.common.CommandGroup` and is registered the same way
(docs/developing.md, "Adding a command group"). Heavy libraries (CadQuery,
trimesh, matplotlib, scipy) are imported inside the commands, so
``opener-cad --help`` answers at once. Every
:class:`~opener_cad.errors.OpenerError` becomes one line on stderr and exit 2.
"""

import sys

import typer

from ..errors import OpenerError
from . import build, dem, doe, review, rules, serve, space, workshop
from .common import new_typer

app = new_typer("Parametric CAD, design rules and DEM export for the double-disk furrow opener.",
                name="opener-cad")


@app.callback()
def _root() -> None:
    """Parametric CAD, design rules and DEM export for the double-disk furrow opener.

    Values take units: "344 mm", "13.5 in", "12.9 deg", "0.22 rad"; a bare number
    is read in the parameter's listed unit (mm or deg).
    """


#: Every command group, in the order of ``opener-cad --help``.
GROUPS = (build.group, review.group, workshop.group, rules.check_group, rules.group, space.group, dem.group,
          doe.group, serve.group)

for _group in GROUPS:
    _group.register(app)


def main() -> None:
    """Console-script entry point.

    Once the command is done and its output flushed, the process ends with ``os._exit``:
    finalising the interpreter would tear down CadQuery's, OCCT's and VTK's libraries,
    which takes most of a second (benchmarks/bench_build.py measures it) and does nothing
    the command needs: every file is written and closed by then. A command that started
    worker processes (``doe bbd``) ends the ordinary way, so that multiprocessing cleans
    up after them. ``build`` and ``check`` give part of their work to a helper process on the
    second core (:mod:`opener_cad.helper`), which only a fresh process may fork: this one.

    The cyclic garbage collector is off for the command: while OCP, CadQuery (and VTK with
    it), scipy and trimesh import, it would traverse their million-odd objects again and
    again (0.4-0.5 s CPU of a build, benchmarks/bench_build.py) and free nothing. A command
    does at most one build in this process (``doe bbd`` builds in worker processes, and
    turns the collector back on before it builds in this one); what a build leaves for the
    collector is about 4 MiB, freed when the process ends.
    """
    import gc
    import os

    gc.disable()
    from ..helper import allow_fork

    allow_fork()  # a fresh process that has run no CAD-kernel operation: it may fork one helper
    try:
        app()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
        if not isinstance(exc.code, (int, type(None))):
            typer.echo(exc.code, err=True)
    except OpenerError as exc:  # pragma: no cover - commands already guard
        typer.echo(f"opener-cad: error: {exc}", err=True)
        code = 2
    sys.stdout.flush()
    sys.stderr.flush()
    if "concurrent.futures.process" in sys.modules:
        sys.exit(code)
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    main()
