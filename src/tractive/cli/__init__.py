"""Command-line interface: ``tractive <command>``.

Bad input (an :class:`~tractive.errors.InputError` or a usage error) prints one ``error:`` line on
stderr and exits with status 2; an unexpected failure prints one ``error: internal error`` line and
exits with 1 (set ``TRACTIVE_DEBUG=1`` for the traceback).
"""

from __future__ import annotations

import os
import sys
import warnings

from ..errors import InputError
from . import accel, cycle, cycles, effort, report, vehicles, webapp  # noqa: F401  (register the commands)
from . import calibrate as _calibrate  # noqa: F401  (registers tractive calibrate)
from . import performance as _performance  # noqa: F401  (registers tractive performance)
from . import range as _range  # noqa: F401  (registers tractive range)
from . import roadload as _roadload  # noqa: F401  (registers tractive roadload)
from . import size as _size  # noqa: F401  (registers tractive size)
from . import sweep as _sweep  # noqa: F401  (registers tractive sweep)
from . import tradeoff as _tradeoff  # noqa: F401  (registers tractive tradeoff)
from ._app import OptionValueError, app, guard_path_options

guard_path_options(app)  # an empty --out, --csv, --plot or FILE is refused, never read as "."

__all__ = ["app", "main"]


def _kinds(exc: BaseException) -> set[str]:
    """Class names in the exception's MRO. Typer ships click either as a dependency or vendored
    (``typer._click``), so its exceptions are recognised by name, whichever module defines them."""
    return {cls.__name__ for cls in type(exc).__mro__}


#: numpy's floating-point warnings (the text of ``np.errstate`` categories).
_NUMPY_FLOAT_WARNINGS = r"(overflow|underflow|invalid value|divide by zero) encountered"


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``tractive`` console script.

    numpy's floating-point RuntimeWarnings never reach the user's stderr (bad input is refused
    before any arithmetic; the test suite checks that none is raised); ``TRACTIVE_DEBUG=1`` shows
    them, and the traceback of an internal error.
    """
    with warnings.catch_warnings():
        if not os.environ.get("TRACTIVE_DEBUG"):
            warnings.filterwarnings("ignore", message=_NUMPY_FLOAT_WARNINGS,
                                    category=RuntimeWarning)
        _main(argv)


def _main(argv: list[str] | None) -> None:
    try:
        # standalone_mode=False: typer returns the status of a ``typer.Exit`` (the server's, from
        # ``tractive app``) instead of exiting, and Ctrl-C in a command as Exit(130)
        code = _exit_status(app(args=argv, prog_name="tractive", standalone_mode=False))
    except (InputError, OptionValueError) as exc:
        _fail(str(exc), 2)
    except BrokenPipeError:
        sys.exit(0)
    except KeyboardInterrupt:
        _fail("interrupted", INTERRUPTED)
    except Exception as exc:
        kinds = _kinds(exc)
        if "NoArgsIsHelpError" in kinds:
            ctx = getattr(exc, "ctx", None)
            sys.stderr.write((ctx.get_help() if ctx is not None else "") + "\n")
            sys.exit(2)
        if "BadParameter" in kinds:
            _fail(_bad_parameter(exc, sys.argv[1:] if argv is None else argv), 2)
        if "UsageError" in kinds:
            _fail(exc.format_message().replace("\n", " "), 2)  # type: ignore[attr-defined]
        if "Abort" in kinds:
            _fail("aborted", INTERRUPTED)
        if "Exit" not in kinds:
            if os.environ.get("TRACTIVE_DEBUG"):
                raise
            _fail(f"internal error: {type(exc).__name__}: {exc} (set TRACTIVE_DEBUG=1 for "
                  "details)", 1)
        code = _exit_status(getattr(exc, "exit_code", 0))
    if code == INTERRUPTED:
        _fail("interrupted", INTERRUPTED)
    sys.exit(code)


#: The exit status after Ctrl-C (128 + SIGINT), as a shell gives it.
INTERRUPTED = 130


def _exit_status(returned: object) -> int:
    """The exit status for what ``app(..., standalone_mode=False)`` returned: the status of a
    ``typer.Exit`` (an int), or else a command's return value (None: success)."""
    if isinstance(returned, int) and not isinstance(returned, bool):
        return returned
    return 0


def _bad_parameter(exc: Exception, argv: list[str]) -> str:
    """click's message for a value it could not parse, with the value as typed: "Invalid value
    for '--step-kmh' = '1,5': Input should be a valid number, …" (click names the option, not
    the value)."""
    message = exc.format_message().replace("\n", " ")  # type: ignore[attr-defined]
    opts = getattr(getattr(exc, "param", None), "opts", None) or ()
    for i, arg in enumerate(argv):
        for opt in opts:
            if arg == opt and i + 1 < len(argv):
                value = argv[i + 1]
            elif arg.startswith(opt + "="):
                value = arg[len(opt) + 1:]
            else:
                continue
            head, sep, rest = message.partition(": ")
            return f"{head} = {value!r}{sep}{rest}" if sep else f"{message} (got {value!r})"
    return message


def _fail(message: str, code: int) -> None:
    line = " ".join(str(message).splitlines())  # always exactly one line
    sys.stderr.write(f"error: {line}\n")
    sys.exit(code)
