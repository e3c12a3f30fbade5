"""The design review: what a person looks at before reading any number.

For one design (``opener-cad review``, ``build --review``), ``review/`` holds:

- shaded off-screen renders (VTK through EGL): :mod:`.render`, from the directions of :mod:`.views`;
- the section at the seed baffle's tightest point with the checker's clearance: :mod:`.section`;
- the dimensioned drawing from OCCT's exact hidden-line removal: :mod:`.hlr`, :mod:`.drawing`,
  on a sheet that :mod:`.sheet` renders as SVG (and as a figure for the one-page PDF);
- ``opener.glb`` (binary glTF, named and coloured parts): :mod:`.gltf`;
- ``index.html``, one self-contained page: :mod:`.html`, put together by :mod:`.bundle`.

Everything here is in memory (bytes, figures, arrays): :func:`make_review` of a
:class:`ReviewSource` (:func:`source_from_build`, or a build folder read back by
:func:`opener_cad.pipeline.read_build_folder`) returns the files, and
:mod:`opener_cad.pipeline` hands them to the exporters. The study report
(``opener-cad doe report``) is :mod:`opener_cad.doe.report`, which uses the renderer
and the page shell of this package.
"""

from .bundle import Review, make_review
from .source import ReviewSource, source_from_build

__all__ = ["Review", "ReviewSource", "make_review", "source_from_build"]
