# SPDX-License-Identifier: BSD-3-Clause
"""tools/launch (tools/dmpfield_tools/launch.py) without the real nodes or a bus:

- the command line: parse_args and validate on every option, and tools/launch itself on each
  bad input (exit 2, one line naming the option, its value and what was expected);
- the orchestration on stand-in nodes (fake_node.py as $DMPFIELD_BIN): start order, which
  lines reach the terminal and the logs, the summary line, the exit codes of a done run, of a
  failed child and of a missing summary, SIGTERM to the launch, a child that ignores SIGTERM.

The closed loops through tools/launch with the real nodes are the integration tests
(tests/integration/launch_test.cpp and the others that call start_launch)."""

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from dmpfield_tools import launch

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
LAUNCH = ROOT / "tools" / "launch"
CONFIG = str(ROOT / "config" / "iiwa_6dof.yaml")
NODES = ("dmp-logger", "dmp-monitor", "dmp-planner", "iiwa-sim")


# --- the command line, in process -----------------------------------------------------------


def test_defaults() -> None:
    options = launch.parse_args([CONFIG], ROOT)
    assert options.config == CONFIG
    assert options.sim_config == str(ROOT / "config" / "sim.yaml")
    assert (options.protocol, options.sim) == ("dmpfield", "ode")
    assert not (options.lockstep or options.isolated or options.view)
    assert options.sim_args == []
    options = launch.validate(options)
    assert options.timeout_s == "120"
    assert launch.validate(launch.parse_args([CONFIG, "--lockstep"], ROOT)).timeout_s == "60"


def test_every_option_is_read(tmp_path: Path) -> None:
    key = tmp_path / "k.key"
    key.write_text("x")
    argv = [
        "--lockstep",
        "--log",
        "run.lcm",
        "--lcm-url",
        "udpm://239.255.76.67:7667?ttl=0",
        "--isolated",
        "--sim-config",
        CONFIG,
        "--timeout",
        "7.5",
        "--rt-priority",
        "50",
        "--sim-arg",
        "--drop-status",
        "--view",
        "--sim-arg",
        "0.2",
        "--protocol",
        "dmpfield",
        "--sim",
        "ode",
        "--key",
        str(key),
        CONFIG,
    ]
    options = launch.parse_args(argv, ROOT)
    assert options.lockstep and options.isolated and options.view
    assert options.log_file == "run.lcm"
    assert options.lcm_url == "udpm://239.255.76.67:7667?ttl=0"
    assert options.sim_config == CONFIG
    assert options.timeout_s == "7.5"
    assert options.rt_priority == "50"
    assert options.sim_args == ["--drop-status", "0.2"]  # in order
    assert options.key_file == str(key)
    assert options.config == CONFIG


def test_a_value_may_start_with_a_dash() -> None:
    # The word after a valued option is its value, whatever it is.
    assert launch.parse_args([CONFIG, "--sim-arg", "--seed"], ROOT).sim_args == ["--seed"]
    with pytest.raises(launch.UsageError, match="--timeout '-3': expected a number"):
        launch.validate(launch.parse_args([CONFIG, "--timeout", "-3"], ROOT))


@pytest.mark.parametrize("value", ["1", "60", "0.5", "10.25", "007"])
def test_timeouts_accepted(value: str) -> None:
    options = launch.validate(launch.parse_args([CONFIG, "--timeout", value], ROOT))
    assert options.timeout_s == value


@pytest.mark.parametrize("value", ["0", "0.0", "00.000", "-1", "1e3", ".5", "5.", "abc", " 1"])
def test_timeouts_refused(value: str) -> None:
    with pytest.raises(launch.UsageError, match=f"--timeout '{value}'"):
        launch.validate(launch.parse_args([CONFIG, "--timeout", value], ROOT))


def test_key_and_log_become_absolute(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "k.key").write_text("x")
    monkeypatch.chdir(tmp_path)
    options = launch.validate(
        launch.parse_args([CONFIG, "--key", "k.key", "--log", "out.lcm"], ROOT)
    )
    assert options.key_file == str(tmp_path / "k.key")
    assert options.log_file == str(tmp_path / "out.lcm")


def test_the_first_bad_word_is_reported() -> None:
    with pytest.raises(launch.UsageError, match="unknown option --bogus"):
        launch.parse_args([CONFIG, "--bogus", "--timeout"], ROOT)
    with pytest.raises(launch.UsageError, match="--timeout needs a value"):
        launch.parse_args([CONFIG, "--timeout"], ROOT)
    with pytest.raises(launch.HelpRequested):
        launch.parse_args(["--help", "--bogus"], ROOT)


# --- the command line, through tools/launch -------------------------------------------------


