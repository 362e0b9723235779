# SPDX-License-Identifier: BSD-3-Clause
"""tools/teach: a demonstration without a real arm. Moves the simulated iiwa through joint-space
waypoints with smooth timing within its limits and records the run with dmp-logger, so that
dmp-learn can learn it (docs/teaching.md).

    tools/teach --waypoints FILE --log OUT.lcm [--speed FRACTION] [--hold S] [--sim-config FILE]
                [--lcm-url URL]

FILE: one waypoint a line, 7 joint positions (rad) separated by commas or spaces; `#` starts a
comment. teach starts iiwa-sim (--lockstep: the simulator steps once per command, so the recording
does not depend on the machine's speed) and dmp-logger, waits for the first IIWA_STATUS, moves
from the measured pose through the waypoints and holds the last one for --hold s, then stops
both. Each segment is a quintic rest-to-rest profile in joint space (zero velocity and
acceleration at both ends) whose duration puts the fastest joint at --speed of its URDF
velocity limit (1.875 |dq| / T at the middle), at least 0.5 s; the command is the profile's
velocity plus 5/s times the position error, clipped to 0.9 of each limit. Exit codes: 0 done, 1 a
process failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import lcm
import numpy as np

from dmpfield_tools import REPO_ROOT
from dmpfield_tools.arm import load_arm
from dmpfield_tools.errors import ToolError
from dmpfield_tools.messages import lcm_types

KP = 5.0  # 1/s, position feedback on the profile
MIN_SEGMENT = 0.5  # s
CLIP = 0.9  # of each joint's velocity limit
START_TIMEOUT = 120.0  # s of wall time for iiwa-sim's first status (a loaded machine is slow)


def read_waypoints(path: Path, joints: int) -> np.ndarray:
    """(K, joints) rad from FILE; ToolError naming the file and line for a bad row."""
    try:
        lines = path.read_text().splitlines()
    except OSError as e:
        raise ToolError(f"--waypoints {path}: {e.strerror}") from e
    rows = []
    for number, line in enumerate(lines, 1):
        text = line.split("#", 1)[0].replace(",", " ").split()
        if not text:
            continue
        try:
            row = [float(v) for v in text]
        except ValueError as e:
            raise ToolError(f"{path}:{number}: {line.strip()!r}: expected {joints} numbers") from e
        if len(row) != joints or not all(np.isfinite(row)):
            raise ToolError(f"{path}:{number}: {line.strip()!r}: expected {joints} finite numbers")
        rows.append(row)
    if not rows:
        raise ToolError(f"{path}: no waypoint (expected lines of {joints} joint positions)")
    return np.array(rows)


class Profile:
    """Quintic rest-to-rest segments from q0 through the waypoints, then a hold."""

    def __init__(
        self, q0: np.ndarray, waypoints: np.ndarray, limits: np.ndarray, speed: float
    ) -> None:
        self.points = np.vstack([q0, waypoints])
        self.durations: list[float] = []
        for a, b in zip(self.points[:-1], self.points[1:], strict=True):
            peak = 1.875 * np.abs(b - a) / (speed * limits)  # T that puts each joint at speed
            self.durations.append(max(MIN_SEGMENT, float(peak.max())))
        self.starts = np.concatenate([[0.0], np.cumsum(self.durations)])

    @property
    def duration(self) -> float:
        return float(self.starts[-1])

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q, qd) at t s from the start."""
        if t >= self.duration:
            return self.points[-1].copy(), np.zeros(self.points.shape[1])
        k = int(np.searchsorted(self.starts, t, side="right")) - 1
        k = max(0, min(k, len(self.durations) - 1))
        T = self.durations[k]
        u = (t - self.starts[k]) / T
        s = u**3 * (10 - 15 * u + 6 * u**2)
        ds = 30 * u**2 * (1 - u) ** 2 / T
        delta = self.points[k + 1] - self.points[k]
        return self.points[k] + s * delta, ds * delta


