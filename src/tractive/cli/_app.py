"""The Typer application and the small helpers every command shares (output, options).

No physics here: commands parse flags, call the library, and print or write what it returns.
"""

from __future__ import annotations

import inspect
import json
import math
import sys
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any

import typer

app = typer.Typer(
    name="tractive",
    help="Longitudinal dynamics and energy of electric vehicles (tractive effort, the dynamic "
    "equation, drive cycles, range).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

VEHICLE_HELP = ("Vehicle file (TOML) or preset name; `tractive vehicles` lists presets. "
                "Default: the lecture's car (preset `lecture`: 1500 kg, C_D 0.26, A 2.2 m²).")
JSON_HELP = "Print exactly one JSON object on stdout and nothing else."
AMBIENT_HELP = ("Outside temperature [°C], −50 to 60: the air density by the ideal-gas law (unless "
                "the vehicle file gives it) and the battery's temperature, soaked at it.")
HVAC_HELP = "on or off: the cabin's climate control (the vehicle file's [hvac] enabled)."


class OptionValueError(Exception):
    """Bad input found while an option is parsed (an empty path): ``tractive.cli.main`` prints it
    as one ``error:`` line and exits with status 2, as it does an :class:`InputError`. Not a
    ValueError: typer checks parsed values with pydantic, which would reword a ValueError."""


#: The help's placeholder of a path option, as typer shows a Path without a parser.
PATH_METAVAR = "<path>"


def path_parser(option: str, expected: str = "a file name") -> Callable[[str], Path]:
    """A typer ``parser=`` for a path option: the text as a Path, but an empty text (or blanks)
    refused, naming *option*. typer's own Path turns ``""`` into ``.``, the current folder, so
    ``--out ""`` would write there."""

    def parse(text: str) -> Path:
        if not str(text).strip():
            raise OptionValueError(f"{option} {str(text)!r}: expected {expected}")
        return Path(text)

    return parse


#: The parser of an ``--out`` that names a folder (``effort --study``, ``report``).
OUT_FOLDER = path_parser("--out", "a folder name")


def guard_path_options(typer_app: typer.Typer) -> None:
    """Give every Path option and argument of *typer_app*'s commands (and its groups') that has no
    parser of its own a :func:`path_parser`, so that an empty path is refused everywhere."""
    for info in typer_app.registered_commands:
        if info.callback is None:
            continue
        try:
            hints = typing.get_type_hints(info.callback)
        except Exception:  # an annotation that cannot be resolved: only the names are compared
            hints = {}
        for name, param in inspect.signature(info.callback).parameters.items():
            default = param.default
            if not isinstance(default, typer.models.ParameterInfo) or default.parser is not None:
                continue
            hint = hints.get(name, param.annotation)
            if hint in (Path, Path | None, "Path", "Path | None"):
                decls = [d for d in default.param_decls or () if d.startswith("-")]
                label = decls[0] if decls else name.upper()
                default.parser = path_parser(label)
                if isinstance(default, typer.models.OptionInfo) and default.metavar is None:
                    default.metavar = PATH_METAVAR
    for group in typer_app.registered_groups:
        if group.typer_instance is not None:
            guard_path_options(group.typer_instance)


def named_as_typed(exc: Exception, names: dict[str, str]) -> Exception:
    """*exc* (an :class:`InputError`) with the library's name of a value at the start of its
    message (``mass_kg = 0.0: …``) replaced by the option the user typed (``--mass-kg``); any
    other exception as it is."""
    from ..errors import InputError

    message = str(exc)
    if isinstance(exc, InputError):
        for name, option in names.items():
            if message.startswith((f"{name} ", f"{name}:")):
                return InputError(option + message[len(name):])
    return exc


def in_weather(vehicle: Any, car: Any, ambient_c: float | None, hvac: str | None) -> Any:
    """The vehicle *car* (loaded from *vehicle*, the --vehicle text) with ``--ambient-c`` and
    ``--hvac`` applied (:func:`tractive.physics.climate.with_climate`); a vehicle file that gives
    the air density keeps it."""
    if ambient_c is None and hvac is None:
        return car
    from ..errors import InputError
    from ..physics.climate import with_climate
    from ..studies.sweep.grid import density_in_file

    on = None
    if hvac is not None:
        key = str(hvac).strip().lower()
        if key not in ("on", "off"):
            raise InputError(f"--hvac {hvac!r}: expected on or off")
        on = key == "on"
    keep = ambient_c is not None and density_in_file(vehicle)   # a density the file gives
    return with_climate(car, ambient_c, on, keep_density=keep, option="--ambient-c")


def _print_version(value: bool) -> None:
    if value:
        from .. import __version__

        sys.stdout.write(f"tractive {__version__}\n")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", is_eager=True, callback=_print_version,
        help="Print the version and exit.",
    ),
) -> None:
    """Longitudinal dynamics and energy of electric vehicles (tractive effort, the dynamic
    equation, drive cycles, range)."""


def table(title: str | None = None, **options):
    """A rich table that fits an 80-column terminal: light rules, one space of padding, and
    headers that may wrap (put the unit on a second line: ``"distance\n[m]"``)."""
    from rich import box

    options.setdefault("box", box.SIMPLE_HEAD)
    options.setdefault("padding", (0, 1))
    options.setdefault("pad_edge", False)
    return _PlainTable(title=title, **options)


class _PlainTable:
    """A rich Table whose headers and cells are plain text (``[kg]`` is not markup)."""

    def __init__(self, **options) -> None:
        from rich.table import Table

        self.table = Table(**options)

    def add_column(self, header: str, **options) -> None:
        from rich.text import Text

        self.table.add_column(Text(header), **options)

    def add_row(self, *cells: str) -> None:
        from rich.text import Text

        self.table.add_row(*(Text(c) for c in cells))

    def __rich__(self):
        return self.table


def _clean(value: Any) -> Any:
    """Make a value JSON-safe: numpy to Python, non-finite floats to null."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return _clean(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def emit_json(obj: dict[str, Any]) -> None:
    """Print one JSON object on stdout."""
    sys.stdout.write(json.dumps(_clean(obj), allow_nan=False, ensure_ascii=False) + "\n")


def console():
    """A rich console on stdout."""
    from rich.console import Console

    return Console(highlight=False)


def note(message: str) -> None:
    """A line on stderr for the human (files written, hints); never on stdout."""
    sys.stderr.write(message + "\n")


def note_derived(vehicle: str | None) -> None:
    """One line on stderr when the vehicle rests on values derived from its file (what the
    file omits of the powertrain, :mod:`tractive.vehicle.derive`), naming them."""
    from ..vehicle.files import resolve_vehicle

    derived = resolve_vehicle(vehicle).derived
    if derived:
        note(f"note: {vehicle} omits {len(derived)} value{'s' if len(derived) > 1 else ''} this "
             f"result rests on, derived from what it gives: {', '.join(derived)} "
             f"(`tractive vehicles --show {vehicle}` lists every value and its source)")
