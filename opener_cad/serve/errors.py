"""The errors of ``opener-cad serve`` that are no other command's."""

from __future__ import annotations

from ..errors import PathError


class WebAssetsError(PathError, OSError):
    """The page's JavaScript libraries are not installed with the package."""

    message = ("{path}: the live page's JavaScript libraries are not installed ({reason}); `make` installs them "
               "(npm ci, then tools/web_assets.py), before the package")
