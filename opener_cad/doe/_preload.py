"""Imported once by the fork server of the build workers, so that each worker starts with the
heavy libraries already loaded (importing them in every worker costs seconds, more when several
import at once). Importing starts no OCCT threads, so forking from here is safe; building would."""

from __future__ import annotations

import importlib
import pkgutil


def _load_all() -> None:
    for name in ("numpy", "scipy.spatial", "scipy.optimize", "matplotlib", "matplotlib.figure",
                 "trimesh", "cadquery"):  # what a build imports (not the fit's scipy.stats)
        try:
            importlib.import_module(name)
        except ImportError:  # pragma: no cover - a missing optional library is loaded (or not) later
            pass
    import matplotlib

    matplotlib.use("Agg")
    import opener_cad

    for info in pkgutil.walk_packages(opener_cad.__path__, "opener_cad."):
        if info.name.startswith("opener_cad.cli") or info.name.split(".")[-1] in ("_preload", "__main__"):
            continue  # the workers build; they need no CLI
        try:
            importlib.import_module(info.name)
        except Exception:  # pragma: no cover - a worker imports it again and reports the error
            pass


_load_all()
