"""Conventions shared by every ``aerotail`` subcommand.

- A physical-quantity option (:func:`quantity_option`) takes a number with an
  explicit unit (``12cm``, ``120mm``); a bare number is in the unit its help
  states, and a unit of the wrong kind is refused.  The command receives SI.
- ``--json`` (:data:`json_option`) prints exactly one JSON object on stdout,
  SI values with the unit in each key (``area_m2``); otherwise a rich table.
  Progress goes to stderr, never to stdout: rich bars on a terminal
  (:func:`progress`), one plain line per finished item when stderr is a log
  file or a pipe (:class:`ItemLog`); nothing with ``--json``.
- Bad input ends the command with exit status 2 and one line on stderr,
  ``aerotail: error: --frame-length '-12cm': must be positive``
  (:func:`fail`, :class:`UsageFailure`, :func:`design_errors`).
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import pathlib
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, NoReturn

import click
import numpy as np
from click.core import ParameterSource
from rich.console import Console
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table

from geomtools.units import KINDS, SANITY_MAX_SI, SANITY_MIN_SI, UnitError, parse_quantity, to_unit
from geomtools.errors import InfeasibleDesign, InvalidDesign
from geomtools.formats import FileFormat, formats_text, parse_formats
from aerotail.cli.outputs import known_kinds
from aerotail.cli.tables import worded_rows
from geomtools.outdir import OutputKind, claim_folder

__all__ = [
    "OUT_FOLDER",
    "ItemLog",
    "QuantityType",
    "UsageFailure",
    "design_errors",
    "emit",
    "error_line",
    "fail",
    "claim_out",
    "claimed",
    "json_option",
    "option_given",
    "option_group",
    "option_label",
    "os_reason",
    "overwrite_option",
    "progress",
    "quantity_help",
    "quantity_option",
    "stderr_console",
    "stdout_console",
]

PROG = "aerotail"


# ---------------------------------------------------------------------------
# Errors


def error_line(message: str) -> str:
    """The single stderr line for ``message``: ``aerotail: error: ...``."""
    return f"{PROG}: error: {' '.join(str(message).split())}"


def _rule_line(option: str | None, value: Any, rule: str) -> str:
    head = " ".join(
        part for part in (option, None if value is None else f"'{value}'") if part
    )
    return f"{head}: {rule}" if head else rule


class UsageFailure(click.ClickException):
    """Bad input: shown as one ``aerotail: error: ...`` line, exit status 2."""

    exit_code = 2

    def show(self, file: Any = None) -> None:
        click.echo(error_line(self.format_message()), file=file, err=file is None)


def fail(option: str | None, value: Any, rule: str) -> NoReturn:
    """Refuse an input value.

    Parameters
    ----------
    option : str or None
        The option at fault, spelt as typed (``"--frame-length"``).
    value : object or None
        The value as the user gave it (quoted in the message), or None.
    rule : str
        The rule it broke (``"must be positive"``).

    Raises
    ------
    UsageFailure
        Always; its message is ``--frame-length '-12cm': must be positive``.
    """
    raise UsageFailure(_rule_line(option, value, rule))


def option_label(param: click.Parameter | None) -> str | None:
    """How the user spells a parameter: its first long option, or its name."""
    if param is None:
        return None
    if isinstance(param, click.Argument):
        return param.human_readable_name
    long_names = [opt for opt in param.opts if opt.startswith("--")]
    if long_names:
        return long_names[0]
    return param.opts[0] if param.opts else param.name


def option_given(name: str) -> bool:
    """True when the current command's parameter ``name`` was set by the user."""
    source = click.get_current_context().get_parameter_source(name)
    return source not in (None, ParameterSource.DEFAULT, ParameterSource.DEFAULT_MAP)


def os_reason(exc: OSError) -> str:
    """An OS error's reason as a clause: ``permission denied``."""
    return (exc.strerror or str(exc)).lower()


@contextmanager
def design_errors(field_to_option: Mapping[str, str]) -> Iterator[None]:
    """Turn design errors raised in the block into :class:`UsageFailure`.

    Parameters
    ----------
    field_to_option : mapping of str to str
        Design-record field (``"rim_m"``) to the option that set it
        (``"--rim"``).  An :class:`~geomtools.errors.InvalidDesign` on a
        mapped field is reported against that option; on another field, by
        its message alone.  An :class:`~geomtools.errors.InfeasibleDesign`
        is reported by its message.
    """
    try:
        yield
    except InvalidDesign as exc:
        raise UsageFailure(_rule_line(field_to_option.get(exc.field), None, str(exc))) from exc
    except InfeasibleDesign as exc:
        raise UsageFailure(str(exc)) from exc


