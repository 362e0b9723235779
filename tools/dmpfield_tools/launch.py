# SPDX-License-Identifier: BSD-3-Clause
"""`tools/launch`: runs one closed-loop experiment and reports it.

    tools/launch CONFIG [--lockstep] [--log FILE] [--lcm-url URL] [--isolated]
                 [--sim-config FILE] [--timeout S] [--rt-priority N] [--sim-arg ARG]... [--view]
                 [--protocol dmpfield|drake] [--sim ode|drake] [--key FILE]

Starts, in this order, dmp-logger (with --log), tools/view (with --view), dmp-monitor,
dmp-planner --config CONFIG and iiwa-sim --config SIM_CONFIG --obstacles CONFIG (the simulator
loads CONFIG's obstacles list). Each of the first four is waited for until it has printed a line
(it is up and subscribed; at most 30 s). Then it waits until the monitor exits (the planner
reported done or fault, or the timeout passed), or until another process exits first (then the
monitor is stopped and reports the run as interrupted, and the launch fails), and stops the
others: SIGTERM to each, last started first, the logger last once the others are gone, SIGKILL
to one that has not stopped 3 s later. SIGINT (Ctrl-C) or SIGTERM to the launch stops them the
same way. The children start with SIGINT and SIGQUIT ignored and stdin from /dev/null, as a
shell's background jobs do (a node installs its own handlers).

Output: a run folder (printed first: $DMPFIELD_RUN_DIR, else a new folder under ${TMPDIR:-/tmp})
holds the full stdout and stderr of each process, <name>.log. The terminal shows the monitor's
progress lines, everything the planner prints, and the simulator's and logger's stderr (errors
and warnings); each process prefixes its own lines with its name; lines that start with `{`
(JSON) go to the logs only. The simulator's once-a-second status lines go to its log only. The
LAST line is the monitor's JSON summary, with "run_dir" and, with --log, "log" (the LCM log
file) added. The exit code is the monitor's (0: done without contacts; 1: fault, timeout,
contacts or a process that failed), 2 for a bad command line (one line on stderr naming the
option, its value and what was expected), 77 when --isolated finds no network namespaces.

The log is written by dmp-logger (src/nodes/dmp_logger: LCM's log format, as lcm-logger's,
without lcm-logger's 30-message queue that lost statuses of lockstep runs), under SCHED_FIFO
priority 60 where allowed (root; above --rt-priority's usual 50), so that a busy planner and
simulator (--lockstep) do not starve it; tools/replay needs a complete log.
--view also starts tools/view --config CONFIG (the 3-D view in a web page) and prints its URL;
it is stopped with the others.
--sim-arg ARG appends ARG to iiwa-sim's command line (repeat it for each word, e.g.
--sim-arg --drop-status --sim-arg 0.2).

--protocol drake runs the planner, the monitor and the simulator on Drake's iiwa protocol
(drake.lcmt_iiwa_status every 5 ms, position commands); --sim drake (only with --protocol drake)
runs Drake's own simulation, tools/drake-sim, instead of iiwa-sim --protocol drake (default
--sim ode). Drake's status carries no contacts or clearances: the summary has contacts 0 and
null clearances, and tools/drake-sim has no obstacles (the arm would pass through them).
--key FILE gives the shared key file (tools/keygen) to dmp-monitor, dmp-planner and iiwa-sim:
every command, status, obstacle and goal is signed and checked
(docs/security.md, "Who may command the arm"); not with --protocol drake (Drake's messages carry
no MAC).
--isolated re-runs the launch under tools/netns-run: every process shares one private network
namespace whose multicast stays on its loopback. Binaries come from $DMPFIELD_BIN, else
build/bin (tools/setup builds it first when it is missing). Default timeout: 60 s with
--lockstep, 120 s otherwise (wall time).

Standard library only (subprocess, signal, selectors), so that it runs with any Python 3.11.
"""

import json
import os
import re
import selectors
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType

