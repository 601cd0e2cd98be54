"""Writing outputs all or nothing, and checking output paths before any work; reading an input
file within a size limit.

No physics here. Everything written goes to a temporary file in the target folder first and is
moved into place only when complete, so a failure never leaves a partial file; a path is checked
(a known suffix, a folder that can be written) before the work that fills it starts. An input file
is read only if it is a regular file of a bounded size (:func:`read_input_file`).
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import stat
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = [
    "FORMAT_LIBRARIES",
    "atomic_path",
    "check_output_folder",
    "check_output_path",
    "created_folder",
    "read_input_file",
    "show_path",
    "write_all",
    "write_atomic",
]


#: What each output format needs beyond the core dependencies: suffix -> (module, install hint).
FORMAT_LIBRARIES = {".parquet": ("pyarrow", "pip install pyarrow")}


def show_path(path: str | os.PathLike[str]) -> str:
    """A path quoted for a one-line message (a newline or a control character shown escaped)."""
    return repr(os.fspath(path))


def read_input_file(path: str | os.PathLike[str], label: str, kind: str, max_bytes: int) -> bytes:
    """The content of the input file *path*, which must be a regular file of at most *max_bytes*.

    A device, a pipe or a socket is refused before it is opened (``/dev/zero`` never ends, a
    pipe would wait for a writer), and so is a file larger than *max_bytes*, before it is read.

    Parameters
    ----------
    path : path
        The file.
    label : str
        How the messages name it (the path as the user gave it).
    kind : str
        What was expected, for the messages (``"CSV file"``).
    max_bytes : int
        The largest accepted size [bytes].

    Raises
    ------
    InputError
        One line naming *label*: the file is missing, a folder, not a regular file, too large or
        unreadable.
    """
    info = _input_stat(path, label)
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{label}: is a folder, expected a {kind}")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{label}: not a regular file (a device, pipe or socket), expected a "
                         f"{kind}")
    if info.st_size > max_bytes:
        raise InputError(f"{label}: {info.st_size:,} bytes, expected a {kind} of at most "
                         f"{_size(max_bytes)}")
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:  # gone or changed since the check, or unreadable
        raise InputError(f"{label}: cannot read ({exc.strerror or type(exc).__name__})") from None
    if len(data) > max_bytes:  # it grew after the check
        raise InputError(f"{label}: grew beyond {_size(max_bytes)} while it was read, expected a "
                         f"{kind} of at most {_size(max_bytes)}")
    return data


def _input_stat(path: str | os.PathLike[str], label: str) -> os.stat_result:
    try:
        return os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{label}: file not found") from None
    except OSError as exc:
        raise InputError(f"{label}: cannot read ({exc.strerror or type(exc).__name__})") from None
    except ValueError as exc:  # a NUL in the name (only from Python: argv cannot hold one)
        raise InputError(f"{label}: not a valid file name ({exc})") from None


def _size(n_bytes: int) -> str:
    """A size in binary units for a message: ``64 MiB``."""
    for unit, factor in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n_bytes >= factor:
            return f"{n_bytes / factor:g} {unit}"
    return f"{n_bytes} bytes"


def _probe_writable(folder: Path, option: str, shown: str) -> None:
    """Create and remove a file in *folder*: the only honest test that it can be written."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".tractive-probe.", dir=folder)
    except OSError as exc:
        raise InputError(f"{option} {shown}: cannot write into folder {show_path(folder)} "
                         f"({exc.strerror or type(exc).__name__})") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)


def check_output_path(path: str | os.PathLike[str], suffixes: tuple[str, ...], option: str) -> Path:
    """Validate an output path before any work: a file name with a known suffix, in an existing
    folder that can be written, not itself a folder, and the libraries its format needs installed.

    Parameters
    ----------
    path : path
        Where the user wants the file.
    suffixes : tuple of str
        Accepted suffixes, lower case with the dot (``(".png", ".svg")``).
    option : str
        The flag that gave it, for the message (``--plot``).

    Raises
    ------
    InputError
        Naming *option*, the path and what is wrong with it.
    """
    text = os.fspath(path)
    shown = show_path(text)
    if not text.strip():
        raise InputError(f"{option} {shown}: expected a file name ending in "
                         f"{' or '.join(suffixes)}")
    p = Path(text)
    if p.suffix.lower() not in suffixes:
        raise InputError(
            f"{option} {shown}: unknown file type {p.suffix or '(none)'!r}; "
            f"expected {' or '.join(suffixes)}"
        )
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        if parent.exists():
            raise InputError(f"{option} {shown}: {show_path(parent)} is not a folder")
        raise InputError(f"{option} {shown}: folder {show_path(parent)} does not exist")
    if p.is_dir():
        raise InputError(f"{option} {shown}: is a folder, expected a file name")
    if p.exists() and not p.is_file():
        raise InputError(f"{option} {shown}: exists and is not a regular file")
    _probe_writable(parent, option, shown)
    need = FORMAT_LIBRARIES.get(p.suffix.lower())
    if need is not None and importlib.util.find_spec(need[0]) is None:
        raise InputError(f"{option} {shown}: writing {p.suffix} needs {need[0]}, which is not "
                         f"installed; expected `{need[1]}` or another file type")
    return p


