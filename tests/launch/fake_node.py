#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""A stand-in for dmp-logger, dmp-monitor, dmp-planner and iiwa-sim (by the name it is started
as) in tools/launch's tests: no bus, only what launch sees of a node (its lines, its exit code,
its reaction to SIGTERM). Every start and stop is appended to $FAKE_EVENTS as one JSON line.

$FAKE_MODE_<NAME> (NAME upper case, `-` as `_`) changes one node's behaviour:
  fail        print one line, then exit 3
  stubborn    ignore SIGTERM (launch must SIGKILL it)
  silent      print nothing until stopped
  nosummary   (monitor) exit 0 at the run's end without a JSON line
  forever     (monitor) no end of its own: only SIGTERM ends it
The monitor otherwise ends the run once iiwa-sim has started: its JSON summary, exit code
$FAKE_MONITOR_CODE (default 0).
"""

import json
import os
import signal
import sys
import time
from types import FrameType

NAME = os.path.basename(sys.argv[0])
MODE = os.environ.get("FAKE_MODE_" + NAME.upper().replace("-", "_"), "")
EVENTS = os.environ["FAKE_EVENTS"]


def record(event: str, **extra: object) -> None:
    line = json.dumps({"name": NAME, "event": event, "pid": os.getpid(), **extra})
    with open(EVENTS, "a", encoding="utf-8") as f:
        f.write(line + "\n")


def summary(state: str) -> None:
    print(json.dumps({"state": state, "contacts": 0, "statuses": 5}), flush=True)


def on_term(_number: int, _frame: FrameType | None) -> None:
    record("stopped")
    if NAME == "dmp-monitor":
        print()  # the end of the line without newline
        summary("interrupted")
        sys.exit(1)
    sys.exit(0)


def sim_started() -> bool:
    with open(EVENTS, encoding="utf-8") as f:
        return any(json.loads(line)["name"] == "iiwa-sim" for line in f)


def main() -> int:
    sigint_ignored = signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    record(
        "started",
        argv=sys.argv[1:],
        sigint_ignored=sigint_ignored,
        netns=os.readlink("/proc/self/ns/net"),
        stdin=os.path.realpath("/proc/self/fd/0"),
    )
    signal.signal(signal.SIGTERM, signal.SIG_IGN if MODE == "stubborn" else on_term)
    if MODE != "silent":
        print(f"{NAME}: up", flush=True)
        print(f"{NAME}: a warning on stderr", file=sys.stderr, flush=True)
        print('{"json": "on stdout, for the log only"}', flush=True)
        sys.stdout.write(f"{NAME}: a last line without newline")
        sys.stdout.flush()
    if MODE == "fail":
        return 3
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline:
        if NAME == "dmp-monitor" and MODE != "forever" and sim_started():
            time.sleep(0.2)
            if MODE == "nosummary":
                return 0
            print()
            summary("done")
            return int(os.environ.get("FAKE_MONITOR_CODE", "0"))
        time.sleep(0.02)
    return 4


if __name__ == "__main__":
    sys.exit(main())