GRACE_S = 3  # s between SIGTERM and SIGKILL
READY_TIMEOUT_S = 30  # s for a process to print its first line
POLL_S = 0.05  # s between two looks at the processes
LOGGER_SETTLE_S = 0.5  # s the logger keeps reading after the others have stopped
LOGGER_PRIORITY = 60  # SCHED_FIFO priority of dmp-logger, where allowed

EXIT_USAGE = 2
EXIT_FAILED = 1
EXIT_SKIPPED = 77

USAGE = """\
tools/launch CONFIG [--lockstep] [--log FILE] [--lcm-url URL] [--isolated]
             [--sim-config FILE] [--timeout S] [--rt-priority N] [--sim-arg ARG]... [--view]
             [--protocol dmpfield|drake] [--sim ode|drake] [--key FILE]
see tools/dmpfield_tools/launch.py (python -m dmpfield_tools.launch) for details"""

FLAGS = ("--lockstep", "--isolated", "--view")
VALUED = (
    "--log",
    "--lcm-url",
    "--sim-config",
    "--timeout",
    "--rt-priority",
    "--sim-arg",
    "--protocol",
    "--sim",
    "--key",
)
EXPECTED_OPTIONS = (
    "--lockstep, --log, --lcm-url, --isolated, --sim-config, --timeout, --rt-priority, "
    "--sim-arg, --view, --protocol, --sim, --key"
)
NODES = ("dmp-monitor", "dmp-planner", "iiwa-sim", "dmp-logger")


class UsageError(Exception):
    """A bad command line: the message (without the "launch: " prefix) and exit code 2."""


class HelpRequested(UsageError):
    """-h or --help: the usage on stderr and exit code 2."""


def repo_root() -> Path:
    """The repository: two folders above this file's package (tools/dmpfield_tools/..)."""
    return Path(os.path.abspath(__file__)).parents[2]


@dataclass
class Options:
    """The command line of tools/launch, as given (before validate())."""

    config: str = ""
    log_file: str = ""
    lockstep: bool = False
    lcm_url: str = ""
    isolated: bool = False
    sim_config: str = ""
    timeout_s: str = ""
    rt_priority: str = ""
    view: bool = False
    sim_args: list[str] = field(default_factory=list)
    protocol: str = "dmpfield"
    sim: str = "ode"
    key_file: str = ""


def parse_args(argv: Sequence[str], root: Path) -> Options:
    """The options of argv, in order; the first bad word raises UsageError."""
    options = Options(sim_config=str(root / "config" / "sim.yaml"))
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in FLAGS:
            setattr(options, arg[2:], True)
        elif arg in VALUED:
            if i + 1 >= len(argv):
                raise UsageError(f"{arg} needs a value")
            value = argv[i + 1]
            i += 1
            if arg == "--log":
                options.log_file = value
            elif arg == "--lcm-url":
                options.lcm_url = value
            elif arg == "--sim-config":
                options.sim_config = value
            elif arg == "--timeout":
                options.timeout_s = value
            elif arg == "--rt-priority":
                options.rt_priority = value
            elif arg == "--sim-arg":
                options.sim_args.append(value)
            elif arg == "--protocol":
                options.protocol = value
            elif arg == "--sim":
                options.sim = value
            else:
                options.key_file = value
        elif arg in ("-h", "--help"):
            raise HelpRequested(USAGE)
        elif arg.startswith("-"):
            raise UsageError(f"unknown option {arg} (expected {EXPECTED_OPTIONS})")
        else:
            if options.config:
                raise UsageError(
                    f"unexpected argument '{arg}': CONFIG is already '{options.config}'"
                )
            options.config = arg
        i += 1
    return options


def absolute(path: str) -> str:
    """path with its folder made absolute (without resolving symbolic links), as `cd; pwd`."""
    folder, name = os.path.split(path)
    return os.path.join(os.path.abspath(folder or "."), name)


def is_seconds(text: str) -> bool:
    """Whether text is a decimal number of seconds above 0 (digits, optionally .digits)."""
    return re.fullmatch(r"[0-9]+(\.[0-9]+)?", text) is not None and not re.fullmatch(
        r"0+(\.0+)?", text
    )