# ---------------------------------------------------------------------------
# Quantity options


class QuantityType(click.ParamType):
    """A click type reading a quantity of one kind and returning SI.

    Parameters
    ----------
    kind : str
        A key of :data:`geomtools.units.KINDS`.
    unit : str
        Unit of a bare number.
    positive, nonnegative : bool
        Refuse values ``<= 0`` / ``< 0``.
    maximum : float or None
        Refuse values above it (SI), quoting it in ``unit``.

    Notes
    -----
    A string is parsed with :func:`geomtools.units.parse_quantity`; an int or
    float (a default given as a number, or a value converted before) is
    taken as already SI.
    """

    def __init__(self, kind: str, unit: str, positive: bool = False, nonnegative: bool = False,
                 maximum: float | None = None):
        if kind not in KINDS:
            raise ValueError(f"unknown kind {kind!r}; known kinds: {', '.join(KINDS)}")
        parse_quantity("1", kind, unit)  # the unit must be of the kind
        self.kind = kind
        self.unit = unit
        self.positive = positive
        self.nonnegative = nonnegative
        self.maximum = maximum
        self.name = "number" if kind == "dimensionless" else kind

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> float:
        option = option_label(param)
        if isinstance(value, bool):
            fail(option, value, f"expected {KINDS[self.kind].label}")
        if isinstance(value, (int, float, np.integer, np.floating)):
            value_si = float(value)
            shown = value
            if not math.isfinite(value_si):
                fail(option, value, "is not a finite number")
        else:
            shown = str(value).strip()
            try:
                value_si = parse_quantity(shown, self.kind, self.unit)
            except UnitError as exc:
                fail(option, None, str(exc))
        if self.positive and not value_si > 0.0:
            fail(option, shown, "must be positive")
        if self.nonnegative and value_si < 0.0:
            fail(option, shown, "must not be negative")
        if self.maximum is not None and value_si > self.maximum:
            fail(option, shown, f"must be at most {to_unit(self.maximum, self.unit):g}{self._unit_text()}")
        top = SANITY_MAX_SI[self.kind]
        if abs(value_si) > top:
            fail(option, shown, f"is beyond any sensible {_kind_words(self.kind)} "
                                f"(at most {to_unit(top, self.unit):g}{self._unit_text()} in size)")
        if 0.0 < abs(value_si) < SANITY_MIN_SI:
            fail(option, shown, f"is too small to mean anything (below {SANITY_MIN_SI:g} "
                                f"{KINDS[self.kind].si_unit})")
        return value_si

    def _unit_text(self) -> str:
        return "" if self.unit.strip() in ("", "1") else self.unit


def _kind_words(kind: str) -> str:
    return "number" if kind == "dimensionless" else kind.replace("_", " ")


def _example_values(kind: str, unit: str, sample_si: float) -> list[str]:
    units = [unit] + [u for u in KINDS[kind].examples if u != unit]
    shown = []
    for u in units:
        number = f"{to_unit(sample_si, u):.4g}"
        text = number if u in ("", "1") else number + u
        if text not in shown:
            shown.append(text)
    return shown[:3]


def quantity_help(kind: str, unit: str, default: Any = None, positive: bool = False,
                  nonnegative: bool = False, example: str | None = None) -> str:
    """The bracket a quantity option appends to its help text.

    For example ``[length > 0; bare number in cm; e.g. 12cm, 0.12m, 120mm]``:
    the value ``example`` (else the default, else one ``unit``) written in
    the option's unit and the kind's usual ones.
    """
    sample = 0.0
    if example is not None:
        sample = parse_quantity(example, kind, unit)
    elif isinstance(default, str):
        sample = parse_quantity(default, kind, unit)
    elif isinstance(default, (int, float)) and not isinstance(default, bool):
        sample = float(default)
    if not (math.isfinite(sample) and sample):
        sample = parse_quantity("0.5" if kind == "dimensionless" else "1", kind, unit)
    words = kind.replace("_", " ")
    if positive:
        words += " > 0"
    elif nonnegative:
        words += " >= 0"
    bare = "bare number as is" if unit.strip() in ("", "1") else f"bare number in {unit}"
    return f"[{words}; {bare}; e.g. {', '.join(_example_values(kind, unit, sample))}]"


