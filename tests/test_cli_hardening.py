"""The command line's edges: Ctrl-C and the exit status of ``tractive app``, cycle and vehicle files
that are huge, endless or start with a byte order mark, scheduler addresses, empty output paths,
a range of one value, ``vehicles --show``, the wind of ``effort`` and messages that name the option
the user typed. Each bad input gives one ``error:`` line, exit status 2 and nothing written.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import call_main, run_cli, tree
from tractive.cycles import read_cycle_csv
from tractive.cycles.csvfile import MAX_CYCLE_DURATION_S, MAX_CYCLE_FILE_BYTES
from tractive.errors import InputError
from tractive.studies.sweep.distributed import check_scheduler_address
from tractive.studies.sweep.grid import parse_vary
from tractive.vehicle.files import MAX_VEHICLE_FILE_BYTES, read_toml

CYCLE = "time_s,speed_kmh\n0,0\n10,50\n20,0\n"


def refused(*args: str, fragments: tuple[str, ...] = (), absent: tuple[str, ...] = ()) -> str:
    """Run ARGS in the current folder: one error line, exit 2, nothing written; the line."""
    before = tree(Path.cwd())
    run = run_cli(*args)
    run.assert_input_error(*fragments)
    assert "internal error" not in run.stderr
    for text in absent:
        assert text not in run.stderr, run.stderr
    assert tree(Path.cwd()) == before, "a file was written"
    return run.stderr.strip()


# ---- 1. Ctrl-C and the exit status of typer.Exit ---------------------------------------------

def _interrupt(*_args, **_kwargs):
    raise KeyboardInterrupt


def test_ctrl_c_in_a_command_exits_130_with_one_error_line(monkeypatch):
    # typer turns KeyboardInterrupt into Exit(130) and, with standalone_mode=False, returns it
    monkeypatch.setattr("tractive.vehicle.files.preset_names", _interrupt)
    code, out, err, _ = call_main(["vehicles"])
    assert code == 130, (code, out, err)
    assert err.strip() == "error: interrupted"


@pytest.mark.parametrize("returned, status", [(None, 0), (0, 0), (1, 1), (3, 3), (130, 130)])
def test_the_status_typer_returns_is_the_exit_status(monkeypatch, returned, status):
    monkeypatch.setattr("tractive.cli.app", lambda **_kwargs: returned)
    code, _out, err, _ = call_main(["anything"])
    assert code == status
    assert err == ("error: interrupted\n" if status == 130 else "")


def test_a_real_sigint_during_a_command_exits_130(tmp_path):
    # the command sends itself SIGINT and waits for it: no race with a parent's timing
    script = (
        "import os, signal, time\n"
        "import tractive.vehicle.files as files\n"
        "def wait(*a, **k):\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "    while True:\n"
        "        time.sleep(1)\n"
        "files.preset_names = wait\n"
        "from tractive.cli import main\n"
        "main(['vehicles'])\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "TRACTIVE_DEBUG"}
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=600, check=False)
    assert proc.returncode == 130, proc.stderr
    assert [line for line in proc.stderr.splitlines() if line.strip()] == ["error: interrupted"]
    assert proc.stdout == ""


@pytest.fixture
def fake_server(monkeypatch):
    """``tractive app`` with a server that ends at once with the status given."""
    status = {}
    monkeypatch.setattr("tractive.app.streamlit_command", lambda host, port: ["server"])
    monkeypatch.setattr("tractive.cli.webapp.serve", lambda command: status["code"])
    return status


def test_app_exits_with_the_servers_status(fake_server):
    fake_server["code"] = 1  # e.g. Streamlit could not bind the port
    code, _out, err, _ = call_main(["app", "--port", "8600"])
    assert code == 1
    assert "error: the app's server (Streamlit) stopped with exit status 1" in err
    fake_server["code"] = 0  # stopped by Ctrl-C: serve() says 0
    code, _out, err, _ = call_main(["app", "--port", "8600"])
    assert code == 0
    assert "error" not in err


def test_serve_returns_the_servers_exit_status():
    from tractive.cli.webapp import serve

    assert serve([sys.executable, "-c", "raise SystemExit(3)"]) == 3
    killed = "import os, signal; os.kill(os.getpid(), signal.SIGKILL)"
    assert serve([sys.executable, "-c", killed]) == 128 + signal.SIGKILL


# ---- 2. and 3. cycle and vehicle files: duration, size, not a regular file, BOM --------------

def test_a_cycle_of_two_billion_seconds_is_refused_at_the_file(in_tmp):
    (in_tmp / "huge.csv").write_text("time_s,speed_kmh\n0,0\n1e9,50\n2e9,0\n")
    line = refused("cycle", "--cycle", "huge.csv",
                   fragments=("huge.csv", "time_s", "2e+09 s", f"{MAX_CYCLE_DURATION_S:,.0f} s"))
    assert "MemoryError" not in line
    with pytest.raises(InputError, match="at most 1,000,000 s"):
        read_cycle_csv(in_tmp / "huge.csv")


def test_a_cycle_just_within_the_duration_is_read(tmp_path):
    path = tmp_path / "long.csv"
    path.write_text(f"time_s,speed_kmh\n0,0\n{MAX_CYCLE_DURATION_S / 2:g},50\n"
                    f"{MAX_CYCLE_DURATION_S:g},0\n")
    assert read_cycle_csv(path).time_s[-1] == MAX_CYCLE_DURATION_S


def test_a_cycle_with_too_many_rows_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr("tractive.cycles.csvfile.MAX_CYCLE_SAMPLES", 3)
    path = tmp_path / "rows.csv"
    path.write_text("time_s,speed_kmh\n0,0\n1,5\n2,5\n3,0\n")
    with pytest.raises(InputError, match="4 data rows, expected at most 3"):
        read_cycle_csv(path)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero here")
@pytest.mark.parametrize("args, kind", [
    (("cycle", "--cycle", "/dev/zero"), "CSV file"),
    (("effort", "--vehicle", "/dev/zero"), "TOML file"),
    (("performance", "--vehicle", "/dev/zero"), "TOML file"),
])
def test_dev_zero_is_not_read(in_tmp, args, kind):
    refused(*args, fragments=("/dev/zero", "not a regular file", kind))


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")
def test_a_named_pipe_is_refused_without_waiting_for_a_writer(in_tmp):
    os.mkfifo(in_tmp / "pipe.csv")
    refused("cycle", "--cycle", "pipe.csv", fragments=("pipe.csv", "not a regular file"))
    with pytest.raises(InputError, match="not a regular file"):
        read_toml(in_tmp / "pipe.csv")


@pytest.mark.parametrize("name, args, limit", [
    ("big.csv", ("cycle", "--cycle", "big.csv"), MAX_CYCLE_FILE_BYTES),
    ("big.toml", ("effort", "--vehicle", "big.toml"), MAX_VEHICLE_FILE_BYTES),
])
def test_a_file_above_the_size_limit_is_refused_before_it_is_read(in_tmp, name, args, limit):
    with open(in_tmp / name, "wb") as fh:  # sparse: no disk space, no time
        fh.truncate(limit + 1)
    refused(*args, fragments=(name, f"{limit + 1:,} bytes", "at most", "MiB"))


def test_the_size_limit_is_read_at_each_call(tmp_path, monkeypatch):
    monkeypatch.setattr("tractive.cycles.csvfile.MAX_CYCLE_FILE_BYTES", 10)
    path = tmp_path / "c.csv"
    path.write_text(CYCLE)
    with pytest.raises(InputError, match=f"c.csv: {len(CYCLE)} bytes, expected a CSV file of at "
                                         "most 10 bytes"):
        read_cycle_csv(path)


def test_a_vehicle_file_with_a_byte_order_mark_is_read(in_tmp):
    (in_tmp / "bom.toml").write_bytes(b"\xef\xbb\xbfmass_kg = 1234.0\n")
    assert read_toml(in_tmp / "bom.toml") == {"mass_kg": 1234.0}
    run = run_cli("vehicles", "--show", "bom.toml", "--json")
    assert run.returncode == 0, run.stderr
    assert run.json()["parameters"]["mass_kg"] == {"value": 1234.0, "source": "file"}


def test_a_byte_order_mark_in_the_middle_is_still_malformed(in_tmp):
    (in_tmp / "bad.toml").write_bytes(b"mass_kg = 1500.0\n\xef\xbb\xbfname = 'x'\n")
    refused("effort", "--vehicle", "bad.toml", fragments=("bad.toml", "malformed TOML"))


# ---- 4. scheduler addresses ------------------------------------------------------------------

@pytest.mark.parametrize("args", [
    ("sweep", "--vary", "mass_kg=1200,1300", "--scheduler", "foo"),
    ("tradeoff", "battery", "--scheduler", "foo"),
    ("tradeoff", "gear", "--gear", "7,8", "--scheduler", "foo"),
])
def test_a_malformed_scheduler_address_is_refused_before_work(in_tmp, args):
    refused(*args, fragments=("--scheduler 'foo'", "HOST:PORT", "tcp://127.0.0.1:8786"),
            absent=("ValueError",))


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "127.0.0.1:8786", "tls://host:1",
                                     "tcp://[::1]:8786", "tcp://scheduler-1.example.org:65535",
                                     "inproc://10.0.0.1/1234/1"])
def test_well_formed_scheduler_addresses_pass(address):
    assert check_scheduler_address(address) == address


@pytest.mark.parametrize("address", ["foo", "", "tcp://", "tcp://host", "tcp://host:0",
                                     "tcp://host:65536", "host:port", "tcp://a b:1", "::1:8786"])
def test_malformed_scheduler_addresses_are_input_errors(address):
    with pytest.raises(InputError, match="--scheduler"):
        check_scheduler_address(address)


# ---- 5. empty output paths -------------------------------------------------------------------

@pytest.mark.parametrize("args, expected", [
    (("report", "--out", ""), "--out '': expected a folder name"),
    (("effort", "--study", "lecture", "--out", ""), "--out '': expected a folder name"),
    (("effort", "--study", "lecture", "--out="), "--out '': expected a folder name"),
    (("effort", "--csv", ""), "--csv '': expected a file name"),
    (("cycle", "--csv", ""), "--csv '': expected a file name"),
    (("cycle", "--plot", ""), "--plot '': expected a file name"),
    (("sweep", "--vary", "mass_kg=1200,1300", "--out", ""), "--out '': expected a file name"),
    (("accel", "--plot", ""), "--plot '': expected a file name"),
    (("roadload", "fit", "", "--mass-kg", "1500"), "FILE '': expected a file name"),
])
def test_an_empty_path_is_refused_not_taken_for_the_current_folder(in_tmp, args, expected):
    line = refused(*args)
    assert line == f"error: {expected}"


def test_path_options_keep_their_help_placeholder():
    run = run_cli("report", "--help")
    assert run.returncode == 0
    assert "--out <path>" in run.stdout


# ---- 7. a range of one value -----------------------------------------------------------------

def test_a_range_of_count_1_that_would_never_reach_stop_is_refused(in_tmp):
    refused("sweep", "--vary", "mass_kg=1200:2000:1",
            fragments=("--vary mass_kg=1200:2000:1", "COUNT = 1", "a COUNT from 2"))
    refused("tradeoff", "battery", "--energy-kwh", "10:20:1",
            fragments=("--energy-kwh 10:20:1", "COUNT = 1", "a COUNT from 2"),
            absent=("mass_kg",))
    assert parse_vary("mass_kg=1500:1500:1")[1].tolist() == [1500.0]
    assert parse_vary("mass_kg=1200:2000:2")[1].tolist() == [1200.0, 2000.0]


# ---- 8. vehicles --show ----------------------------------------------------------------------

@pytest.mark.parametrize("value, fragment", [("nosuch", "--show 'nosuch': no such file or preset"),
                                             ("", "--show '': empty")])
def test_vehicles_show_names_show(in_tmp, value, fragment):
    refused("vehicles", "--show", value, fragments=(fragment,), absent=("--vehicle",))


# ---- 9. effort's wind ------------------------------------------------------------------------

def test_effort_is_in_still_air_unless_wind_kmh_is_given(in_tmp):
    (in_tmp / "windy.toml").write_text("[environment]\nwind_speed_mps = 5.0\n")
    windy = run_cli("effort", "--vehicle", "windy.toml", "--json").json()
    still = run_cli("effort", "--vehicle", "windy.toml", "--wind-kmh", "0", "--json").json()
    breeze = run_cli("effort", "--vehicle", "windy.toml", "--wind-kmh", "18", "--json").json()
    assert windy["power_aero_w"] == still["power_aero_w"]
    assert breeze["power_aero_w"][-1] > still["power_aero_w"][-1]
    lecture = run_cli("effort", "--json").json()  # the lecture's car: unchanged, P_AD 7.66 kW
    assert lecture["power_aero_w"] == still["power_aero_w"]
    assert lecture["power_aero_w"][-1] == pytest.approx(7662.47, abs=0.01)
    refused("effort", "--study", "lecture", "--out", "study", "--wind-kmh", "0",
            fragments=("--wind-kmh: not used with --study",))


# ---- 10. messages name the option, in its unit -----------------------------------------------

@pytest.mark.parametrize("args, fragments, absent", [
    (("range", "--road-load", "1e9,0,1", "--method", "epa"),
     ("--road-load '1e9,0,1'", "a_n = 1e+09", "≤ 50000"), ("RoadLoad",)),
    (("roadload", "estimate", "100,1,0.02", "--mass-kg", "0"),
     ("--mass-kg = 0",), ("mass_kg",)),
    (("roadload", "estimate", "100,1,0.02", "--mass-kg", "1500", "--gravity", "0"),
     ("--gravity = 0",), ("gravity_mps2",)),
    (("tradeoff", "motor", "--power-kw", "0.001,1"),
     ("--power-kw = 0.001", "≥ 0.1 kW"), ("peak_power_w",)),
    (("tradeoff", "battery", "--energy-kwh", "0.01,1"),
     ("--energy-kwh = 0.01", "≥ 0.05 kWh"), ("usable_energy_kwh",)),
    (("tradeoff", "gear", "--gear", "0.01,8"), ("--gear = 0.01", "≥ 0.1"), ("gear_ratio",)),
])
def test_messages_name_the_option_the_user_typed(in_tmp, args, fragments, absent):
    refused(*args, fragments=fragments, absent=absent)


def test_the_python_api_s_trade_off_checks_the_scheduler_address():
    """The trade-off study's own Dask connection (its performance columns) checks the address
    as the sweep's does, from the Python API too."""
    from tractive.errors import InputError
    from tractive.studies.sweep.distributed import connect

    with pytest.raises(InputError, match="--scheduler"):
        connect("foo")


# ---- a value click cannot parse, an output under a file ---------------------------------------

@pytest.mark.parametrize("args, typed", [
    (("effort", "--speed-max-kmh", "abc"), "'abc'"),
    (("effort", "--step-kmh=1,5"), "'1,5'"),
    (("accel", "--target-kmh", "fast"), "'fast'"),
])
def test_a_value_that_is_not_a_number_is_quoted(in_tmp, args, typed):
    """click names the option it could not parse; the message names the value as typed too."""
    line = refused(*args, fragments=(typed, "valid number"))
    assert line.count("error:") == 1


def test_an_output_under_a_file_says_the_file_is_not_a_folder(in_tmp):
    (in_tmp / "car.toml").write_text("mass_kg = 1500\n")
    line = refused("effort", "--csv", "car.toml/x.csv", fragments=("'car.toml' is not a folder",))
    assert "does not exist" not in line
