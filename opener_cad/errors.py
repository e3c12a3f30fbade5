"""The error hierarchy of opener-cad.

Every error the user can cause derives from :class:`OpenerError`; the CLI turns
one into a single line on stderr and exit code 2. The classes also inherit the
built-in type that fits (``ValueError``, ``FileExistsError``) so library callers
can catch them the usual way, and they carry structured fields.
"""

from __future__ import annotations

from typing import Iterable


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """' (did you mean a or b?)' naming the nearest of ``candidates`` to ``word``, or '' when none is near.

    The one "did you mean" of the program: error messages about unknown keys, measures,
    rules and commands append it.
    """
    import difflib

    close = difflib.get_close_matches(word, list(candidates), n=2)
    return f" (did you mean {' or '.join(close)}?)" if close else ""


class OpenerError(Exception):
    """Base class of every error that is the user's input, not a bug."""


class ParameterError(OpenerError, ValueError):
    """A parameter's value is not allowed.

    Attributes: ``parameter`` (its key), ``value`` (as given), ``allowed``
    (what would be accepted, in words).
    """

    def __init__(self, parameter: str, value: object, allowed: str, source: str | None = None):
        self.parameter = parameter
        self.value = value
        self.allowed = allowed
        self.source = source
        where = f" ({source})" if source else ""
        super().__init__(f"{parameter} = {value!s}{where}: {allowed}")


class InputFileError(OpenerError, ValueError):
    """A file a person wrote cannot be read or is malformed.

    Attributes: ``path`` (the file), ``reason`` (what is wrong, in words), ``line``
    (1-based line of the offending entry, or None when it has none).
    """

    def __init__(self, path: str, reason: str, line: int | None = None, where: str = ""):
        self.path = path
        self.reason = reason
        self.line = line
        # where in the file, for files without lines of their own kind ("[factor]", "line 7, column 'Y1'")
        at = f":{line}" if line and not where else where
        super().__init__(f"{path}{at}: {reason}")


class DesignFileError(InputFileError):
    """A design file cannot be read or holds something that is not a parameter."""


class PathError(OpenerError):
    """An error about one file or folder: the base of the errors made of a path and a reason.

    Attributes: ``path``, ``reason`` (what is wrong, in words; None where the class says it all). The
    message is :attr:`message` with both filled in; a subclass sets its own.
    """

    message = "{path}: {reason}"

    def __init__(self, path: str, reason: str | None = None):
        self.path = path
        self.reason = reason
        super().__init__(self.message.format(path=path, reason=reason))


class OutputExistsError(PathError, FileExistsError):
    """An output would overwrite something that exists and ``force`` was not given."""

    message = "{path} exists already: pass --force to overwrite it"


class OutputError(PathError, OSError):
    """An output folder or file cannot be written."""

    message = "{path}: cannot write here ({reason})"


class RuleDeckError(InputFileError):
    """A rule deck cannot be read or is malformed (unknown measure, bad unit, duplicate id, ...)."""


class BuildFolderError(InputFileError):
    """A folder given as a build output (``dem check``, ``dem liggghts``, ``review``) is not one: no
    folder, no ``manifest.json``, a manifest that is not opener-cad's, or a file it needs is missing;
    or a folder given to ``doe report`` holds no study."""


class RenderError(OpenerError, RuntimeError):
    """The off-screen renderer cannot start on this machine (no EGL) or failed.

    Attributes: ``reason`` (what failed), ``packages`` (the Debian packages that provide what is missing).
    """

    def __init__(self, reason: str, packages: Iterable[str] = ()):
        self.reason = reason
        self.packages = tuple(packages)
        need = f"; VTK renders through EGL, which on Debian needs the packages {' '.join(self.packages)}" \
            if self.packages else ""
        super().__init__(f"cannot render off-screen: {reason}{need} (see docs/review.md)")


class EngineError(RuntimeError):
    """A simulation engine (LIGGGHTS) failed on a deck that was valid input: lost atoms, a mesh error, a crash.

    Not an :class:`OpenerError` (the input was fine): the CLI turns it into one line naming the run and
    the log, and exit code 1. Attributes: ``reason`` (what happened), ``log`` (the log file to read)."""

    def __init__(self, reason: str, log: str):
        self.reason = reason
        self.log = log
        super().__init__(f"{reason}; see {log}")