def quantity_option(*param_decls: str, kind: str, unit: str, positive: bool = False,
                    nonnegative: bool = False, example: str | None = None,
                    maximum: float | None = None, **click_kwargs: Any) -> Callable:
    """A ``click.option`` for a physical quantity, delivering SI floats.

    Parameters
    ----------
    *param_decls : str
        As for :func:`click.option` (``"--frame-length"``).
    kind : str
        A key of :data:`geomtools.units.KINDS` (``"length"``).
    unit : str
        Unit of a bare number (``"cm"``); stated in the help.
    positive, nonnegative : bool
        Refuse values ``<= 0`` / ``< 0`` (exit 2, naming the option).
    example : str, optional
        A typical value (``"12cm"``) for the "e.g." of the help text; the
        default, or one ``unit``, otherwise.
    maximum : float, optional
        Largest value accepted, SI; stated in the help.
    **click_kwargs
        Passed on to :func:`click.option`.  ``default`` may be a string with
        a unit (``"2mm"``, parsed) or a float (taken as SI).

    Returns
    -------
    callable
        The decorator.
    """
    qtype = QuantityType(kind, unit, positive=positive, nonnegative=nonnegative, maximum=maximum)
    bracket = quantity_help(kind, unit, click_kwargs.get("default"), positive, nonnegative,
                            example)
    if maximum is not None:
        top = f"{to_unit(maximum, unit):g}" + ("" if unit.strip() in ("", "1") else unit)
        bracket = bracket.replace("; bare", f", at most {top}; bare", 1)
    text = click_kwargs.pop("help", None)
    click_kwargs["help"] = f"{text} {bracket}" if text else bracket
    return click.option(*param_decls, type=qtype, **click_kwargs)


def formats_option(allowed: tuple[FileFormat, ...], what: str) -> Callable:
    """``--formats stl,step,...``: the files written beside each STL, of ``allowed``.

    ``what`` says what each format writes (``step: every part; 3mf: ...``);
    the help lists what this command can write, and a format it cannot is
    refused with that list.
    """
    def parse(ctx, param, value):
        try:
            return parse_formats(value, allowed, "formats")
        except InvalidDesign as exc:
            fail("--formats", value, str(exc))

    return click.option("--formats", default="stl", show_default=True, callback=parse, metavar="LIST",
                        help=f"Files to write, comma-separated, of {formats_text(allowed)} (millimetres; the "
                             f"STLs always): {what}.")


def option_group(*decorators: Callable) -> Callable:
    """One decorator that applies ``decorators`` as if stacked in this order, the first on top.

    The options of a command share a group this way: their help lists them
    in the order given.
    """
    def decorate(command: Callable) -> Callable:
        for decorator in reversed(decorators):
            command = decorator(command)
        return command

    return decorate


#: Adds ``--json`` (a flag), passed to the command as ``json_out``.
json_option = click.option(
    "--json",
    "json_out",
    is_flag=True,
    default=False,
    help="Print one JSON object on stdout (SI values, the unit in each key) instead of a table.",
)


# ---------------------------------------------------------------------------
# Output


def _jsonable(value: Any) -> Any:
    """``value`` as plain JSON types; non-finite floats become null."""
    if isinstance(value, Mapping):
        return {str(key): _jsonable(item) for key, item in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _jsonable(dataclasses.asdict(value))
    if isinstance(value, enum.Enum):
        return _jsonable(value.value)
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (list, tuple, set, frozenset)):
        return [_jsonable(item) for item in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, pathlib.PurePath):
        return str(value)
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as JSON")


#: Width of the human tables when stdout is a file or a pipe (rich would use
#: 80 columns and cut wide tables' cells short).
PIPE_WIDTH = 160


def stdout_console() -> Console:
    """A rich console on stdout, for the human tables."""
    console = Console(file=sys.stdout)
    if not console.is_terminal:
        console = Console(file=sys.stdout, width=PIPE_WIDTH)
    return console


def stderr_console() -> Console:
    """A rich console on stderr, for progress and notes."""
    return Console(file=sys.stderr, stderr=True)


