# SPDX-License-Identifier: BSD-3-Clause
"""Tests against Drake itself (the drake wheel's own message classes); pytest, one test function
per ctest test (drake.*): test_fingerprints, test_sim_client, test_drake_sim_client.

fingerprints: the project's generated drake.lcmt_iiwa_status / lcmt_iiwa_command (lcmtypes/,
    Python modules in $DMPFIELD_BUILD/python-drake) have the fingerprints of the classes shipped
    with Drake, the same fields in the same order, and a message encoded by one decodes with the
    other.
sim_client: `iiwa-sim --protocol drake --lockstep`, driven by a client that uses Drake's classes
    (run inside a private network namespace: tests/drake/tests.cmake starts it under
    tools/netns-run): every status decodes with drake.lcmt_iiwa_status; the arm holds its pose
    before the first command; it follows position commands; a command past a joint limit is
    clamped to the limit minus 1 degree; commands with the wrong num_joints or a NaN are rejected,
    counted and not applied; without new commands it holds the last one (no expiry).
drake_sim_client: the same client against tools/drake-sim --lockstep (Drake's own driver), for
    the behaviour both simulators share: hold before the first command, follow, hold the last.

Environment (tests/drake/tests.cmake): DMPFIELD_ROOT, DMPFIELD_BIN, DMPFIELD_BUILD.
Skipped (the run exits 77, tests/conftest.py) when the drake wheel is missing.
"""

from __future__ import annotations

import importlib.util
import math
import os
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import pytest

lcm = pytest.importorskip("lcm", reason="lcm is not in .venv (tools/setup installs it)")
drake = pytest.importorskip("drake", reason="the drake wheel is not in .venv (tools/setup)")
lcmt_iiwa_command = drake.lcmt_iiwa_command
lcmt_iiwa_status = drake.lcmt_iiwa_status

# Every timeout times $DMPFIELD_TEST_TIME_SCALE (tests/test_support.hpp, time_scale).
TIME_SCALE = float(os.environ.get("DMPFIELD_TEST_TIME_SCALE") or 1)

ROOT = os.environ["DMPFIELD_ROOT"]
T = TypeVar("T")
BIN = os.environ.get("DMPFIELD_BIN", "")
BUILD = os.environ.get("DMPFIELD_BUILD", "")
# config/robots/iiwa14.urdf
LOWER = [-2.96706, -2.0944, -2.96706, -2.0944, -2.96706, -2.0944, -3.05433]
UPPER = [-v for v in LOWER]
MARGIN = math.radians(1.0)
STATUS_PERIOD = 0.005


class Failure(Exception):
    pass


def check(condition: object, text: str) -> None:
    if not condition:
        raise Failure(text)
    print(f"ok: {text}", flush=True)