def check_output_folder(path: str | os.PathLike[str], option: str,
                        files: tuple[str, ...] = (), folders: tuple[str, ...] = ()) -> Path:
    """Validate an output folder before any work: it is a folder that can be written, or it can
    be created (its nearest existing ancestor is a writable folder); the *files* and *folders*
    to be written inside it are not something else already.

    Raises
    ------
    InputError
        Naming *option*, the path and what is wrong with it.
    """
    text = os.fspath(path)
    shown = show_path(text)
    if not text.strip():
        raise InputError(f"{option} {shown}: expected a folder name")
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise InputError(f"{option} {shown}: exists and is not a folder")
    existing = out
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent if str(existing.parent) else Path(".")
    if not existing.is_dir():
        raise InputError(f"{option} {shown}: {show_path(existing)} is not a folder")
    _probe_writable(existing, option, shown)
    for name in files:
        target = out / name
        if target.exists() and not target.is_file():
            raise InputError(f"{option} {shown}: {show_path(target)} exists and is not a file")
    for name in folders:
        target = out / name
        if target.exists() and not target.is_dir():
            raise InputError(f"{option} {shown}: {show_path(target)} exists and is not a folder")
        if target.is_dir():
            _probe_writable(target, option, shown)
    return out


@contextlib.contextmanager
def created_folder(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Create the folder *path* (and its missing parents) for the block; if the block fails,
    remove again the folders it created (they are empty: the writes are all or nothing)."""
    out = Path(path)
    made = []
    probe = out
    while not probe.exists() and probe.parent != probe:
        made.append(probe)
        probe = probe.parent
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{show_path(out)}: cannot create the folder "
                         f"({exc.strerror or type(exc).__name__})") from None
    try:
        yield out
    except BaseException:
        for folder in made:
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to *path*; move it onto *path* only if the block succeeds."""
    with _staged([Path(path)]) as (tmp,):
        yield tmp


@contextlib.contextmanager
def _staged(targets: Sequence[Path]) -> Iterator[list[Path]]:
    """Temporary files next to each target; on success of the block all are moved into place
    together (a target that existed before is restored if a later move fails), on failure all
    are removed."""
    temps: list[Path] = []
    try:
        for target in targets:
            folder = target.parent if str(target.parent) else Path(".")
            try:
                fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                           dir=folder)
            except OSError as exc:
                raise InputError(f"{show_path(target)}: cannot write "
                                 f"({exc.strerror or type(exc).__name__})") from None
            os.close(fd)
            temps.append(Path(tmp))
        try:
            yield temps
        except OSError as exc:
            raise InputError(f"{show_path(targets[0])}: writing failed "
                             f"({exc.strerror or type(exc).__name__}); nothing was written"
                             ) from None
        mode = 0o666 & ~_umask()  # mkstemp makes 0600 files; give the usual 0666 less umask
        for tmp in temps:
            if tmp.exists():
                os.chmod(tmp, mode)
        _move_all(temps, list(targets))
    finally:
        for tmp in temps:
            with contextlib.suppress(OSError):
                tmp.unlink()


def _move_all(temps: list[Path], targets: list[Path]) -> None:
    """Move each temporary file onto its target; if one move fails, undo the earlier ones."""
    done: list[tuple[Path, Path | None]] = []  # (target, backup of what it replaced)
    target = targets[0]
    try:
        for tmp, target in zip(temps, targets, strict=True):
            backup = None
            if target.exists():
                backup = target.with_name(f".{target.name}.{os.getpid()}.bak")
                try:
                    os.link(target, backup)
                except OSError:
                    backup = None
            os.replace(tmp, target)
            done.append((target, backup))
    except OSError as exc:
        for target, backup in reversed(done):
            with contextlib.suppress(OSError):
                if backup is not None:
                    os.replace(backup, target)
                else:
                    target.unlink()
        raise InputError(f"{show_path(target)}: writing failed "
                         f"({exc.strerror or type(exc).__name__}); nothing was written") from None
    finally:
        for _, backup in done:
            if backup is not None:
                with contextlib.suppress(OSError):
                    backup.unlink()


def write_all(items: Sequence[tuple[str | os.PathLike[str], Callable[[Path], Any]]]) -> list[Path]:
    """Write several files all-or-nothing: each ``writer(tmp_path)`` writes a temporary file next
    to its target; only when every writer has succeeded are they all moved into place.

    Returns
    -------
    list of Path
        The targets, in the order given.
    """
    targets = [Path(p) for p, _ in items]
    if len(set(targets)) != len(targets):
        twice = sorted({show_path(t) for t in targets if targets.count(t) > 1})
        raise InputError(f"{', '.join(twice)}: the same output path is given twice; expected a "
                         "different file for each output")
    if not targets:
        return []
    with _staged(targets) as temps:
        for (_, writer), tmp, target in zip(items, temps, targets, strict=True):
            try:
                writer(tmp)
            except OSError as exc:
                raise InputError(f"{show_path(target)}: writing failed "
                                 f"({exc.strerror or type(exc).__name__}); nothing was written"
                                 ) from None
    return targets


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> Path:
    """Call ``writer(tmp_path)`` and move the result onto *path* atomically."""
    return write_all([(path, writer)])[0]