def emit(record: dict, json_out: bool, title: str | None = None,
         render: Callable[[Console, dict], None] | None = None) -> None:
    """Print a command's result on stdout.

    Parameters
    ----------
    record : dict
        The result, SI values with the unit in each key.
    json_out : bool
        Print ``record`` as one JSON object (numpy types converted).
    title : str, optional
        Title of the default table.
    render : callable(console, record), optional
        Draws the human form; by default a table of the keys in words with
        their units and values (:func:`aerotail.cli.tables.worded_rows`).
    """
    if json_out:
        click.echo(json.dumps(_jsonable(record), allow_nan=False))
        return
    console = stdout_console()
    if render is not None:
        render(console, record)
        return
    table = Table(title=title)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for row in worded_rows(record):
        table.add_row(*row)
    console.print(table)


def progress(json_out: bool) -> Progress:
    """A rich progress display on stderr, silent when ``json_out``.

    Use it as a context manager; tasks with ``total=None`` show a spinner.
    The display is transient, and silent when stderr is no terminal (a log
    or a pipe): there :class:`ItemLog` writes plain lines instead.
    """
    console = stderr_console()
    return Progress(
        SpinnerColumn(),
        TextColumn("[progress.description]{task.description}"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
        disable=json_out or not console.is_terminal,
    )


class ItemLog:
    """One plain stderr line per finished item, for logs and pipes.

    Bars are for a person at a terminal; a log file needs lines that say
    what finished and when.  The log is on only when stderr is no terminal
    and ``--json`` is off (``--json`` keeps stderr for errors alone), so a
    command calls it unconditionally after each item::

        log = ItemLog(json_out)
        log("case a.1 converged: C_d 1.521, 57,356 cells, 55 s")

    prints ``aerotail: [   55.2 s] case a.1 converged: ...``, the time
    counted from the log's creation.
    """

    def __init__(self, json_out: bool, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = not json_out and not (isatty is not None and isatty())
        self.started = time.monotonic()
        self._lock = threading.Lock()

    def __call__(self, text: str) -> None:
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.started
        with self._lock:  # items finish in threads of their own
            self.stream.write(f"{PROG}: [{elapsed:8.1f} s] {' '.join(str(text).split())}\n")
        self.stream.flush()


# ---------------------------------------------------------------------------
# Output folders


class _OutFolder(click.Path):
    """A ``--out`` folder: like ``click.Path(file_okay=False)``, but an empty
    value is refused instead of becoming the current directory."""

    name = "folder"

    def __init__(self):
        super().__init__(file_okay=False, path_type=pathlib.Path)

    def convert(self, value, param, ctx):
        if isinstance(value, str) and not value.strip():
            self.fail("the output folder is empty; name a folder", param, ctx)
        return super().convert(value, param, ctx)


#: The type of every ``--out`` folder option.
OUT_FOLDER = _OutFolder()


def _exists(folder: pathlib.Path) -> bool:
    try:
        return folder.exists()
    except OSError:  # a name too long: claim_out reports it
        return True


#: Adds ``--overwrite`` (a flag), passed to the command as ``overwrite``.
overwrite_option = click.option(
    "--overwrite", is_flag=True, default=False,
    help="Empty --out first when it holds this command's earlier output or another command's; a folder "
         "with files of anything else is never emptied.")


@contextmanager
def claimed(out_dir: pathlib.Path, kind, overwrite: bool = False) -> Iterator[pathlib.Path]:
    """:func:`~aerotail.cli._common.claim_out` for a block that may still refuse its input.

    The folder is claimed (and made) before the block's work, so that a
    folder the command may not write into is refused first; if the block
    then fails, the folders the claim made are removed again while empty,
    and refused input leaves nothing behind.
    """
    made = [folder for folder in (out_dir, *out_dir.parents) if not _exists(folder)]
    claim_out(out_dir, kind, overwrite=overwrite)
    try:
        yield out_dir
    except BaseException:
        for folder in made:  # the deepest first
            try:
                folder.rmdir()
            except OSError:
                break
        raise


def claim_out(out_dir: pathlib.Path, kind: OutputKind, overwrite: bool = False,
              option: str = "--out") -> pathlib.Path:
    """Apply the output-folder rule (:mod:`geomtools.outdir`) to ``out_dir``,
    refusing it as one line against ``option``; a folder another command
    wrote is named by its kind (:mod:`aerotail.cli.outputs`)."""
    try:
        return claim_folder(out_dir, kind, overwrite=overwrite, known=known_kinds)
    except InvalidDesign as exc:
        fail(option, None, str(exc))