def load_generated(name: str) -> type:
    path = os.path.join(BUILD, "python-drake", "drake", f"{name}.py")
    spec = importlib.util.spec_from_file_location(f"generated_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return getattr(module, name)


def same(message: object, values: dict[str, Any]) -> bool:
    """Every field of values has that value in message (arrays compared as lists)."""

    def plain(v: object) -> object:
        return list(v) if isinstance(v, (list, tuple)) else v

    return all(plain(getattr(message, k)) == plain(v) for k, v in values.items())


def fill(message: T, values: dict[str, Any]) -> T:
    for key, value in values.items():
        setattr(message, key, value)
    return message


def case_fingerprints() -> None:
    import drake

    print(f"Drake's classes: {os.path.dirname(drake.__file__)}")
    status_values = {"utime": 123456, "num_joints": 7}
    for i, field in enumerate(
        [
            "joint_position_measured",
            "joint_velocity_estimated",
            "joint_position_commanded",
            "joint_position_ipo",
            "joint_torque_measured",
            "joint_torque_commanded",
            "joint_torque_external",
        ]
    ):
        status_values[field] = [0.1 * i + 0.01 * j for j in range(7)]
    command_values = {
        "utime": 987654,
        "num_joints": 7,
        "joint_position": [0.2 * j for j in range(7)],
        "num_torques": 7,
        "joint_torque": [-1.0 * j for j in range(7)],
    }
    for name, theirs, values in (
        ("lcmt_iiwa_status", lcmt_iiwa_status, status_values),
        ("lcmt_iiwa_command", lcmt_iiwa_command, command_values),
    ):
        ours = load_generated(name)
        ours_fp = ours._get_packed_fingerprint().hex()
        theirs_fp = theirs._get_packed_fingerprint().hex()
        check(ours_fp == theirs_fp, f"{name}: fingerprint {ours_fp} equals Drake's {theirs_fp}")
        check(
            list(ours.__slots__) == list(theirs.__slots__),
            f"{name}: fields {list(ours.__slots__)} as Drake's, in order",
        )
        data = fill(ours(), values).encode()
        decoded = theirs.decode(data)
        check(
            same(decoded, values),
            f"{name}: ours encodes, Drake's decodes every field ({len(data)} bytes)",
        )
        back = ours.decode(fill(theirs(), values).encode())
        check(same(back, values), f"{name}: Drake's encodes, ours decodes every field")


class Client:
    """An LCM client speaking Drake's protocol with Drake's own classes."""

    def __init__(self) -> None:
        self.lc = lcm.LCM()
        self.status = None
        self.statuses = 0
        self.undecodable = 0
        self.lc.subscribe("IIWA_STATUS", self._on_status)

    def _on_status(self, _channel: str, data: bytes) -> None:
        try:
            self.status = lcmt_iiwa_status.decode(data)
        except ValueError:
            self.undecodable += 1
            return
        self.statuses += 1

    def next_status(self, timeout: float = 10.0) -> lcmt_iiwa_status:
        before = self.statuses
        deadline = time.monotonic() + timeout * TIME_SCALE
        while self.statuses == before:
            if time.monotonic() > deadline:
                raise Failure(f"no status within {timeout * TIME_SCALE} s")
            self.lc.handle_timeout(10)
        return self.status

    def command(
        self, utime: int, positions: Sequence[float], num_joints: int | None = None
    ) -> None:
        msg = lcmt_iiwa_command()
        msg.utime = utime
        msg.num_joints = len(positions) if num_joints is None else num_joints
        msg.joint_position = list(positions)
        msg.num_torques = 0
        msg.joint_torque = []
        self.lc.publish("IIWA_COMMAND", msg.encode())

    def answer(
        self,
        positions: Sequence[float] | Callable[[lcmt_iiwa_status], Sequence[float]],
        count: int,
    ) -> lcmt_iiwa_status | None:
        """Answers `count` statuses with positions (a list, or a function of the status)."""
        status = None
        for _ in range(count):
            status = self.next_status()
            target = positions(status) if callable(positions) else positions
            self.command(status.utime, target)
        return status

    def skip(self, count: int) -> lcmt_iiwa_status | None:
        """Lets `count` statuses pass without a command."""
        status = None
        for _ in range(count):
            status = self.next_status()
        return status


def max_abs(a: Sequence[float], b: Sequence[float]) -> float:
    return max(abs(x - y) for x, y in zip(a, b))


def drive(client: Client, shared_only: bool) -> None:
    """The properties both simulators share; then (not shared_only) the driver's checks."""
    first = client.next_status()
    check(
        first.num_joints == 7 and len(first.joint_position_measured) == 7,
        f"the status decodes with Drake's class: num_joints {first.num_joints}",
    )
    q0 = list(first.joint_position_measured)
    held = client.skip(40)  # 0.2 s without any command
    check(
        max_abs(held.joint_position_measured, q0) < 2e-3,
        f"before the first command the arm holds its pose (moved "
        f"{max_abs(held.joint_position_measured, q0):.2e} rad in 0.2 s)",
    )

    # Joint 4 (index 3) by +0.3 rad over 1 s, a linear ramp of positions.
    start = list(held.joint_position_measured)
    t0 = held.utime

    def ramp(status: lcmt_iiwa_status) -> list[float]:
        s = min(1.0, (status.utime - t0) * 1e-6 + STATUS_PERIOD)
        return [q + (0.3 * s if j == 3 else 0.0) for j, q in enumerate(start)]

    worst = 0.0
    for _ in range(200):
        status = client.answer(ramp, 1)
        worst = max(worst, max_abs(status.joint_position_measured, status.joint_position_commanded))
    target = ramp(status)
    settled = client.answer(target, 100)
    err = max_abs(settled.joint_position_measured, target)
    check(
        err < 2e-3,
        f"it follows a position ramp (0.3 rad in 1 s): tracking error max "
        f"{worst:.2e} rad on the way, {err:.2e} rad 0.5 s after",
    )
    check(
        max_abs(settled.joint_position_commanded, target) < 1e-9,
        "joint_position_commanded is the last command",
    )

    held = client.skip(100)  # 0.5 s without commands: the last command holds
    err = max_abs(held.joint_position_measured, target)
    check(
        err < 2e-3,
        f"without new commands it holds the last one (no expiry): {err:.2e} rad "
        "from it after 0.5 s",
    )
    if shared_only:
        return

    # Joint 2 (index 1) commanded 0.1 rad past its upper limit: clamped to the limit minus 1 deg.
    beyond = list(target)
    beyond[1] = UPPER[1] + 0.1
    client.answer(beyond, 1)
    status = client.next_status()
    check(
        abs(status.joint_position_commanded[1] - (UPPER[1] - MARGIN)) < 1e-9,
        f"a command past joint 2's limit {UPPER[1]} rad is clamped to the limit minus 1 degree "
        f"({status.joint_position_commanded[1]:.6f} rad)",
    )
    client.command(status.utime, target)  # back, before the arm goes far
    settled = client.answer(target, 200)
    check(max_abs(settled.joint_position_measured, target) < 2e-3, "back at the last target")

    # Invalid commands: the wrong num_joints, a NaN. Each is rejected and the arm holds.
    status = client.next_status()
    client.command(status.utime, target[:6])
    status = client.next_status()
    client.command(status.utime, target)
    status = client.next_status()
    bad = list(target)
    bad[0] = float("nan")
    client.command(status.utime, bad)
    status = client.next_status()
    client.command(status.utime, target)
    settled = client.answer(target, 40)
    check(
        all(math.isfinite(v) for v in settled.joint_position_commanded)
        and max_abs(settled.joint_position_commanded, target) < 1e-9
        and max_abs(settled.joint_position_measured, target) < 2e-3,
        "the invalid commands were not applied: the arm holds the last valid one",
    )


def sim_config(folder: str, lockstep_timeout: float) -> str:
    """config/sim.yaml with a short lockstep timeout (statuses the client lets pass), in folder."""
    text = open(os.path.join(ROOT, "config", "sim.yaml"), encoding="utf-8").read()
    text = text.replace("lockstep_timeout: 1.0", f"lockstep_timeout: {lockstep_timeout}")
    text = text.replace(
        "urdf: robots/iiwa14.urdf", f"urdf: {os.path.join(ROOT, 'config', 'robots', 'iiwa14.urdf')}"
    )
    path = os.path.join(folder, "sim.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def run_against(command: list[str], shared_only: bool) -> tuple[str, str]:
    client = Client()  # subscribed before the simulator starts: no status is missed
    with tempfile.TemporaryFile(mode="w+") as out, tempfile.TemporaryFile(mode="w+") as err:
        process = subprocess.Popen(command, stdout=out, stderr=err)
        try:
            drive(client, shared_only)
        finally:
            process.terminate()
            code = process.wait(timeout=20 * TIME_SCALE)
            out.seek(0)
            err.seek(0)
            stdout, stderr = out.read(), err.read()
            print(f"--- {' '.join(command)} (exit code {code})\n{stdout}{stderr}---")
    check(client.undecodable == 0, "every status decoded with Drake's class")
    check(code == 0, f"the simulator stopped cleanly after SIGTERM (exit code {code})")
    return stdout, stderr


def case_sim_client() -> None:
    with tempfile.TemporaryDirectory(prefix="drake_test_") as folder:
        stdout, stderr = run_against(
            [
                os.path.join(BIN, "iiwa-sim"),
                "--protocol",
                "drake",
                "--lockstep",
                "--config",
                sim_config(folder, 0.02),
            ],
            shared_only=False,
        )
    check(
        "commands rejected 2" in stdout.splitlines()[-1],
        f"both invalid commands were counted: {stdout.splitlines()[-1]}",
    )
    check(
        "num_joints = 6, expected 7" in stderr and "joint_position[0] = nan" in stderr,
        "and logged with their reasons",
    )
    check("clamped 1 joint positions" in stderr, "the clamped command was logged")


def case_drake_sim_client() -> None:
    run_against(
        [os.path.join(ROOT, "tools", "drake-sim"), "--lockstep", "--lockstep-timeout", "0.02"],
        shared_only=True,
    )


def test_fingerprints() -> None:
    case_fingerprints()


def test_sim_client() -> None:
    case_sim_client()


def test_drake_sim_client() -> None:
    case_drake_sim_client()