def run_launch(args: list[str], env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(LAUNCH), *args], capture_output=True, text=True, timeout=60, env=env, check=False
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "CONFIG missing: expected a planner configuration file"),
        ([CONFIG, "--bogus"], "unknown option --bogus (expected --lockstep, --log,"),
        ([CONFIG, "--timeout"], "--timeout needs a value"),
        ([CONFIG, "--timeout", "-3"], "--timeout '-3': expected a number of seconds > 0"),
        ([CONFIG, "--timeout", "0"], "--timeout '0': expected a number of seconds > 0"),
        (["/nonexistent.yaml"], "CONFIG '/nonexistent.yaml': no such file"),
        ([CONFIG, "--sim-config", "/no.yaml"], "--sim-config '/no.yaml': no such file"),
        ([CONFIG, CONFIG], f"unexpected argument '{CONFIG}': CONFIG is already '{CONFIG}'"),
        ([CONFIG, "--protocol", "ros"], "--protocol 'ros': expected dmpfield or drake"),
        ([CONFIG, "--sim", "mujoco"], "--sim 'mujoco': expected ode or drake"),
        ([CONFIG, "--sim", "drake"], "--sim drake: Drake's simulation speaks only Drake's"),
        ([CONFIG, "--key", "/no.key"], "--key '/no.key': no such file (make one with tools/keygen"),
        (
            [CONFIG, "--protocol", "drake", "--key", CONFIG],
            "--key with --protocol drake: Drake's iiwa messages have no field for a MAC",
        ),
        ([CONFIG, "--log", "/no/dir/x.lcm"], "--log '/no/dir/x.lcm': folder '/no/dir' does not"),
    ],
)
def test_bad_command_line_exits_2_naming_the_problem(args: list[str], message: str) -> None:
    result = run_launch(args)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("launch: ")
    assert message in lines[0]


def test_help_prints_the_usage_and_exits_2() -> None:
    result = run_launch(["--help"])
    assert result.returncode == 2
    assert "tools/launch CONFIG [--lockstep]" in result.stderr


def test_version() -> None:
    version = subprocess.run(
        [str(ROOT / "tools" / "version")], capture_output=True, text=True, check=True
    ).stdout.strip()
    result = run_launch(["--version"])
    assert result.returncode == 0
    assert result.stdout == f"tools/launch {version}\n"


def test_a_bin_folder_without_the_nodes_exits_1(tmp_path: Path) -> None:
    env = {**os.environ, "DMPFIELD_BIN": str(tmp_path), "DMPFIELD_RUN_DIR": str(tmp_path / "r")}
    result = run_launch([CONFIG], env)
    assert result.returncode == 1
    assert f"$DMPFIELD_BIN={tmp_path} lacks dmp-monitor" in result.stderr


# --- the orchestration, on stand-in nodes ---------------------------------------------------


@dataclass
class Fakes:
    bin_dir: Path
    run_dir: Path
    events: Path
    env: dict[str, str]

    def read_events(self) -> list[dict]:
        if not self.events.exists():
            return []
        return [json.loads(line) for line in self.events.read_text().splitlines()]

    def events_of(self, event: str) -> list[str]:
        return [e["name"] for e in self.read_events() if e["event"] == event]

    def started_pids(self) -> list[int]:
        return [e["pid"] for e in self.read_events() if e["event"] == "started"]


