"""``opener-cad serve``: the live design page in the browser, on a warm kernel (docs/serve.md).

The work is in opener_cad/serve/; here the options are read and checked before anything starts
(a bad design, deck, study, port or output folder is the usual one line and exit code 2), and the
address and the warnings are printed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import CommandGroup, DesignOptions, RulesOption, fail, run_guarded

group = CommandGroup(None)

SERVE_FILE = ("DESIGN.toml", "TOML design file to start from; the server watches it, and saving it in an editor "
                             "updates the page; options override it [default: the paper's optimum]")


@group.command("serve", design=True, file_argument=SERVE_FILE)
def serve_command(
    design: DesignOptions,
    port: Annotated[int, typer.Option("--port", help="TCP port (0: any free one)")] = 8765,
    host: Annotated[str, typer.Option("--host", help="address to listen on; another than 127.0.0.1 serves the "
                                                     "page, which has no authentication, to the network")] = "127.0.0.1",
    rules: RulesOption = None,
    study: Annotated[Optional[str], typer.Option(
        "--study", metavar="STUDY", help="a fitted study: a study folder (opener-cad doe bbd, responses filled in) "
                                         "or a results CSV; the page shows Y1, Y2 and the desirability at the "
                                         "design, beside the paper's optimum")] = None,
    out: Annotated[Path, typer.Option("--out", help="folder where Save writes design files and Build writes build "
                                                    "folders (nothing is written elsewhere)")] = Path("outputs"),
) -> None:
    """Start the live design page: every parameter with a slider or a field, the closed forms as a slider
    moves, the exact build on a warm kernel when it stops (verdicts, furrow widths, the 3-D model).

    Prints the page's address; Ctrl-C stops the server.
    """
    if not 0 <= port <= 65535:
        fail(f"--port = {port}: allowed is 0 to 65535")
    if design.file is not None and not design.file.is_file():
        fail(f"{design.file}: no such design file")

    def prepare():
        from ..errors import OutputError
        from ..forces.model import mechanics
        from ..rules import load_deck
        from ..serve.app import ServeSettings, vendor_table

        base = design.design()
        deck = load_deck(rules)
        if out.exists() and not out.is_dir():
            raise OutputError(str(out), "it is a file, not a folder")
        model = None
        if study is not None:
            from ..serve.study import load_study

            model = load_study(study)
        vendor_table()  # the page's scripts are installed
        return ServeSettings(load_design=design.design, design=base, watch=design.file, deck=deck,
                             deck_arg=None if rules is None else deck, mechanics=mechanics(None),
                             tolerances=design.tolerances(), study=model, out_dir=out, host=host, port=port)

    settings = run_guarded(prepare)
    from ..serve.app import LOOPBACK, run

    if host not in LOOPBACK:
        typer.echo(f"opener-cad: warning: --host {host}: the page has no authentication; anyone who reaches "
                   f"this address can build designs and write into {out}", err=True)

    def ready(url: str) -> None:
        watching = f"; watching {design.file}" if design.file is not None else ""
        typer.echo(f"opener-cad serve: {url} (the kernel warms up in the background{watching}; Ctrl-C stops)")

    run_guarded(run, settings, ready)
    typer.echo("opener-cad serve: stopped")