def parse(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="tools/teach", description=__doc__.split("\n\n")[0])
    parser.add_argument("--waypoints", required=True, type=Path, help="joint-space waypoints")
    parser.add_argument("--log", required=True, type=Path, help="the LCM log to write")
    parser.add_argument("--speed", type=float, default=0.3, help="fraction of the velocity limits")
    parser.add_argument("--hold", type=float, default=1.0, help="s at rest at the last waypoint")
    parser.add_argument("--sim-config", type=Path, help="iiwa-sim's configuration")
    parser.add_argument("--lcm-url", default="", help="LCM URL (default: LCM's)")
    args = parser.parse_args(argv)
    if not 0.0 < args.speed <= 1.0:
        parser.error(f"--speed {args.speed}: expected a fraction in (0, 1]")
    if not 0.0 <= args.hold <= 60.0:
        parser.error(f"--hold {args.hold}: expected 0 to 60 s")
    return args


def teach(args: argparse.Namespace) -> int:
    arm = load_arm(REPO_ROOT / "config" / "robots" / "iiwa14.urdf")
    limits = arm.velocity_limits()
    waypoints = read_waypoints(args.waypoints, arm.num_joints)
    for j, joint in enumerate(arm.moving_joints()):
        low, high = waypoints[:, j].min(), waypoints[:, j].max()
        if low < joint.lower or high > joint.upper:
            raise ToolError(
                f"{args.waypoints}: joint {j + 1} from {low:g} to {high:g} rad, expected within "
                f"its limits [{joint.lower:g}, {joint.upper:g}]"
            )
    types = lcm_types()
    bin_dir = Path(os.environ.get("DMPFIELD_BIN") or REPO_ROOT / "build" / "bin")
    url = ["--lcm-url", args.lcm_url] if args.lcm_url else []
    sim_args = ["--lockstep"] + (["--config", str(args.sim_config)] if args.sim_config else [])
    bus = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    latest: list = []
    bus.subscribe("IIWA_STATUS", lambda _c, data: latest.append(types.iiwa_status_t.decode(data)))
    logger = subprocess.Popen([str(bin_dir / "dmp-logger"), "--log", str(args.log), *url])
    time.sleep(0.3)  # the logger subscribes before the simulator's first status
    sim = subprocess.Popen([str(bin_dir / "iiwa-sim"), *sim_args, *url])
    sender = random.getrandbits(62) + 1
    sequence = 0
    profile = None
    t0 = 0
    code = 0
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            if sim.poll() is not None or logger.poll() is not None:
                print("teach: iiwa-sim or dmp-logger ended early", file=sys.stderr)
                code = 1
                break
            if bus.handle_timeout(200) <= 0 or not latest:
                if profile is None and time.monotonic() > deadline:
                    print(f"teach: no IIWA_STATUS in {START_TIMEOUT:g} s", file=sys.stderr)
                    code = 1
                    break
                continue
            status = latest[-1]
            latest.clear()
            q = np.array(status.joint_position_measured)
            if profile is None:
                profile = Profile(q, waypoints, limits, args.speed)
                t0 = status.utime
                print(
                    f"teach: {len(waypoints)} waypoints in {profile.duration:.2f} s, then "
                    f"{args.hold:g} s at rest",
                    file=sys.stderr,
                )
            t = (status.utime - t0) * 1e-6
            q_d, qd_d = profile.at(t)
            command = np.clip(qd_d + KP * (q_d - q), -CLIP * limits, CLIP * limits)
            message = types.iiwa_command_t()
            message.utime = int(time.time() * 1e6)
            message.num_joints = arm.num_joints
            message.joint_velocity = [float(v) for v in command]
            message.status_utime = status.utime
            message.sender_id = sender
            sequence += 1
            message.sequence = sequence
            message.mac = bytes(32)  # unsigned (auth_utime 0): a simulator without a key
            bus.publish("IIWA_COMMAND", message.encode())
            if t >= profile.duration + args.hold:
                error = float(np.abs(q - waypoints[-1]).max())
                print(
                    f"teach: done at t = {t:.3f} s, {error:.2e} rad from the last waypoint",
                    file=sys.stderr,
                )
                break
    finally:
        for process in (sim, logger):
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
        for process in (sim, logger):
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                code = 1
    return code


def main(argv: list[str] | None = None) -> int:
    args = parse(sys.argv[1:] if argv is None else argv)
    try:
        return teach(args)
    except ToolError as e:
        print(f"teach: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
