"""What every command module of the CLI shares: the settings, the design options, the error guard, option types.

- :data:`SETTINGS`: the one set of typer settings every (sub-)app is made with (:func:`new_typer`);
- :class:`CommandGroup`: the one way to register commands (see docs/developing.md,
  "Adding a command group");
- ``design=True`` on a command gives it the design options, generated from the
  parameter table: a positional ``DESIGN.toml``, one option per parameter
  (``-D/--disk-diameter``, ``--disk-angle`` ...), ``--name`` and ``--tolerance``; the
  command receives them as one :class:`DesignOptions` argument named ``design``;
- :func:`run_guarded`: an :class:`~opener_cad.errors.OpenerError` becomes one line on
  stderr and exit code 2;
- option types (:data:`FormatOption`, :data:`ForceOption`, ...) and their checks;
- option groups (:func:`option_group`): options several commands declare alike, declared once as a
  dataclass (:class:`BuildFolderOptions`: ``--out``, ``--force``, ``--units``).

Light imports only: ``opener-cad --help`` must not load the CAD kernel.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Callable, Optional

import typer

from ..design import PARAMETERS
from ..errors import OpenerError

#: The typer settings of the root app and of every command group.
SETTINGS: dict[str, Any] = dict(no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False,
                                rich_markup_mode=None)


def new_typer(help_text: str, **extra: Any) -> typer.Typer:
    """A typer app with :data:`SETTINGS` (``extra`` may set ``cls`` or ``name``)."""
    return typer.Typer(help=help_text, **SETTINGS, **extra)


# ----------------------------------------------------------------------------
# one-line errors

def fail(message: str, code: int = 2) -> None:
    """Print ``opener-cad: error: <message>`` on stderr and exit with ``code``."""
    typer.echo(f"opener-cad: error: {message}", err=True)
    raise typer.Exit(code)


def run_guarded(fn: Callable, *args, **kwargs):
    """Call ``fn``; an :class:`OpenerError` becomes one line on stderr and exit code 2."""
    try:
        return fn(*args, **kwargs)
    except OpenerError as exc:
        fail(str(exc))


# ----------------------------------------------------------------------------
# option types

#: ``--format`` of every command that renders a result: one spelling for each value.
FORMATS = ("text", "json", "md")

FormatOption = Annotated[str, typer.Option("--format", help="text, json or md (Markdown)")]
ForceOption = Annotated[bool, typer.Option("--force", help="replace an existing output")]
OutFolderOption = Annotated[Optional[Path], typer.Option("--out", help="output folder [default outputs/<name>]")]
UnitsOption = Annotated[str, typer.Option("--units", help="units of the STL and OBJ files: mm or m")]
SoilOption = Annotated[Optional[str], typer.Option(
    "--soil", help="soil file: a TOML file, or the name of a soil in soils/ [default: soils/default.toml]",
    metavar="SOIL", show_default=False)]
RulesOption = Annotated[Optional[str], typer.Option(
    "--rules", help="rule deck: a TOML file, or the name of a deck in rules/ [default: rules/default.toml]",
    metavar="DECK", show_default=False)]


def check_format(fmt: str, allowed: tuple[str, ...] = FORMATS) -> None:
    """Refuse a ``--format`` value outside ``allowed`` with the one-line error."""
    if fmt not in allowed:
        fail(f"--format = {fmt}: allowed are {', '.join(allowed)}")


def positive_length(text: Optional[str], parameter: str) -> Optional[float]:
    """``text`` as a length above 0 mm (None stays None); a :class:`ParameterError` otherwise."""
    from ..errors import ParameterError
    from ..units import parse_quantity

    if text is None:
        return None
    value = parse_quantity(text, "length", parameter)
    if not value > 0:
        raise ParameterError(parameter, text, "must be a length above 0 mm")
    return value


def rule_deck(rules: Optional[str]):
    """What ``--rules`` asks a build for: True (the default deck) when not given, else the deck loaded."""
    from ..rules import load_deck

    return True if rules is None else load_deck(rules)


def build_into_folder(design: DesignOptions, out: Optional[Path], force: bool, units: str, **options):
    """``(folder, BuildOutputs)``: the design built into ``out`` (default ``outputs/<name>``) by
    :func:`opener_cad.pipeline.build_to_folder` with ``options``; call it inside :func:`run_guarded`."""
    from ..pipeline import build_to_folder
    from ..units import check_file_units

    check_file_units(units)
    d = design.design()
    tolerances = design.tolerances()
    target = out if out is not None else Path("outputs") / d.name
    return target, build_to_folder(d, target, force=force, tolerances=tolerances, units=units, **options)


# ----------------------------------------------------------------------------
# option groups

def option_group(cls: type) -> type:
    """Make ``cls`` an option group: a frozen dataclass whose fields are typer options (each annotated
    with its ``Annotated`` option type, each with its default).

    A command parameter annotated with the group stands for the group's options, in the fields' order,
    where the parameter stands (give it the group's instance of defaults as its default); the command
    receives them as one instance. :meth:`CommandGroup.command` expands the groups of every command.
    """
    cls = dataclass(frozen=True)(cls)
    cls.__option_group__ = True
    return cls


def with_option_groups(fn: Callable) -> Callable:
    """``fn`` with each parameter annotated with an :func:`option_group` replaced by the group's options
    (``fn`` itself when it has none)."""
    sig = inspect.signature(fn, eval_str=True)  # the command modules use postponed annotations
    groups = {q.name: q.annotation for q in sig.parameters.values()
              if getattr(q.annotation, "__option_group__", False)}
    if not groups:
        return fn
    params = []
    for q in sig.parameters.values():
        if q.name not in groups:
            params.append(q)
            continue
        hints = typing.get_type_hints(q.annotation, include_extras=True)
        params += [inspect.Parameter(f.name, q.kind, default=f.default, annotation=hints[f.name])
                   for f in dataclasses.fields(q.annotation)]
    names = [q.name for q in params]
    if len(set(names)) != len(names):  # pragma: no cover - a programming error, found at import
        raise TypeError(f"{fn.__name__}: an option group's field has the name of another parameter")

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        for name, cls in groups.items():
            kwargs[name] = cls(**{f.name: kwargs.pop(f.name) for f in dataclasses.fields(cls)})
        return fn(*args, **kwargs)

    wrapper.__signature__ = sig.replace(parameters=params)
    wrapper.__annotations__ = {q.name: q.annotation for q in params}
    return wrapper


@option_group
class BuildFolderOptions:
    """Where a command that builds a design writes the build folder, and how: ``--out``, ``--force``,
    ``--units``."""

    out: OutFolderOption = None
    force: ForceOption = False
    units: UnitsOption = "mm"

    def build(self, design: DesignOptions, **options):
        """:func:`build_into_folder` into these options' folder (call it inside :func:`run_guarded`)."""
        return build_into_folder(design, self.out, self.force, self.units, **options)


# ----------------------------------------------------------------------------
# the design options

#: Short flags of design parameters.
SHORT_FLAGS = {"disk_diameter": "-D"}


def option_name(key: str) -> str:
    """CLI option of a parameter: disk_thickness -> --disk-thickness."""
    return "--" + key.replace("_", "-")


@dataclass(frozen=True)
class DesignOptions:
    """The design options of one command line, resolved on request (errors go through the guard)."""

    file: Optional[Path] = None
    values: dict[str, str] = field(default_factory=dict)  # parameter -> text as given
    name: Optional[str] = None
    tolerance: Optional[str] = None

    @property
    def given(self) -> bool:
        """Whether a design file or any design option was given."""
        return self.file is not None or bool(self.values)

    def flags_given(self, tolerance: bool = True) -> list[str]:
        """The design options given on the command line, as their flags (``--tolerance`` too unless not
        ``tolerance``): for a command that refuses them with a build folder."""
        flags = [option_name(k) for k in self.values] + (["--name"] if self.name is not None else [])
        return flags + (["--tolerance"] if tolerance and self.tolerance is not None else [])

    def design(self):
        """The design: the file (or the defaults), overridden by the options, then ``--name``."""
        from ..design import Design, design_from_mapping, load_design_file

        base = load_design_file(str(self.file)) if self.file is not None else Design()
        return design_from_mapping(self.values, base=base, source="command line", name=self.name)

    def tolerances(self):
        """The tolerances, with ``--tolerance`` as the mesh deflection."""
        from ..tolerances import Tolerances
        from ..units import parse_quantity

        if self.tolerance is None:
            return Tolerances()
        return Tolerances(mesh_deflection=parse_quantity(self.tolerance, "length", "tolerance"))


DESIGN_FILE_HELP = ("TOML design file (key = \"value unit\"; 'opener-cad params --format toml' writes one); "
                    "options override it [default: the paper's optimum]")


def _design_file(metavar: str = "DESIGN.toml", help_text: str = DESIGN_FILE_HELP) -> inspect.Parameter:
    return inspect.Parameter(
        "design_file", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None,
        annotation=Annotated[Optional[Path], typer.Argument(metavar=metavar, show_default=False, help=help_text)])


_DESIGN_FILE = _design_file()
_NAME = inspect.Parameter(
    "design_name", inspect.Parameter.KEYWORD_ONLY, default=None,
    annotation=Annotated[Optional[str], typer.Option("--name", help="design name (default: file stem or 'default')",
                                                     rich_help_panel="Design")])
_TOLERANCE = inspect.Parameter(
    "tolerance", inspect.Parameter.KEYWORD_ONLY, default=None,
    annotation=Annotated[Optional[str], typer.Option("--tolerance", metavar="LENGTH", rich_help_panel="Design",
                                                     help="mesh deflection, a length [default 0.05 mm]")])


def _parameter_options() -> list[inspect.Parameter]:
    out = []
    for p in PARAMETERS:
        flags = [option_name(p.key)] + ([SHORT_FLAGS[p.key]] if p.key in SHORT_FLAGS else [])
        help_text = f"{p.description} [{p.unit}; default {p.default:g} {p.unit}; allowed {p.allowed()}]"
        out.append(inspect.Parameter(
            p.key, inspect.Parameter.KEYWORD_ONLY, default=None,
            annotation=Annotated[Optional[str], typer.Option(*flags, help=help_text, metavar="VALUE",
                                                             rich_help_panel="Design parameters",
                                                             show_default=False)]))
    return out


def with_design_options(fn: Callable, file_argument: Optional[tuple[str, str]] = None) -> Callable:
    """Give a command the design options; it receives them as ``design: DesignOptions``.

    The positional DESIGN.toml comes first, the command's own arguments after it;
    ``file_argument`` = (metavar, help) describes it otherwise (``review`` also takes a
    build folder there).
    """
    sig = inspect.signature(fn, eval_str=True)  # the command modules use postponed annotations
    own = [q for q in sig.parameters.values() if q.name != "design"]
    positional = [q for q in own if q.kind is not inspect.Parameter.KEYWORD_ONLY]
    keyword = [q.replace(kind=inspect.Parameter.KEYWORD_ONLY) for q in own if q not in positional]
    added = [_NAME, _TOLERANCE] + _parameter_options()
    keys = [p.key for p in PARAMETERS]

    @functools.wraps(fn)
    def wrapper(*args, design_file=None, design_name=None, tolerance=None, **kwargs):
        values = {k: kwargs.pop(k) for k in keys if kwargs.get(k) is not None}
        for k in keys:
            kwargs.pop(k, None)
        return fn(*args, design=DesignOptions(design_file, values, design_name, tolerance), **kwargs)

    params = [_design_file(*file_argument) if file_argument else _DESIGN_FILE] + positional + keyword + added
    wrapper.__signature__ = sig.replace(parameters=params)
    wrapper.__annotations__ = {q.name: q.annotation for q in params}
    return wrapper


# ----------------------------------------------------------------------------
# registration

class CommandGroup:
    """The commands of one part of the CLI, registered the one way.

    ``CommandGroup(None)`` holds top-level commands (``opener-cad build``);
    ``CommandGroup("dem", help)`` a sub-app (``opener-cad dem export``). Commands are
    declared with :meth:`command` and added to the root app by :meth:`register`
    (``opener_cad/cli/__init__.py`` registers every group).
    """

    def __init__(self, name: Optional[str], help_text: str = "", cls: Optional[type] = None):
        self.name = name
        self.app = new_typer(help_text, **({"cls": cls} if cls else {})) if name else None
        self._commands: list[tuple[str, Callable, dict]] = []

    def command(self, name: str, design: bool = False, file_argument: Optional[tuple[str, str]] = None,
                passes_arguments: bool = False) -> Callable[[Callable], Callable]:
        """Declare a command; ``design=True`` gives it the design options (``design: DesignOptions``),
        ``file_argument`` = (metavar, help) names its positional design file otherwise; a parameter
        annotated with an :func:`option_group` stands for the group's options.
        ``passes_arguments``: the words after ``--`` reach the command as ``ctx.args`` (for a
        command that hands them to another, as ``doe simulate`` does to ``dem run``)."""

        def decorate(fn: Callable) -> Callable:
            settings = {"context_settings": {"allow_extra_args": True}} if passes_arguments else {}
            command = with_option_groups(fn)
            self._commands.append((name, with_design_options(command, file_argument) if design else command,
                                   settings))
            return fn

        return decorate

    def register(self, root: typer.Typer) -> None:
        target = self.app if self.app is not None else root
        for name, fn, settings in self._commands:
            target.command(name, **settings)(fn)
        if self.app is not None:
            root.add_typer(self.app, name=self.name)
