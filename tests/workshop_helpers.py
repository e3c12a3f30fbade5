"""Shared by the workshop's tests: builds and workshops made once per test process."""

from __future__ import annotations

import functools


@functools.lru_cache(maxsize=None)
def _outputs(items: tuple):
    from opener_cad.design import Design
    from opener_cad.pipeline import build_outputs

    return build_outputs(Design().replace(**dict(items)), workshop=True)


def outputs_of(changes: dict | None = None):
    """The BuildOutputs (report and workshop/ in memory, no files) of the default design with ``changes``."""
    return _outputs(tuple(sorted((changes or {}).items())))
