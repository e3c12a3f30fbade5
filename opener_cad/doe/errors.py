"""Errors of the design-of-experiments tools; all are :class:`~opener_cad.errors.OpenerError`."""

from __future__ import annotations

from ..errors import InputFileError, OpenerError, OutputExistsError, PathError


class LevelsFileError(InputFileError):
    """A levels file cannot be read or holds a factor or level that is not allowed (``factor``: which)."""

    def __init__(self, path: str, reason: str, factor: str | None = None):
        self.factor = factor
        super().__init__(path, reason, where=f" [{factor}]" if factor else "")


class ResultsFileError(InputFileError):
    """A results CSV cannot be used: the file, and where known its line, run and column.

    ``line`` is the line of the file (the header is line 1), ``run`` the value of the
    run column on that line, ``column`` the column's header, ``value`` the offending text.
    """

    def __init__(self, path: str, reason: str, *, line: int | None = None, column: str | None = None,
                 value: object = None, run: str | None = None):
        self.column = column
        self.value = value
        self.run = run
        where = []
        if line is not None:
            where.append(f"line {line}" + (f" (run {run})" if run not in (None, "") else ""))
        if column is not None:
            where.append(f"column {column!r}")
        super().__init__(path, reason, line, where=(": " + ", ".join(where)) if where else "")


class DoeError(OpenerError, ValueError):
    """A request to the design-of-experiments tools that cannot be met (a goal, an option)."""


class StudyExistsError(OutputExistsError):
    """The output folder holds something that is not this study; ``force`` replaces it."""

    message = ("{path}: {reason}; choose another --out, or pass --force to start the study afresh (this clears "
               "the run table)")


class NotAStudyError(PathError, ValueError):
    """A folder given as a study is not one written by ``doe bbd`` (run table and plan)."""

    message = "{path}: not a study folder ({reason}); make one with: opener-cad doe bbd --out {path}"


class RunResultError(PathError, ValueError):
    """A run's ``result.json`` cannot be used: the file and the reason."""


class SchedulerError(OpenerError, RuntimeError):
    """The batch scheduler (Slurm) is missing or refused a request; the message is its own."""
