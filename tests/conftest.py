"""Shared test helpers: run the real console script in a subprocess."""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import settings

# No wall-clock limits in tests: hypothesis's default deadline (200 ms an example) fails a correct
# test on a loaded machine. Tests that set their own settings keep them. Derandomized: each run
# tries the same examples (a seed from each test), so that a fresh clone passes every time; new
# corners are searched for on purpose (another profile, more examples), not by CI's luck.
settings.register_profile("tractive", deadline=None, derandomize=True)
settings.load_profile("tractive")

#: Every loss of a vehicle off (the vehicle-file keys), for conservation checks: the battery's
#: energy is then the integral of the wheel power.
LOSSLESS = {
    "drivetrain.gear_efficiency": 1.0,
    "motor.losses.copper_loss_w_per_nm": 0.0,
    "motor.losses.iron_fraction": 0.0,
    "motor.losses.windage_fraction": 0.0,
    "motor.losses.constant_loss_w_per_nm": 0.0,
    "battery.internal_resistance_ohm": 0.0,
    "regen.driven_axle_braking_share": 1.0,
    "regen.fade_full_speed_mps": 0.0,
    "regen.fade_zero_speed_mps": 0.0,
    "auxiliary.power_w": 0.0,
    "charger.efficiency": 1.0,
}


def pytest_configure(config: pytest.Config) -> None:
    """With pytest-xdist (``-n N``), compile the engine's kernels once, before the workers start.

    On a fresh clone numba's cache is empty, and every worker that needs a kernel before another
    has written it compiles it again (about 90 CPU-seconds for each model's kernels); two
    processes fill the cache side by side instead (tests/_warm_engine.py) and the workers load it.
    A warm-up that fails stops the session with its error (a broken warm-up would otherwise
    only make the suite slower).
    """
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    script = Path(__file__).with_name("_warm_engine.py")
    procs = [(model, subprocess.Popen([sys.executable, str(script), model],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                      text=True)) for model in ("backward", "forward")]
    for model, proc in procs:
        try:
            _, err = proc.communicate(timeout=900)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise pytest.UsageError(f"{script.name} {model}: no answer in 900 s") from None
        if proc.returncode != 0:
            last = (err.strip().splitlines() or ["(no message)"])[-1]
            raise pytest.UsageError(f"{script.name} {model} failed: {last}")


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str

    def json(self) -> dict:
        return json.loads(self.stdout)

    def assert_input_error(self, *fragments: str) -> None:
        """Exit 2, exactly one stderr line starting with 'error:', no traceback, nothing on stdout."""
        assert self.returncode == 2, (self.returncode, self.stdout, self.stderr)
        lines = [line for line in self.stderr.splitlines() if line.strip()]
        assert len(lines) == 1, self.stderr
        assert lines[0].startswith("error: "), self.stderr
        assert "Traceback" not in self.stderr
        for fragment in fragments:
            assert fragment in lines[0], (fragment, lines[0])


_DEFAULT_FILTERS = (  # what a fresh `python` prints: Python's default warning filters
    ("ignore", DeprecationWarning), ("ignore", PendingDeprecationWarning),
    ("ignore", ImportWarning), ("ignore", ResourceWarning),
)


def run_cli(*args: str, cwd: str | os.PathLike[str] | None = None, columns: int = 120,
            process: bool = False) -> Run:
    """Run the ``tractive`` command line with ARGS; its exit status, stdout and stderr.

    By default the real entry point (``tractive.cli.main``, what the console script calls) runs in
    this process, with stdout and stderr captured, the terminal width set by ``COLUMNS``, the
    working directory ``cwd`` and Python's default warning filters, whose warnings are written to
    stderr as a fresh interpreter would: a subprocess each would cost about a second of imports
    per call, minutes over the suite. ``process=True`` (or ``TRACTIVE_TEST_SUBPROCESS=1`` for
    every call) runs ``python -m tractive ARGS`` in a subprocess instead: the tests that are about
    the process itself (console script, nothing but one line on stderr) use it.
    """
    if process or os.environ.get("TRACTIVE_TEST_SUBPROCESS"):
        env = {**os.environ, "COLUMNS": str(columns)}
        env.pop("TRACTIVE_DEBUG", None)
        proc = subprocess.run(
            [sys.executable, "-m", "tractive", *args],
            capture_output=True, text=True, cwd=cwd, env=env, timeout=600, check=False,
        )
        return Run(proc.returncode, proc.stdout, proc.stderr)
    return _run_in_process(list(args), cwd, columns)


def _run_in_process(argv: list[str], cwd, columns: int) -> Run:
    code, out, err, caught = call_main(argv, cwd=cwd, columns=columns)
    text = err + "".join(
        warnings.formatwarning(w.message, w.category, w.filename, w.lineno, w.line)
        for w in caught)
    return Run(code, out, text)


def call_main(argv: list[str], *, cwd=None, columns: int | None = None,
              every_warning: bool = False) -> tuple[int, str, str, list[warnings.WarningMessage]]:
    """Call ``tractive.cli.main(argv)`` in this process: (exit status, stdout, stderr, warnings).

    ``TRACTIVE_DEBUG`` is unset, ``COLUMNS`` set to *columns* (when given) and the working
    directory *cwd* (when given) for the call, and restored after it. The warnings raised are
    recorded under Python's default filters, or every one of them with *every_warning*.
    """
    from tractive.cli import main

    out, err = io.StringIO(), io.StringIO()
    saved = {k: os.environ.get(k) for k in ("COLUMNS", "TRACTIVE_DEBUG")}
    if columns is not None:
        os.environ["COLUMNS"] = str(columns)
    os.environ.pop("TRACTIVE_DEBUG", None)
    try:
        with contextlib.ExitStack() as stack:
            if cwd is not None:
                stack.enter_context(contextlib.chdir(cwd))
            caught = stack.enter_context(warnings.catch_warnings(record=True))
            warnings.resetwarnings()
            warnings.simplefilter("always" if every_warning else "default")
            if not every_warning:
                for action, category in _DEFAULT_FILTERS:
                    warnings.filterwarnings(action, category=category)
            stack.enter_context(contextlib.redirect_stdout(out))
            stack.enter_context(contextlib.redirect_stderr(err))
            try:
                main(argv)
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close("all")
    return code, out.getvalue(), err.getvalue(), list(caught)


@pytest.fixture
def cli():
    return run_cli


def tree(root: Path) -> set[str]:
    """Every path below *root*, relative to it (what a failed command must not have written)."""
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run in a fresh folder, without TRACTIVE_DEBUG, the terminal 120 columns wide."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("TRACTIVE_DEBUG", raising=False)
    monkeypatch.setenv("COLUMNS", "120")
    return tmp_path


def skip_or_fail(reason: str) -> None:
    """Skip a test whose tools are missing here, but fail in CI, where they must be installed."""
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI must install it: see .ci/run)")
    pytest.skip(reason)