@pytest.fixture
def fakes(tmp_path: Path) -> Iterator[Fakes]:
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    source = (Path(__file__).parent / "fake_node.py").read_text()
    program = bin_dir / "fake_node"
    # The test's own Python, not a PATH lookup of python3.
    program.write_text(f"#!{sys.executable}\n" + source.split("\n", 1)[1])
    program.chmod(0o755)
    for name in NODES:
        (bin_dir / name).symlink_to(program)
    events = tmp_path / "events.jsonl"
    env = {
        **os.environ,
        "DMPFIELD_BIN": str(bin_dir),
        "DMPFIELD_RUN_DIR": str(tmp_path / "run"),
        "FAKE_EVENTS": str(events),
    }
    env.pop("DMPFIELD_LAUNCH_ISOLATED", None)
    result = Fakes(bin_dir, tmp_path / "run", events, env)
    yield result
    for pid in result.started_pids():  # nothing left behind, whatever the test did
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie of an exited process (not this test's child) would still answer kill 0.
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


def test_a_done_run(fakes: Fakes) -> None:
    log = fakes.run_dir.parent / "run.lcm"
    result = run_launch([CONFIG, "--lockstep", "--log", str(log), "--sim-arg", "--x"], fakes.env)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == f"launch: run folder {fakes.run_dir}"
    summary = json.loads(lines[-1])  # the last line: the monitor's, with run_dir and log
    assert summary == {"state": "done", "contacts": 0, "statuses": 5, "run_dir": str(fakes.run_dir),
                       "log": str(log)}  # fmt: skip
    # JSON lines reach the logs only; the summary is printed once, last.
    assert sum(line.startswith("{") for line in lines) == 1
    assert "dmp-monitor: up" in lines and "dmp-planner: up" in lines
    assert "iiwa-sim: up" not in lines and "dmp-logger: up" not in lines  # their stdout: logs
    assert "dmp-planner: a last line without newline" in lines  # routed at the pipe's end
    for name in NODES:
        assert f"{name}: a warning on stderr" in result.stderr  # every stderr is shown
        text = (fakes.run_dir / f"{name}.log").read_text()
        assert f"{name}: up\n" in text and f"{name}: a warning on stderr\n" in text
        assert '{"json": "on stdout, for the log only"}\n' in text
    # In this order, each with its command line; SIGINT ignored, stdin /dev/null.
    started = [e for e in fakes.read_events() if e["event"] == "started"]
    assert [e["name"] for e in started] == list(NODES)
    argv = {e["name"]: e["argv"] for e in started}
    assert argv["dmp-logger"] == ["--log", str(log)]
    assert argv["dmp-monitor"] == ["--timeout", "60", "--protocol", "dmpfield"]
    assert argv["dmp-planner"] == ["--config", CONFIG, "--lockstep", "--protocol", "dmpfield"]
    assert argv["iiwa-sim"] == [
        "--config", str(ROOT / "config" / "sim.yaml"), "--obstacles", CONFIG, "--lockstep",
        "--protocol", "dmpfield", "--x",
    ]  # fmt: skip
    assert all(e["sigint_ignored"] and e["stdin"] == "/dev/null" for e in started)
    # The logger stopped last, after every other process had gone.
    stopped = fakes.events_of("stopped")
    assert sorted(stopped) == sorted(["dmp-logger", "dmp-planner", "iiwa-sim"])
    assert stopped[-1] == "dmp-logger"
    assert not any(alive(pid) for pid in fakes.started_pids())


def test_the_monitor_exit_code_is_the_launch_exit_code(fakes: Fakes) -> None:
    fakes.env["FAKE_MONITOR_CODE"] = "1"
    result = run_launch([CONFIG], fakes.env)
    assert result.returncode == 1
    assert json.loads(result.stdout.splitlines()[-1])["state"] == "done"


def test_a_child_that_fails_ends_the_run_with_1(fakes: Fakes) -> None:
    fakes.env["FAKE_MODE_DMP_PLANNER"] = "fail"
    fakes.env["FAKE_MODE_DMP_MONITOR"] = "forever"
    result = run_launch([CONFIG], fakes.env)
    assert result.returncode == 1
    assert (
        f"launch: dmp-planner exited with code 3 before the run ended (see {fakes.run_dir}/)"
        in result.stderr
    )
    summary = json.loads(result.stdout.splitlines()[-1])
    assert summary["state"] == "interrupted"  # the monitor was stopped
    assert "dmp-monitor" in fakes.events_of("stopped")
    assert not any(alive(pid) for pid in fakes.started_pids())


def test_a_missing_summary_exits_1(fakes: Fakes) -> None:
    fakes.env["FAKE_MODE_DMP_MONITOR"] = "nosummary"
    result = run_launch([CONFIG], fakes.env)
    assert result.returncode == 1
    assert "launch: dmp-monitor printed no summary (exit code 0" in result.stderr
    assert not result.stdout.splitlines()[-1].startswith("{")


def wait_for(condition: object, what: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():  # type: ignore[operator]
        assert time.monotonic() < deadline, f"waited {timeout_s} s for {what}"
        time.sleep(0.05)


@pytest.mark.parametrize("number", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_every_process_and_reports(fakes: Fakes, number: int) -> None:
    fakes.env["FAKE_MODE_DMP_MONITOR"] = "forever"
    process = subprocess.Popen(
        [str(LAUNCH), CONFIG, "--log", str(fakes.run_dir.parent / "x.lcm")],
        env=fakes.env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_for(lambda: "iiwa-sim" in fakes.events_of("started"), "iiwa-sim to start")
        process.send_signal(number)
        stdout, _ = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 1  # the monitor's code for an interrupted run
    assert json.loads(stdout.splitlines()[-1])["state"] == "interrupted"
    stopped = fakes.events_of("stopped")
    assert sorted(stopped) == sorted(NODES)
    assert stopped[-1] == "dmp-logger"
    assert not any(alive(pid) for pid in fakes.started_pids())


def test_a_child_that_ignores_sigterm_is_killed(fakes: Fakes) -> None:
    fakes.env["FAKE_MODE_IIWA_SIM"] = "stubborn"
    result = run_launch([CONFIG], fakes.env)
    assert result.returncode == 0
    pid = next(e["pid"] for e in fakes.read_events() if e["name"] == "iiwa-sim")
    assert f"launch: pid {pid} did not stop within 3 s, killing it" in result.stderr
    assert not alive(pid)


def test_isolated_runs_every_process_in_one_private_network_namespace(fakes: Fakes) -> None:
    result = run_launch([CONFIG, "--isolated", "--lockstep"], fakes.env)
    if result.returncode == 77:
        assert "--isolated needs a private network namespace" in result.stderr
        pytest.skip("no network namespaces here: " + result.stderr.strip())
    assert result.returncode == 0, result.stderr
    namespaces = {e["netns"] for e in fakes.read_events() if e["event"] == "started"}
    assert len(namespaces) == 1  # one namespace for all
    assert namespaces != {os.readlink("/proc/self/ns/net")}  # not the test's own
    planner = next(e for e in fakes.read_events() if e["name"] == "dmp-planner")
    assert planner["argv"] == ["--config", CONFIG, "--lockstep", "--protocol", "dmpfield"]
    assert json.loads(result.stdout.splitlines()[-1])["state"] == "done"
