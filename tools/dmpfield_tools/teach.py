# SPDX-License-Identifier: BSD-3-Clause
"""tools/teach: a demonstration without a real arm. Moves the simulated iiwa through waypoints
(joint positions or flange poses) with smooth timing within its limits and records the run with
dmp-logger, so that dmp-learn can learn it (docs/teaching.md).

    tools/teach --waypoints FILE --log OUT.lcm [--speed FRACTION] [--hold S] [--sim-config FILE]
                [--lcm-url URL]
    tools/teach --waypoints FILE --print-joints [--sim-config FILE]
    tools/teach --jog --log OUT.lcm [--speed F] [--jog-step S] [--jog-linear M_S] [--hold S]

--jog: keys from the terminal, or a script on stdin (every character a key, `#` comments): 1-7
select a joint, x y z the flange's motion along a world axis, + and - move the selection by one
step (the Jogger class), r prints the joints as a waypoint line on stdout, q ends
(docs/teaching.md).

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
from collections.abc import Callable
from pathlib import Path

import lcm
import numpy as np

from dmpfield_tools import REPO_ROOT
from dmpfield_tools.arm import Arm, load_arm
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


JOG_KEYS = "1-7 joint, x y z flange axis, + - jog, r record, q quit"
LIMIT_MARGIN = 0.05  # rad a jog keeps from each joint limit


class Jogger:
    """Keyboard jogging: keys select a joint (1-7) or a flange axis (x, y, z: the world axes, the
    orientation held to first order), `+` / `-` move it by one rest-to-rest quintic step of
    `step` s whose peak speed is `speed` of the joint's limit (a joint) or `linear` m/s (the
    flange, through the position Jacobian's pseudo-inverse), `r` prints the joints as a waypoint
    line on stdout, `q` ends. A step that would leave a joint within LIMIT_MARGIN of its limit is
    refused with a line on stderr."""

    def __init__(
        self,
        arm: Arm,
        q0: np.ndarray,
        speed: float,
        linear: float,
        step: float,
        keys: Callable[[], str],
    ) -> None:
        self.arm = arm
        self.limits = arm.velocity_limits()
        joints = arm.moving_joints()
        self.lower = np.array([j.lower for j in joints]) + LIMIT_MARGIN
        self.upper = np.array([j.upper for j in joints]) - LIMIT_MARGIN
        self.speed, self.linear, self.step = speed, linear, step
        self.keys = keys  # a callable returning the keys typed since the last call ("" none)
        self.pending = ""
        self.q_ref = np.array(q0, dtype=float)
        self.selected: tuple[str, int] = ("joint", 0)
        self.start = self.q_ref.copy()
        self.delta = np.zeros_like(self.q_ref)
        self.t_start = 0.0
        self.moving = False
        self.quit = False
        self.jogs = 0

    def flange_jacobian(self, q: np.ndarray) -> np.ndarray:
        """(3, joints) d position / d q of iiwa_link_ee by central differences (1e-6 rad)."""
        J = np.zeros((3, len(q)))
        for j in range(len(q)):
            e = np.zeros(len(q))
            e[j] = 1e-6
            plus = self.arm.link_poses(q + e)["iiwa_link_ee"][:3, 3]
            minus = self.arm.link_poses(q - e)["iiwa_link_ee"][:3, 3]
            J[:, j] = (plus - minus) / 2e-6
        return J

    def press(self, key: str, t: float) -> None:
        if key in "1234567" and int(key) <= len(self.q_ref):
            self.selected = ("joint", int(key) - 1)
            print(f"teach: jog joint {key}", file=sys.stderr)
        elif key in "xyz":
            self.selected = ("axis", "xyz".index(key))
            print(f"teach: jog the flange along {key}", file=sys.stderr)
        elif key in "+-":
            sign = 1.0 if key == "+" else -1.0
            kind, index = self.selected
            delta = np.zeros_like(self.q_ref)
            if kind == "joint":
                delta[index] = sign * self.speed * self.limits[index] * self.step / 1.875
            else:
                move = np.zeros(3)
                move[index] = sign * self.linear * self.step / 1.875
                delta = np.linalg.pinv(self.flange_jacobian(self.q_ref)) @ move
                peak = np.abs(delta) * 1.875 / self.step / self.limits
                if peak.max() > self.speed:  # within the joints' set speed
                    delta *= self.speed / peak.max()
            target = self.q_ref + delta
            if np.any(target < self.lower) or np.any(target > self.upper):
                j = int(np.argmax(np.maximum(self.lower - target, target - self.upper)))
                print(
                    f"teach: jog {key} refused: joint {j + 1} would reach {target[j]:.3f} rad, "
                    f"beyond [{self.lower[j]:.3f}, {self.upper[j]:.3f}] (its limits less "
                    f"{LIMIT_MARGIN:g} rad)",
                    file=sys.stderr,
                )
                return
            self.start, self.delta, self.t_start, self.moving = self.q_ref.copy(), delta, t, True
            self.jogs += 1
        elif key == "r":
            print(", ".join(f"{v:.6f}" for v in self.q_ref), flush=True)
            print("teach: recorded a waypoint (stdout)", file=sys.stderr)
        elif key == "q":
            self.quit = True
        elif not key.isspace():
            print(f"teach: key {key!r} ignored ({JOG_KEYS})", file=sys.stderr)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q, qd) desired at t s; takes the next keys whenever no step is under way."""
        if self.moving:
            u = min(1.0, (t - self.t_start) / self.step)
            s = u**3 * (10 - 15 * u + 6 * u**2)
            ds = 30 * u**2 * (1 - u) ** 2 / self.step
            self.q_ref = self.start + s * self.delta
            if u < 1.0:
                return self.q_ref.copy(), ds * self.delta
            self.moving = False
        self.pending += self.keys()
        while self.pending and not self.moving and not self.quit:
            key, self.pending = self.pending[0], self.pending[1:]
            self.press(key, t)
        return self.q_ref.copy(), np.zeros_like(self.q_ref)


