# SPDX-License-Identifier: BSD-3-Clause
"""tools/teach: a demonstration without a real arm. Moves the simulated iiwa through waypoints
(joint positions or flange poses) with smooth timing within its limits and records the run with
dmp-logger, so that dmp-learn can learn it (docs/teaching.md).

    tools/teach --waypoints FILE --log OUT.lcm [--speed FRACTION] [--hold S] [--sim-config FILE]
                [--lcm-url URL]
    tools/teach --waypoints FILE --print-joints [--sim-config FILE]

FILE: one waypoint a line, numbers separated by commas or spaces, `#` starts a comment; either 7
joint positions (rad), or `pose x y z qw qx qy qz`: the flange (iiwa_link_ee) position in m in the
world frame and its orientation as a quaternion, scalar first (normalised). A pose goes through the
project's inverse kinematics (iiwa-kin ik) seeded with the previous waypoint's joints (the first
with the simulator's initial_q of --sim-config, default config/sim.yaml); a pose it does not reach
within the joint limits is refused with the line and the IK's remaining errors (exit code 2).
--print-joints prints the joint waypoints (one line each, rad) and exits without starting anything.
teach starts iiwa-sim (--lockstep: the simulator steps once per command, so the recording does not
depend on the machine's speed) and dmp-logger, waits for the first IIWA_STATUS, moves from the
measured pose through the waypoints and holds the last one for --hold s, then stops both. Each
segment is a quintic rest-to-rest profile in joint space (zero velocity and acceleration at both
ends) whose duration puts the fastest joint at --speed of its URDF velocity limit (1.875 |dq| / T at
the middle), at least 0.5 s; the command is the profile's velocity plus 5/s times the position
error, clipped to 0.9 of each limit. Exit codes: 0 done, 1 a process failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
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


def read_waypoints(path: Path, joints: int) -> list[tuple[int, str, np.ndarray]]:
    """(line number, "joints" or "pose", values) of each waypoint of FILE: joints rad, a pose
    [x, y, z, qw, qx, qy, qz] (the quaternion normalised); ToolError naming the file and line
    for a bad row."""
    try:
        lines = path.read_text().splitlines()
    except OSError as e:
        raise ToolError(f"--waypoints {path}: {e.strerror}") from e
    rows = []
    for number, line in enumerate(lines, 1):
        text = line.split("#", 1)[0].replace(",", " ").split()
        if not text:
            continue
        if text[0] == "pose":
            try:
                pose = np.array([float(v) for v in text[1:]])
            except ValueError:
                pose = np.array([])
            if pose.size != 7 or not np.all(np.isfinite(pose)):
                raise ToolError(
                    f"{path}:{number}: {line.strip()!r}: expected pose x y z qw qx qy qz "
                    "(7 finite numbers: m and a quaternion, scalar first)"
                )
            norm = float(np.linalg.norm(pose[3:]))
            if norm < 1e-6:
                raise ToolError(f"{path}:{number}: {line.strip()!r}: the quaternion is zero")
            pose[3:] /= norm
            rows.append((number, "pose", pose))
            continue
        try:
            row = [float(v) for v in text]
        except ValueError as e:
            raise ToolError(f"{path}:{number}: {line.strip()!r}: expected {joints} numbers") from e
        if len(row) != joints or not all(np.isfinite(row)):
            raise ToolError(
                f"{path}:{number}: {line.strip()!r}: expected {joints} finite numbers "
                "(joint positions, rad) or pose x y z qw qx qy qz"
            )
        rows.append((number, "joints", np.array(row)))
    if not rows:
        raise ToolError(
            f"{path}: no waypoint (expected lines of {joints} joint positions or "
            "pose x y z qw qx qy qz)"
        )
    return rows


def initial_joints(sim_config: Path | None, joints: int) -> np.ndarray:
    """The simulator's initial_q (rad) from its configuration (default config/sim.yaml)."""
    import yaml

    path = sim_config or REPO_ROOT / "config" / "sim.yaml"
    try:
        document = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ToolError(f"--sim-config {path}: cannot read it: {e}") from e
    q = document.get("initial_q") if isinstance(document, dict) else None
    if q is None and sim_config is not None:
        return initial_joints(None, joints)  # the simulator's default
    try:
        q = np.array([float(v) for v in q])
    except (TypeError, ValueError):
        q = np.array([])
    if q.size != joints:
        raise ToolError(f"{path}: initial_q = {q}: expected {joints} joint positions")
    return q


