"""Vehicle files: reading vehicle files and presets, writing a vehicle back as a file.

No physics here. Everything read is validated before it is returned (through
:func:`tractive.vehicle.derive.resolve`); a vehicle file is written atomically
(:func:`tractive.outputs.write_atomic`).
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import InputError, fmt
from ..outputs import write_atomic
from ..outputs.files import read_input_file
from .derive import ResolvedVehicle, resolve
from .params import Vehicle

__all__ = [
    "load_vehicle",
    "preset_names",
    "read_toml",
    "resolve_vehicle",
    "vehicle_toml",
    "write_vehicle_file",
]

PRESET_PACKAGE = "tractive.vehicle.presets"
#: Largest vehicle file read [bytes] (a preset is about 2 KiB; a large efficiency map some 100 KiB).
MAX_VEHICLE_FILE_BYTES = 4 * 2**20


def preset_names() -> list[str]:
    """Names of the built-in vehicle presets (``lecture`` first)."""
    names = sorted(
        p.name.removesuffix(".toml")
        for p in resources.files(PRESET_PACKAGE).iterdir()
        if p.name.endswith(".toml")
    )
    return sorted(names, key=lambda n: (n != "lecture", n))


def read_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML file, turning every failure into one :class:`InputError` line.

    The file must be a regular file of at most :data:`MAX_VEHICLE_FILE_BYTES`, in UTF-8 (a byte
    order mark, as some Windows editors write, is skipped).
    """
    name = _name(path)
    raw = read_input_file(path, name, "TOML file", MAX_VEHICLE_FILE_BYTES)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{name}: not UTF-8 text, expected a TOML file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{name}: malformed TOML ({' '.join(str(exc).split())})") from None
    except RecursionError:
        raise InputError(f"{name}: malformed TOML (nested too deeply)") from None


def _name(path: str | os.PathLike[str]) -> str:
    """A file name for the start of a message: as given, unless it holds a control character
    (a newline would split the one-line message), then quoted with escapes."""
    text = os.fspath(path)
    return text if text.isprintable() else repr(text)


def load_vehicle(source: str | os.PathLike[str] | Vehicle | None = None) -> Vehicle:
    """Load a vehicle from a TOML file or a preset name (:func:`resolve_vehicle`'s vehicle).

    What the file omits of the powertrain is derived from what it gives
    (:mod:`tractive.vehicle.derive`); :func:`resolve_vehicle` also says which values were derived.

    Parameters
    ----------
    source : str, path, Vehicle or None
        A path to a vehicle file, the name of a preset (``tractive vehicles`` lists them;
        case-insensitive), a :class:`Vehicle` (returned as is) or None for the default
        (``lecture``) vehicle.

    Returns
    -------
    Vehicle
        The validated vehicle.

    Raises
    ------
    InputError
        The file is missing or malformed, a key is unknown, a value has the wrong type or is out of
        range, or the name is neither a file nor a preset.
    """
    if isinstance(source, Vehicle):
        return source
    return resolve_vehicle(source).vehicle


def resolve_vehicle(source: str | os.PathLike[str] | Vehicle | None = None, *,
                    option: str = "--vehicle") -> ResolvedVehicle:
    """Load a vehicle as :func:`load_vehicle` does, with the source of every parameter: given
    in the file, derived from it (:mod:`tractive.vehicle.derive`), or the default.

    A :class:`Vehicle` passed in is returned with every parameter counted as given. *option* is
    the flag that gave *source*, named when it is neither a file nor a preset.
    """
    if isinstance(source, Vehicle):
        return resolve(source.to_dict(), source="")
    if source is None:
        source = "lecture"
    if not isinstance(source, (str, os.PathLike)):
        raise InputError(f"{option} {fmt(source)}: expected a vehicle file, a preset name or a "
                         "tractive.Vehicle")
    text = os.fspath(source)
    if not isinstance(text, str):
        text = os.fsdecode(text)
    if not text.strip():
        raise InputError(f"{option} {text!r}: empty; expected a vehicle file or a preset name "
                         f"({', '.join(preset_names())})")
    path = Path(text)
    looks_like_path = path.suffix.lower() == ".toml" or os.sep in text or path.exists()
    if not looks_like_path:
        key = text.strip().lower()
        if key in preset_names():
            resource = resources.files(PRESET_PACKAGE) / f"{key}.toml"
            data = tomllib.loads(resource.read_text(encoding="utf-8"))
            return resolve(data, source=f"preset {key}")
        raise InputError(
            f"{option} {text!r}: no such file or preset; presets: {', '.join(preset_names())}"
        )
    return resolve(read_toml(path), source=_name(path))


def _drop_none(node: Any) -> Any:
    if isinstance(node, dict):
        return {k: _drop_none(v) for k, v in node.items() if v is not None}
    if isinstance(node, (list, tuple)):
        return [_drop_none(v) for v in node]
    return node


def vehicle_toml(vehicle: Vehicle, header: Sequence[str] = ()) -> str:
    """The vehicle as a vehicle file (TOML text), every value explicit (so nothing is derived
    when it is read back), after *header* as comment lines."""
    import tomli_w

    data = _drop_none(vehicle.to_dict())
    top = {k: v for k, v in data.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    lines = [f"# {h}" for h in header]
    return "\n".join(lines) + ("\n" if lines else "") + tomli_w.dumps({**top, **tables})


def write_vehicle_file(path: str | os.PathLike[str], vehicle: Vehicle,
                       header: Sequence[str] = ()) -> Path:
    """Write a vehicle file atomically (:func:`write_atomic`); it loads back to the same
    vehicle."""
    text = vehicle_toml(vehicle, header)
    return write_atomic(path, lambda p: Path(p).write_text(text, encoding="utf-8"))