def validate(options: Options) -> Options:
    """Checks options in a fixed order (UsageError naming the option, its value and
    the expectation); fills in the default timeout and makes --key and --log absolute."""
    if options.protocol not in ("dmpfield", "drake"):
        raise UsageError(f"--protocol '{options.protocol}': expected dmpfield or drake")
    if options.sim not in ("ode", "drake"):
        raise UsageError(f"--sim '{options.sim}': expected ode or drake")
    if options.sim == "drake" and options.protocol != "drake":
        raise UsageError(
            "--sim drake: Drake's simulation speaks only Drake's protocol (add --protocol drake)"
        )
    if options.key_file:
        if options.protocol != "dmpfield":
            raise UsageError(
                "--key with --protocol drake: Drake's iiwa messages have no field for a MAC, "
                "expected the dmpfield protocol or no key"
            )
        if not os.path.isfile(options.key_file):
            raise UsageError(
                f"--key '{options.key_file}': no such file (make one with tools/keygen FILE)"
            )
        options.key_file = absolute(options.key_file)
    if not options.config:
        raise UsageError(
            "CONFIG missing: expected a planner configuration file (config/iiwa_*.yaml)"
        )
    if not os.path.isfile(options.config):
        raise UsageError(f"CONFIG '{options.config}': no such file")
    if not os.path.isfile(options.sim_config):
        raise UsageError(f"--sim-config '{options.sim_config}': no such file")
    if not options.timeout_s:
        options.timeout_s = "60" if options.lockstep else "120"
    if not is_seconds(options.timeout_s):
        raise UsageError(f"--timeout '{options.timeout_s}': expected a number of seconds > 0")
    if options.log_file:
        folder = os.path.dirname(options.log_file) or "."
        if not os.path.isdir(folder):
            raise UsageError(f"--log '{options.log_file}': folder '{folder}' does not exist")
        options.log_file = absolute(options.log_file)
    return options


def encode(text: str) -> bytes:
    """text as the bytes it came from (file names that are not UTF-8 survive)."""
    return text.encode("utf-8", "surrogateescape")


def write_all(fd: int, data: bytes) -> bool:
    """Writes data to fd; False when fd is gone (a closed pipe), which is not an error here."""
    view = memoryview(data)
    try:
        while view:
            view = view[os.write(fd, view) :]
    except OSError:
        return False
    return True


def say(message: str) -> None:
    """One line of launch's own on stderr."""
    write_all(2, encode(f"launch: {message}\n"))


def ignore_interrupts() -> None:
    """In a child before exec: SIGINT and SIGQUIT ignored, as for a shell's background job."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGQUIT, signal.SIG_IGN)


def exit_code(returncode: int) -> int:
    """A child's exit code as a shell reports it: 128 + N after signal N."""
    return 128 - returncode if returncode < 0 else returncode