def solve_pose(kin: Path, pose: np.ndarray, seed: np.ndarray, where: str) -> np.ndarray:
    """The joints (rad) that put the flange at pose, by iiwa-kin ik from seed; ToolError with
    the IK's errors when it does not converge within the joint limits."""

    def numbers(v: np.ndarray) -> str:
        return ",".join(f"{x:.12g}" for x in v)

    command = [
        str(kin),
        "ik",
        "--position",
        numbers(pose[:3]),
        "--orientation",
        numbers(pose[3:]),
        "--seed",
        numbers(seed),
        "--json",
    ]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=60, check=False)
    except OSError as e:
        raise ToolError(f"{kin}: cannot run it ({e.strerror}; build iiwa-kin)") from e
    if done.returncode not in (0, 1) or not done.stdout.strip():
        raise ToolError(f"{where}: iiwa-kin ik failed: {done.stderr.strip()}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    if not result["converged"] or not result["within_limits"]:
        why = "outside the joint limits" if result["converged"] else "IK did not converge"
        raise ToolError(
            f"{where}: unreachable pose ({why} from the previous waypoint's joints: position "
            f"error {result['position_error']:.3g} m, orientation error "
            f"{result['orientation_error']:.3g} rad)"
        )
    return np.array(result["q"], dtype=float)


def joint_waypoints(
    path: Path, entries: list[tuple[int, str, np.ndarray]], seed: np.ndarray, bin_dir: Path
) -> np.ndarray:
    """(K, joints) rad: joint waypoints as given, poses through IK from the previous joints."""
    rows = []
    previous = seed
    for number, kind, values in entries:
        if kind == "pose":
            values = solve_pose(bin_dir / "iiwa-kin", values, previous, f"{path}:{number}")
        rows.append(values)
        previous = values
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
    parser.add_argument("--log", type=Path, help="the LCM log to write")
    parser.add_argument(
        "--print-joints", action="store_true", help="print the joint waypoints and exit"
    )
    parser.add_argument("--speed", type=float, default=0.3, help="fraction of the velocity limits")
    parser.add_argument("--hold", type=float, default=1.0, help="s at rest at the last waypoint")
    parser.add_argument("--sim-config", type=Path, help="iiwa-sim's configuration")
    parser.add_argument("--lcm-url", default="", help="LCM URL (default: LCM's)")
    args = parser.parse_args(argv)
    if args.log is None and not args.print_joints:
        parser.error("--log: expected the LCM log to write (or --print-joints)")
    if not 0.0 < args.speed <= 1.0:
        parser.error(f"--speed {args.speed}: expected a fraction in (0, 1]")
    if not 0.0 <= args.hold <= 60.0:
        parser.error(f"--hold {args.hold}: expected 0 to 60 s")
    return args


def teach(args: argparse.Namespace) -> int:
    arm = load_arm(REPO_ROOT / "config" / "robots" / "iiwa14.urdf")
    limits = arm.velocity_limits()
    bin_dir = Path(os.environ.get("DMPFIELD_BIN") or REPO_ROOT / "build" / "bin")
    entries = read_waypoints(args.waypoints, arm.num_joints)
    seed = initial_joints(args.sim_config, arm.num_joints)
    waypoints = joint_waypoints(args.waypoints, entries, seed, bin_dir)
    for j, joint in enumerate(arm.moving_joints()):
        low, high = waypoints[:, j].min(), waypoints[:, j].max()
        if low < joint.lower or high > joint.upper:
            raise ToolError(
                f"{args.waypoints}: joint {j + 1} from {low:g} to {high:g} rad, expected within "
                f"its limits [{joint.lower:g}, {joint.upper:g}]"
            )
    if args.print_joints:
        for row in waypoints:
            print(" ".join(f"{v:.9f}" for v in row))
        return 0
    types = lcm_types()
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