def script_keys(text: str) -> Callable[[], str]:
    """The keys of a script (stdin that is not a terminal): `#` comments dropped; all at once."""
    keys = "".join(line.split("#", 1)[0] for line in text.splitlines())
    sent = [False]

    def read() -> str:
        if sent[0]:
            return ""
        sent[0] = True
        return keys

    return read


def terminal_keys() -> Callable[[], str]:
    """The keys typed on the terminal since the last call (stdin in cbreak mode)."""
    import select

    def read() -> str:
        typed = ""
        while select.select([sys.stdin], [], [], 0)[0]:
            char = sys.stdin.read(1)
            if not char:
                break
            typed += char
        return typed

    return read


def parse(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="tools/teach", description=__doc__.split("\n\n")[0])
    parser.add_argument("--waypoints", type=Path, help="waypoints: joints or flange poses")
    parser.add_argument(
        "--jog",
        action="store_true",
        help=f"jog from the keyboard or a script on stdin ({JOG_KEYS})",
    )
    parser.add_argument(
        "--jog-step", type=float, default=0.25, help="s of one jog step (default 0.25)"
    )
    parser.add_argument(
        "--jog-linear", type=float, default=0.05, help="m/s, a flange jog's peak (default 0.05)"
    )
    parser.add_argument("--log", type=Path, help="the LCM log to write")
    parser.add_argument(
        "--print-joints", action="store_true", help="print the joint waypoints and exit"
    )
    parser.add_argument("--speed", type=float, default=0.3, help="fraction of the velocity limits")
    parser.add_argument("--hold", type=float, default=1.0, help="s at rest at the last waypoint")
    parser.add_argument("--sim-config", type=Path, help="iiwa-sim's configuration")
    parser.add_argument("--lcm-url", default="", help="LCM URL (default: LCM's)")
    args = parser.parse_args(argv)
    if (args.waypoints is None) == (not args.jog):
        parser.error("expected one of --waypoints FILE and --jog")
    if args.print_joints and args.jog:
        parser.error("--print-joints: only with --waypoints")
    if not 0.05 <= args.jog_step <= 5.0:
        parser.error(f"--jog-step {args.jog_step}: expected 0.05 to 5 s")
    if not 0.0 < args.jog_linear <= 0.5:
        parser.error(f"--jog-linear {args.jog_linear}: expected (0, 0.5] m/s")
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
    if args.jog:
        waypoints = np.zeros((0, arm.num_joints))
    else:
        entries = read_waypoints(args.waypoints, arm.num_joints)
        seed = initial_joints(args.sim_config, arm.num_joints)
        waypoints = joint_waypoints(args.waypoints, entries, seed, bin_dir)
    for j, joint in enumerate(arm.moving_joints() if len(waypoints) else []):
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
    terminal = None
    if args.jog:
        if sys.stdin.isatty():
            import termios
            import tty

            terminal = termios.tcgetattr(sys.stdin)
            tty.setcbreak(sys.stdin)
            keys = terminal_keys()
            print(f"teach: jogging ({JOG_KEYS})", file=sys.stderr)
        else:
            keys = script_keys(sys.stdin.read())
    url = ["--lcm-url", args.lcm_url] if args.lcm_url else []
    sim_args = ["--lockstep"] + (["--config", str(args.sim_config)] if args.sim_config else [])
    bus = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    latest: list = []
    bus.subscribe("IIWA_STATUS", lambda _c, data: latest.append(types.iiwa_status_t.decode(data)))
    # The processes' lines go to stderr: stdout holds only the jog's recorded waypoints.
    logger = subprocess.Popen(
        [str(bin_dir / "dmp-logger"), "--log", str(args.log), *url], stdout=sys.stderr
    )
    time.sleep(0.3)  # the logger subscribes before the simulator's first status
    sim = subprocess.Popen([str(bin_dir / "iiwa-sim"), *sim_args, *url], stdout=sys.stderr)
    sender = random.getrandbits(62) + 1
    sequence = 0
    profile = None
    ended = None  # jog: t at which the keys ended (then --hold s at rest)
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
                t0 = status.utime
                if args.jog:
                    profile = Jogger(arm, q, args.speed, args.jog_linear, args.jog_step, keys)
                else:
                    profile = Profile(q, waypoints, limits, args.speed)
                    print(
                        f"teach: {len(waypoints)} waypoints in {profile.duration:.2f} s, then "
                        f"{args.hold:g} s at rest",
                        file=sys.stderr,
                    )
            t = (status.utime - t0) * 1e-6
            q_d, qd_d = profile.at(t)
            if args.jog:
                idle = not profile.moving and not profile.pending
                if ended is None and idle and (profile.quit or terminal is None):
                    ended = t
                    print(
                        f"teach: {profile.jogs} jog steps, then {args.hold:g} s at rest",
                        file=sys.stderr,
                    )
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
            if args.jog:
                if ended is not None and t >= ended + args.hold:
                    error = float(np.abs(q - profile.q_ref).max())
                    print(
                        f"teach: done at t = {t:.3f} s, {error:.2e} rad from the jogged pose",
                        file=sys.stderr,
                    )
                    break
            elif t >= profile.duration + args.hold:
                error = float(np.abs(q - waypoints[-1]).max())
                print(
                    f"teach: done at t = {t:.3f} s, {error:.2e} rad from the last waypoint",
                    file=sys.stderr,
                )
                break
    finally:
        if terminal is not None:
            import termios

            termios.tcsetattr(sys.stdin, termios.TCSADRAIN, terminal)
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