class Child:
    """One started process: its pipes go, line by line, to <run_dir>/<name>.log and, when shown,
    to launch's stdout (its stdout) or stderr (its stderr), JSON lines (`{...`) excepted."""

    def __init__(self, name: str, show: bool, argv: list[str], log: Path) -> None:
        self.name = name
        self.show = show
        self.log_path = log
        self.log = open(log, "wb", buffering=0)  # closed by close_log()
        self.logged = 0  # bytes written to the log
        self.start_error: int | None = None  # exit code of a program that could not start
        self.partial: dict[int, bytearray] = {}
        self.terminal: dict[int, int] = {}  # pipe -> launch's fd its lines go to (-1: none)
        try:
            self.process: subprocess.Popen[bytes] | None = subprocess.Popen(
                argv,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                preexec_fn=ignore_interrupts,  # safe: launch has no threads
            )
        except OSError as error:
            self.process = None
            self.start_error = 126 if isinstance(error, PermissionError) else 127
            self.route_line(f"launch: cannot start {argv[0]}: {error.strerror}".encode(), 2)
            return
        assert self.process.stdout is not None and self.process.stderr is not None
        for pipe, terminal in ((self.process.stdout, 1 if show else -1), (self.process.stderr, 2)):
            self.partial[pipe.fileno()] = bytearray()
            self.terminal[pipe.fileno()] = terminal

    @property
    def pid(self) -> int:
        return self.process.pid if self.process is not None else -1

    def alive(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def code(self) -> int:
        """The exit code of a process that has ended."""
        if self.process is None:
            return self.start_error if self.start_error is not None else 127
        assert self.process.returncode is not None
        return exit_code(self.process.returncode)

    def signal(self, number: int) -> None:
        if self.alive():
            assert self.process is not None
            try:
                self.process.send_signal(number)
            except ProcessLookupError:
                pass

    def route_line(self, line: bytes, terminal: int) -> None:
        self.log.write(line + b"\n")
        self.logged += len(line) + 1
        if terminal >= 0 and not line.startswith(b"{"):
            write_all(terminal, line + b"\n")

    def route(self, fd: int, data: bytes) -> None:
        """data read from pipe fd; b"" at its end (a last line without newline still counts)."""
        buffer = self.partial[fd]
        if not data:
            if buffer:
                self.route_line(bytes(buffer), self.terminal[fd])
                buffer.clear()
            return
        buffer += data
        *lines, rest = buffer.split(b"\n")
        for line in lines:
            self.route_line(bytes(line), self.terminal[fd])
        self.partial[fd] = bytearray(rest)

    def close_log(self) -> None:
        self.log.close()


class Launch:
    """The processes of one run, their output routing, and their orderly stop."""

    def __init__(self, run_dir: str) -> None:
        self.run_dir = run_dir
        self.children: list[Child] = []
        self.selector = selectors.DefaultSelector()
        self.stopping = False

    def on_signal(self, _number: int, _frame: FrameType | None) -> None:
        self.stopping = True

    def start(self, name: str, show: bool, argv: list[str]) -> Child:
        child = Child(name, show, argv, Path(self.run_dir) / f"{name}.log")
        if child.process is not None:
            assert child.process.stdout is not None and child.process.stderr is not None
            for pipe in (child.process.stdout, child.process.stderr):
                os.set_blocking(pipe.fileno(), False)
                self.selector.register(pipe, selectors.EVENT_READ, child)
        self.children.append(child)
        return child

    def pump(self, timeout_s: float) -> None:
        """Routes what the children have written, waiting at most timeout_s for it."""
        if not self.selector.get_map():
            time.sleep(timeout_s)
            return
        for key, _ in self.selector.select(timeout_s):
            child: Child = key.data
            try:
                data = os.read(key.fd, 65536)
            except BlockingIOError:
                continue
            child.route(key.fd, data)
            if not data:
                self.selector.unregister(key.fileobj)
                key.fileobj.close()

    def pump_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            self.pump(min(POLL_S, left))

    def pump_while(self, busy: Child, seconds: float) -> None:
        """Routes output until busy has exited or seconds have passed."""
        deadline = time.monotonic() + seconds
        while busy.alive() and time.monotonic() < deadline:
            self.pump(POLL_S)

    def wait_ready(self, child: Child) -> None:
        """Until child's log has a line (it is up and subscribed), it exits, or 30 s pass."""
        deadline = time.monotonic() + READY_TIMEOUT_S
        while child.logged == 0 and not self.stopping:
            if not child.alive():
                return
            if time.monotonic() >= deadline:
                say(f"{child.name} printed nothing within {READY_TIMEOUT_S} s")
                return
            self.pump(POLL_S)

    def reap(self, child: Child) -> None:
        """Waits for child, which has stopped or been killed, routing output meanwhile."""
        while child.alive():
            self.pump(POLL_S)

    def stop_all(self) -> None:
        """SIGTERM to every live process (last started first), the logger last once the others
        are gone and it has read what they sent; SIGKILL after the grace period."""
        logger: Child | None = None
        for child in reversed(self.children):
            if child.name == "dmp-logger":
                logger = child
                continue
            child.signal(signal.SIGTERM)
        if logger is not None:
            for child in self.children:
                if child is not logger:
                    self.pump_while(child, GRACE_S)
            self.pump_for(LOGGER_SETTLE_S)
            logger.signal(signal.SIGTERM)
        for child in self.children:
            self.pump_while(child, GRACE_S)
            if child.alive():
                say(f"pid {child.pid} did not stop within {GRACE_S} s, killing it")
                child.signal(signal.SIGKILL)
            self.reap(child)

    def finish(self) -> None:
        """Stops every process and routes the rest of their output (bounded: a grandchild that
        keeps a pipe open does not hold the launch)."""
        self.stopping = True
        self.stop_all()
        deadline = time.monotonic() + 2 * GRACE_S
        while self.selector.get_map() and time.monotonic() < deadline:
            self.pump(POLL_S)
        for key in list(self.selector.get_map().values()):
            self.selector.unregister(key.fileobj)
            key.data.route(key.fd, b"")
            key.fileobj.close()
        for child in self.children:
            child.close_log()

    def first_failure(self, monitor: Child) -> str:
        """A message when a process other than the monitor has exited, else ""."""
        for child in self.children:
            if child is not monitor and not child.alive():
                return f"{child.name} exited with code {child.code()} before the run ended"
        return ""


def can_run_fifo() -> bool:
    """Whether `chrt -f 60` is allowed here (root or CAP_SYS_NICE)."""
    try:
        probe = subprocess.run(
            ["chrt", "-f", str(LOGGER_PRIORITY), "true"],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            check=False,
        )
    except OSError:
        return False
    return probe.returncode == 0


def summary_line(log: Path) -> bytes | None:
    """The last line of the monitor's log when it is a JSON object, else None."""
    try:
        text = log.read_bytes()
    except OSError:
        return None
    if text.endswith(b"\n"):
        text = text[:-1]
    last = text.rsplit(b"\n", 1)[-1]
    if len(last) >= 2 and last.startswith(b"{") and last.endswith(b"}"):
        return last
    return None


def json_string(text: str) -> bytes:
    return encode(json.dumps(text, ensure_ascii=False))


def run(options: Options, root: Path) -> int:
    """Starts the processes, waits for the run to end, stops them; the exit code."""
    bin_dir = os.environ.get("DMPFIELD_BIN") or str(root / "build" / "bin")
    if not all(os.access(os.path.join(bin_dir, node), os.X_OK) for node in NODES):
        if os.environ.get("DMPFIELD_BIN"):
            say(f"$DMPFIELD_BIN={bin_dir} lacks dmp-monitor, dmp-planner, iiwa-sim or dmp-logger")
            return EXIT_FAILED
        say(f"{bin_dir} is incomplete, running tools/setup first")
        setup = subprocess.run([str(root / "tools" / "setup")], check=False)
        if setup.returncode != 0:
            return exit_code(setup.returncode)

    run_dir = os.environ.get("DMPFIELD_RUN_DIR") or tempfile.mkdtemp(
        prefix="dmpfield-launch.", dir=os.environ.get("TMPDIR") or "/tmp"
    )
    os.makedirs(run_dir, exist_ok=True)
    write_all(1, encode(f"launch: run folder {run_dir}\n"))

    launch = Launch(run_dir)
    for number in (signal.SIGINT, signal.SIGTERM):
        # A signal ignored when launch started stays ignored, as in a shell script.
        if signal.getsignal(number) != signal.SIG_IGN:
            signal.signal(number, launch.on_signal)

    def node(name: str) -> str:
        return os.path.join(bin_dir, name)

    lcm_args = ["--lcm-url", options.lcm_url] if options.lcm_url else []
    mode_args = ["--lockstep"] if options.lockstep else []
    if options.rt_priority:
        mode_args += ["--rt-priority", options.rt_priority]
    protocol_args = ["--protocol", options.protocol]
    if options.key_file:
        protocol_args += ["--key", options.key_file]

    monitor: Child | None = None
    failed = ""
    try:
        if options.log_file:
            fifo = ["chrt", "-f", str(LOGGER_PRIORITY)] if can_run_fifo() else []
            argv = [*fifo, node("dmp-logger"), "--log", options.log_file, *lcm_args]
            launch.wait_ready(launch.start("dmp-logger", False, argv))
        if options.view and not launch.stopping:
            argv = [str(root / "tools" / "view"), "--config", options.config, *lcm_args]
            launch.wait_ready(launch.start("view", True, argv))
        if not launch.stopping:
            argv = [node("dmp-monitor"), "--timeout", options.timeout_s, *lcm_args]
            monitor = launch.start("dmp-monitor", True, argv + protocol_args)
            launch.wait_ready(monitor)
        if not launch.stopping:
            argv = [node("dmp-planner"), "--config", options.config, *mode_args, *lcm_args]
            launch.wait_ready(launch.start("dmp-planner", True, argv + protocol_args))
        if not launch.stopping and options.sim == "drake":
            argv = [str(root / "tools" / "drake-sim"), "--sim-config", options.sim_config]
            argv += ["--lockstep"] if options.lockstep else []
            launch.start("drake-sim", False, argv + lcm_args)
        elif not launch.stopping:
            argv = [node("iiwa-sim"), "--config", options.sim_config, "--obstacles", options.config]
            argv += [*mode_args, *lcm_args, *protocol_args, *options.sim_args]
            launch.start("iiwa-sim", False, argv)

        # Until the monitor exits or something else does first (then the monitor is stopped: it
        # reports the run as interrupted).
        while monitor is not None and not launch.stopping and monitor.alive():
            failed = launch.first_failure(monitor)
            if failed:
                break
            launch.pump(POLL_S)
        if failed:
            say(f"{failed} (see {run_dir}/)")
        if monitor is not None and monitor.alive():
            monitor.signal(signal.SIGTERM)
            launch.pump_while(monitor, GRACE_S)
            if monitor.alive():
                say(f"pid {monitor.pid} did not stop within {GRACE_S} s, killing it")
                monitor.signal(signal.SIGKILL)
            launch.reap(monitor)
    finally:
        launch.finish()

    if monitor is None:
        say(f"stopped before dmp-monitor started (see {run_dir}/)")
        return EXIT_FAILED
    monitor_code = monitor.code()
    summary = summary_line(monitor.log_path)
    if summary is None:
        say(f"dmp-monitor printed no summary (exit code {monitor_code}, see {run_dir}/)")
        return EXIT_FAILED
    extra = b', "run_dir": ' + json_string(run_dir)
    if options.log_file:
        extra += b', "log": ' + json_string(options.log_file)
    write_all(1, summary[:-1] + extra + b"}\n")
    if failed and monitor_code == 0:
        monitor_code = EXIT_FAILED
    return monitor_code


def isolate(argv: Sequence[str], root: Path) -> int:
    """Re-runs tools/launch without --isolated in a private network namespace (exec: signals
    reach the inner launch directly); returns only when namespaces are unavailable."""
    netns_run = str(root / "tools" / "netns-run")
    # Probe first, so that the reason for a skip (exit 77) is clear.
    probe = subprocess.run([netns_run, "true"], check=False).returncode
    if probe == EXIT_SKIPPED:
        say(
            "--isolated needs a private network namespace, which is unavailable here "
            "(see the reason above); run without --isolated"
        )
    if probe != 0:
        return exit_code(probe)
    inner = [arg for arg in argv if arg != "--isolated"]
    os.environ["DMPFIELD_LAUNCH_ISOLATED"] = "1"
    launcher = str(root / "tools" / "launch")
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(netns_run, [netns_run, launcher, *inner])


def main(argv: Sequence[str] | None = None) -> int:
    """tools/launch ARGS...: the exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    root = repo_root()
    if args[:1] == ["--version"]:
        os.execv(str(root / "tools" / "version"), [str(root / "tools" / "version"), "tools/launch"])
    # Until the processes start, Ctrl-C ends the launch at once, without a traceback.
    if signal.getsignal(signal.SIGINT) != signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        options = validate(parse_args(args, root))
    except HelpRequested as usage:
        write_all(2, encode(f"{usage}\n"))
        return EXIT_USAGE
    except UsageError as error:
        say(str(error))
        return EXIT_USAGE
    if options.isolated and not os.environ.get("DMPFIELD_LAUNCH_ISOLATED"):
        return isolate(args, root)
    return run(options, root)


if __name__ == "__main__":
    sys.exit(main())
