# SPDX-License-Identifier: BSD-3-Clause
"""Tests of log playback and replay on a recorded lockstep run of config/iiwa_6dof_obstacle.yaml
(tools/launch --isolated --lockstep --log), one ctest test per test function
(tests/view/tests.cmake; label integration: real processes in private network namespaces):

  test_replay:    tools/replay --check replays the log with no difference (up to a loss of the
                  logger, if it had one); the same log with one recorded command changed fails,
                  naming that command; a log of another configuration fails with a clear message;
  test_replay_moving: the same for config/iiwa_elbow_obstacle.yaml, whose configured sphere
                  moves: --check takes it as the configured one moved on, and refuses the same
                  file with another velocity as another configuration;
  test_logplayer: lcm-logplayer plays the log into a private namespace with dmp-monitor
                  listening: the same goal errors, clearances, contacts and final state as the
                  live run;
  test_html:      tools/view --html writes one self-contained page (meshcat and the run inside,
                  no reference to another host); a missing log is refused (exit 2, one line);
  test_contacts:  the same run with the field and the whole-arm avoidance off (lambda 0,
                  arm_avoidance.enabled false) runs the arm into the sphere: the viewer draws
                  exactly the links IIWA_STATUS.contact_links names in red, the others orange;
  test_logger:    dmp-logger records a 10 kHz stream of 10 000 messages completely and in order,
                  and refuses a file it cannot create (exit 2);
  test_keyed:     a run with a key (tools/launch --key): every status and command in the log is
                  signed (nonzero mac), tools/replay --check replays it with no difference (it
                  does not check macs), and lcm-logplayer playing it to a monitor with the key is
                  refused as a replay (stale auth_utime: every status rejected, none used);
  test_shapes:    a synthetic log with one obstacle of each shape (tests/plot/shape_obstacles.py,
                  no processes; label unit): the scene drawn from it holds one object per shape
                  with its geometry's type and size, and its transforms put them where the log
                  says (the box's corners, the capsule's axis and ends, the plane's normal and
                  offset, the moving sphere's centre in the last frame); tools/view --html of
                  that log holds the four objects and animates the sphere's motion;
  test_shapes_change: an obstacle that changes size and then shape in an exported run has one
                  geometry per shape, each visible exactly while it holds; a volumetric
                  ellipsoid has its semi-axes (no processes).

Skipped when network namespaces are unavailable (tools/netns-run says why; the run exits 77).
"""

import json
import os
import re
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
BIN = Path(os.environ.get("DMPFIELD_BIN") or ROOT / "build" / "bin")
CONFIG = ROOT / "config" / "iiwa_6dof_obstacle.yaml"
# A large receive buffer for the monitors: a loaded machine must not make them drop messages.
MONITOR_URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
SKIPPED = 77  # tools/netns-run's and tools/launch's exit code without network namespaces


def run(
    *command: str | Path, timeout: float = 600, **kwargs: object
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(c) for c in command],
        capture_output=True,
        text=True,
        check=False,
        timeout=timeout,
        **kwargs,
    )


def record(log: Path, config: Path, *extra: str | Path, allowed: int = 0) -> dict:
    """A lockstep closed-loop run of CONFIG with its LCM log LOG; the launch's JSON summary."""
    env = {**os.environ, "DMPFIELD_BIN": str(BIN), "DMPFIELD_RUN_DIR": f"{log.parent}/run"}
    launch = run(
        ROOT / "tools" / "launch",
        config,
        "--isolated",
        "--lockstep",
        "--log",
        log,
        *extra,
        env=env,
    )
    output = launch.stdout + launch.stderr
    if launch.returncode == SKIPPED:
        pytest.skip(output.strip().splitlines()[-1] if output.strip() else "no namespaces")
    tail = "\n".join(output.splitlines()[-20:])
    assert launch.returncode in (0, allowed), (
        f"tools/launch {config} exited {launch.returncode}:\n{tail}"
    )
    print(f"recorded {log}: {log.stat().st_size} bytes")
    return json.loads(launch.stdout.splitlines()[-1])


def replay(log: Path, config: Path) -> subprocess.CompletedProcess:
    result = run(ROOT / "tools" / "replay", log, "--config", config, "--check")
    print(result.stdout)
    return result


def lcm_logplayer() -> Path:
    players = sorted((ROOT / ".venv" / "lib").glob("python3*/site-packages/bin/lcm-logplayer"))
    assert players, "lcm-logplayer is not in .venv (tools/setup installs lcm)"
    return players[0]


def play_to_monitor(
    log: Path, work: Path, speed: float, timeout_s: int, *monitor_args: str | Path
) -> subprocess.CompletedProcess:
    """dmp-monitor listens in a fresh namespace while lcm-logplayer plays LOG into it; its
    summary line goes to WORK/monitor.out, its log to WORK/monitor.err."""
    script = """
    "$1/dmp-monitor" --timeout "$6" --lcm-url "$5" "${@:8}" >"$2/monitor.out" 2>"$2/monitor.err" &
    sleep 0.5
    "$3" --speed "$7" --lcm-url "$5" "$4"
    wait"""
    result = run(
        ROOT / "tools" / "netns-run",
        "bash",
        "-c",
        script,
        "view-play",
        BIN,
        work,
        lcm_logplayer(),
        log,
        MONITOR_URL,
        str(timeout_s),
        str(speed),
        *monitor_args,
    )
    if result.returncode == SKIPPED:
        pytest.skip(result.stderr.strip())
    return result


def test_replay(tmp_path: Path) -> None:
    log = tmp_path / "run.lcmlog"
    record(log, CONFIG)
    result = replay(log, CONFIG)
    # lcm-logger can lose messages under load (UDP); then --check fails for that reason alone
    # and the replay compares the commands before the first loss, which must match exactly.
    if result.returncode != 0:
        assert "the log lost" in result.stdout, f"replay --check exited {result.returncode}"
        print("note: the log is incomplete, the commands before its first loss are compared")
    assert "largest difference 0 rad/s" in result.stdout, "expected no difference"
    assert "no command differs" in result.stdout, "expected no differing command"
    compared = int(re.search(r"compared (\d+) commands", result.stdout).group(1))
    assert compared > 1000, f"only {compared} commands compared"

    # One recorded command changed by 1e-6 rad/s: --check fails and names it.
    import lcm

    from dmpfield_tools.messages import lcm_types

    iiwa_command_t = lcm_types().iiwa_command_t
    changed_log = tmp_path / "changed.lcmlog"
    source = lcm.EventLog(str(log), "r")
    target = lcm.EventLog(str(changed_log), "w", overwrite=True)
    seen, changed = 0, None
    for event in source:
        data = event.data
        if event.channel == "IIWA_COMMAND":
            seen += 1
            if seen == 800:  # early: before any loss the logger may have had
                command = iiwa_command_t.decode(data)
                velocities = list(command.joint_velocity)
                velocities[2] += 1e-6
                command.joint_velocity = velocities
                data = command.encode()
                changed = command.status_utime
        target.write_event(event.timestamp, event.channel, data)
    target.close()
    source.close()
    assert changed is not None, "fewer than 800 commands in the log"
    result = replay(changed_log, CONFIG)
    assert result.returncode == 1, f"replay of the changed log exited {result.returncode}"
    assert re.search(
        rf"first differing command: .*\(status_utime {changed}\), joint 3", result.stdout
    ), f"the changed command (status_utime {changed}, joint 3) is not named"

    # The same log against another configuration (no obstacle): a clear failure.
    result = replay(log, ROOT / "config" / "iiwa_6dof.yaml")
    assert result.returncode == 1, f"replay with another configuration: {result.returncode}"
    assert "recorded with another configuration" in result.stdout, "no clear message"


def test_replay_moving(tmp_path: Path) -> None:
    """A configured obstacle that moves (config/iiwa_elbow_obstacle.yaml's sphere at 0.1 m/s):
    PLANNER_OBSTACLES holds it where it is on the planner's clock, which --check accepts as the
    configured one moved on; the same file with another velocity is another configuration."""
    config = ROOT / "config" / "iiwa_elbow_obstacle.yaml"
    log = tmp_path / "run.lcmlog"
    record(log, config)
    result = replay(log, config)
    assert "another configuration" not in result.stdout, "the moving obstacle read as another"
    if result.returncode != 0:
        assert "the log lost" in result.stdout, f"replay --check exited {result.returncode}"
    assert "largest difference 0 rad/s" in result.stdout, "expected no difference"
    faster = tmp_path / "faster.yaml"
    text = config.read_text()
    assert "velocity: [0, -0.1, 0]" in text, "the config's obstacle changed: update this test"
    faster.write_text(text.replace("velocity: [0, -0.1, 0]", "velocity: [0, -0.12, 0]"))
    result = replay(log, faster)
    assert result.returncode == 1, f"replay with another velocity: {result.returncode}"
    assert "recorded with another configuration" in result.stdout, "no clear message"


def test_logplayer(tmp_path: Path) -> None:
    log = tmp_path / "run.lcmlog"
    live = record(log, CONFIG)
    result = play_to_monitor(log, tmp_path, 1.0, 120)
    monitor_err = (tmp_path / "monitor.err").read_text(encoding="utf-8")
    assert result.returncode == 0, f"lcm-logplayer into dmp-monitor failed: {monitor_err}"
    played_line = (tmp_path / "monitor.out").read_text(encoding="utf-8").splitlines()[-1]
    print(played_line)
    played = json.loads(played_line)
    for key in ["planner_state", "contacts"]:
        assert played[key] == live[key], f"{key}: live {live[key]}, played back {played[key]}"
    for key in [
        "goal_position_error_m",
        "goal_orientation_error_rad",
        "min_clearance_m",
        "min_arm_clearance_m",
    ]:
        a, b = float(live[key]), float(played[key])
        # Equal up to what one message lost over UDP could change (the arm is at rest).
        assert abs(a - b) <= 1e-6 + 1e-3 * abs(a), f"{key}: live {a}, played back {b}"


def test_html(tmp_path: Path) -> None:
    log = tmp_path / "run.lcmlog"
    record(log, CONFIG)
    html = tmp_path / "run.html"
    view = run(ROOT / "tools" / "view", "--log", log, "--html", html, "--config", CONFIG)
    print(view.stdout)
    assert view.returncode == 0, view.stderr
    assert html.is_file() and html.stat().st_size > 0, "no HTML written"
    page = html.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in page, "the page lacks meshcat's viewer"
    assert "set_animation" in page or "handle_command_bytearray" in page, "no scene commands"
    remote = re.findall(r"(?:src|href)=\"(?:https?:)?//[^\"]*", page)
    assert not remote, f"the page loads something from another host: {remote[:3]}"
    missing = run(
        ROOT / "tools" / "view", "--log", tmp_path / "missing.lcmlog", "--html", tmp_path / "x.html"
    )
    lines = missing.stderr.splitlines()
    assert missing.returncode == 2 and len(lines) == 1 and "no such file" in lines[0], (
        f"a missing log: exit {missing.returncode}, {missing.stderr}"
    )


class Recorder:
    """A Scene's sender that keeps the visibility the scene last set per path."""

    def __init__(self) -> None:
        self.visible: dict[str, bool] = {}

    def send(self, command: object) -> None:
        data = command.lower()
        if data["type"] == "set_property" and data["property"] == "visible":
            self.visible[data["path"]] = data["value"]


def test_contacts(tmp_path: Path) -> None:
    text = CONFIG.read_text(encoding="utf-8")
    text = text.replace("lambda: 20", "lambda: 0")
    text = re.sub(
        r"^(  clearance_radius: .*)$", r"\1\n  arm_avoidance: {enabled: false}", text, flags=re.M
    )
    assert "lambda: 0" in text and "enabled: false" in text, "could not turn the avoidance off"
    no_field = tmp_path / "no_field.yaml"
    no_field.write_text(text, encoding="utf-8")
    log = tmp_path / "run.lcmlog"
    record(log, no_field, allowed=1)

    from dmpfield_tools.arm import load_arm
    from dmpfield_tools.view.frames import read_recording
    from dmpfield_tools.view.scene import Scene

    arm = load_arm(ROOT / "config" / "robots" / "iiwa14.urdf")
    recorder = Recorder()
    scene = Scene(recorder, arm, None, None)
    scene.draw_static()
    touching_frames = 0
    bodies = set()
    for frame in read_recording(log, 30.0).frames:
        scene.draw(frame, paths=False)
        if frame.contact_links:
            touching_frames += 1
        for link in arm.links:
            touching = bool(frame.contact_links >> link.body & 1)
            red = recorder.visible[f"/meshcat/arm/{link.name}/touch"]
            orange = recorder.visible.get(f"/meshcat/arm/{link.name}/ok", True)
            assert red == touching and orange != touching, (
                f"t = {frame.utime} us, {link.name}: touching {touching}, red {red}"
            )
            if touching:
                bodies.add(link.name)
    assert touching_frames > 0, "no frame with a contact"
    print(f"{touching_frames} frames with contacts, red links {sorted(bodies)}")


def test_keyed(tmp_path: Path) -> None:
    key = tmp_path / "lcm.key"
    key.write_bytes(os.urandom(32))
    key.chmod(0o600)
    log = tmp_path / "run.lcmlog"
    live = record(log, CONFIG, "--key", key)
    assert live["messages_rejected"] == 0, "rejections in the run"

    import lcm

    from dmpfield_tools.messages import lcm_types

    types = {"IIWA_STATUS": lcm_types().iiwa_status_t, "IIWA_COMMAND": lcm_types().iiwa_command_t}
    counts = {channel: [0, 0] for channel in types}  # [unsigned, signed]
    for event in lcm.EventLog(str(log), "r"):
        if event.channel in types:
            message = types[event.channel].decode(event.data)
            counts[event.channel][any(message.mac) and message.auth_utime > 0] += 1
    print(f"signed in the log: {counts} ([unsigned, signed] per channel)")
    assert all(c[0] == 0 and c[1] >= 1000 for c in counts.values()), "unsigned messages"

    result = replay(log, CONFIG)
    if result.returncode != 0:
        assert "the log lost" in result.stdout, f"replay --check exited {result.returncode}"
    assert "largest difference 0 rad/s" in result.stdout, "expected no difference"

    # Played back to a monitor with the key: refused as stale (the log is older than 1 s then).
    time.sleep(1.5)
    play_to_monitor(log, tmp_path, 4.0, 30, "--key", key)  # its exit code is not the point
    played = json.loads((tmp_path / "monitor.out").read_text(encoding="utf-8").splitlines()[-1])
    print(played)
    assert played["statuses"] == 0, f"the keyed monitor used {played['statuses']} statuses"
    # Those that reached the monitor were refused (loopback multicast may lose some, more under
    # load: no share of the log is required, only that some arrived and none was used).
    assert played["monitor_rejected"] > 0, "no played-back message rejected"
    monitor_err = (tmp_path / "monitor.err").read_text(encoding="utf-8")
    assert "stale" in monitor_err or "before this host's clock" in monitor_err, "no stale reason"


LOGGER_BURST = """
import struct, time
import lcm
bus = lcm.LCM()
padding = bytes(362)
start = time.monotonic()
for i in range(10000):
    while time.monotonic() < start + i * 1e-4:
        pass
    bus.publish("LOGGER_TEST", struct.pack(">i", i) + padding)
print(f"sent 10000 messages in {time.monotonic() - start:.3f} s")
"""


def test_logger(tmp_path: Path) -> None:
    # A bus of its own: the test runs itself again inside tools/netns-run. 10 000 messages of a
    # status's size at 10 kHz (a lockstep run sends about 12 000 messages/s, most of them
    # smaller), each carrying its index. dmp-logger must record every one it received, once and
    # in order (the count it prints equals the log's); how many loopback multicast delivered
    # depends on the machine's load and is printed, not asserted.
    if not os.environ.get("DMPFIELD_VIEW_NETNS"):
        inner = run(
            ROOT / "tools" / "netns-run",
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-s",
            "-p",
            "no:cacheprovider",
            f"{__file__}::test_logger",
            env={**os.environ, "DMPFIELD_VIEW_NETNS": "1"},
        )
        print(inner.stdout, inner.stderr)
        if inner.returncode == SKIPPED:
            pytest.skip(inner.stderr.strip())
        assert inner.returncode == 0, "test_logger in a private network namespace failed"
        return
    bad = run(BIN / "dmp-logger", "--log", tmp_path / "missing" / "x.lcmlog")
    assert bad.returncode == 2, f"dmp-logger with an uncreatable file exited {bad.returncode}"
    assert "cannot create it" in bad.stderr, "no reason for the uncreatable file"
    burst = tmp_path / "burst.lcmlog"
    out_path = tmp_path / "logger.out"
    with out_path.open("w") as out:
        logger = subprocess.Popen(
            [str(BIN / "dmp-logger"), "--log", str(burst)], stdout=out, stderr=subprocess.STDOUT
        )
    try:
        # Up to 5 s times $DMPFIELD_TEST_TIME_SCALE (tests/test_support.hpp, time_scale).
        deadline = time.monotonic() + 5 * float(os.environ.get("DMPFIELD_TEST_TIME_SCALE", "1"))
        while out_path.stat().st_size == 0:
            assert time.monotonic() < deadline, "dmp-logger printed nothing"
            time.sleep(0.05)
        sent = run(sys.executable, "-c", LOGGER_BURST)
        print(sent.stdout)
        assert sent.returncode == 0, sent.stderr
        time.sleep(0.5)
    finally:
        logger.terminate()
        code = logger.wait(timeout=30)
    output = out_path.read_text(encoding="utf-8")
    print(output)
    assert code == 0, f"dmp-logger exited {code} after SIGTERM"
    counted = re.search(r"^dmp-logger: (\d+) events", output, flags=re.M)
    assert counted, "dmp-logger printed no count of events"

    import lcm

    events = list(lcm.EventLog(str(burst), "r"))
    indices = [
        struct.unpack(">i", event.data[:4])[0] for event in events if event.channel == "LOGGER_TEST"
    ]
    rising = all(a < b for a, b in zip(indices, indices[1:], strict=False))
    print(f"logged {len(indices)} of 10000 sent ({counted.group(1)} events counted)")
    assert indices and rising, "the logged messages are not each once and in order"
    assert len(events) == int(counted.group(1)), "the log is not what dmp-logger received"
    assert all(0 <= i < 10000 for i in indices)


class SceneRecorder:
    """A Scene's sender that keeps the scene tree's objects and transforms by path."""

    def __init__(self) -> None:
        self.objects: dict[str, dict] = {}
        self.transforms: dict[str, object] = {}

    def send(self, command: object) -> None:
        import numpy as np

        data = command.lower()
        path = data["path"]
        if data["type"] == "set_object":
            self.objects[path] = data["object"]
        elif data["type"] == "set_transform":
            self.transforms[path] = np.array(data["matrix"]).reshape(4, 4).T
        elif data["type"] == "delete":
            for tree in (self.objects, self.transforms):
                for key in [k for k in tree if k == path or k.startswith(path + "/")]:
                    del tree[key]

    def world(self, path: str) -> object:
        """The 4x4 pose of `path` in the world: its transforms from /meshcat/obstacles down
        (the /meshcat root's drop, SCENE_DROP, is the view's, not the world's)."""
        import numpy as np

        X = np.eye(4)
        parts = path.split("/")
        for k in range(4, len(parts) + 1):  # "", "meshcat", "obstacles", "<id>", ...
            X = X @ self.transforms.get("/".join(parts[:k]), np.eye(4))
        return X

    def geometry(self, path: str) -> dict:
        assert path in self.objects, f"no object at {path}: {sorted(self.objects)}"
        return self.objects[path]["geometries"][0]


def apply(X: object, points: object) -> object:
    import numpy as np

    points = np.atleast_2d(points)
    return points @ X[:3, :3].T + X[:3, 3]


def check_shapes_scene(scene: SceneRecorder, prefix: str, sphere_y: float) -> None:
    """The four obstacles of tests/plot/shape_obstacles.py under /meshcat/obstacles/<id>/PREFIX."""
    import numpy as np
    import shape_obstacles as shapes

    ball = f"/meshcat/obstacles/1/{prefix}/sphere"
    assert scene.geometry(ball)["type"] == "SphereGeometry"
    assert scene.geometry(ball)["radius"] == pytest.approx(shapes.SPHERE["radius"])
    centre = [0.5, sphere_y, 0.4]
    assert apply(scene.world(ball), [0, 0, 0])[0] == pytest.approx(centre, abs=1e-12)

    box = f"/meshcat/obstacles/2/{prefix}/box"
    geometry = scene.geometry(box)
    assert geometry["type"] == "BoxGeometry"
    size = [geometry["width"], geometry["height"], geometry["depth"]]
    assert size == pytest.approx(2 * np.array(shapes.BOX["half_extents"]))
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    corners = apply(scene.world(box), 0.5 * signs * size)
    worst = np.abs(corners - shapes.box_corners()).max()
    print(f"{prefix}: the box's corners within {worst:.2g} m")
    assert worst < 1e-12, "the box's transform does not map its corners to the log's box"

    capsule = f"/meshcat/obstacles/3/{prefix}"
    cylinder = scene.geometry(f"{capsule}/cylinder")
    assert cylinder["type"] == "CylinderGeometry"
    h, r = shapes.CAPSULE["half_length"], shapes.CAPSULE["radius"]
    assert cylinder["height"] == pytest.approx(2 * h)
    assert cylinder["radiusTop"] == pytest.approx(r) == cylinder["radiusBottom"]
    X = scene.world(f"{capsule}/cylinder")
    axis = shapes.capsule_axis()
    assert X[:3, 1] == pytest.approx(axis, abs=1e-12), "the cylinder's axis (its y) is not z's"
    assert X[:3, 3] == pytest.approx(shapes.CAPSULE["position"], abs=1e-12)
    for end, sign in (("end0", -1), ("end1", 1)):
        assert scene.geometry(f"{capsule}/{end}")["radius"] == pytest.approx(r)
        at = apply(scene.world(f"{capsule}/{end}"), [0, 0, 0])[0]
        expected = np.array(shapes.CAPSULE["position"]) + sign * h * axis
        assert at == pytest.approx(expected, abs=1e-12), f"the capsule's {end}"

    plane = f"/meshcat/obstacles/4/{prefix}/plane"
    geometry = scene.geometry(plane)
    assert geometry["type"] == "BoxGeometry"
    assert [geometry["width"], geometry["height"]] == pytest.approx([2.0, 2.0])
    assert geometry["depth"] <= 0.002, "a plane is a thin square"
    X = scene.world(plane)
    assert X[:3, 2] == pytest.approx(shapes.PLANE["normal"], abs=1e-12), "the square's normal"
    square = apply(X, [[x, y, 0.0] for x in (-1, 1) for y in (-1, 1)])
    offset = np.array(shapes.PLANE["position"]) + shapes.PLANE["radius"] * np.array([0, 0, 1.0])
    heights = (square - offset) @ np.array(shapes.PLANE["normal"])
    assert np.abs(heights).max() < 1e-12, "the square is not in the plane moved by its radius"
    assert np.linalg.norm(square.mean(axis=0) - offset) < 1e-12, "not centred at the point"


def test_shapes(tmp_path: Path) -> None:
    import base64

    import numpy as np
    import umsgpack

    sys.path.insert(0, str(ROOT / "tests" / "plot"))
    import shape_obstacles as shapes

    from dmpfield_tools.arm import load_arm
    from dmpfield_tools.view.frames import read_recording
    from dmpfield_tools.view.scene import Scene

    log = tmp_path / "shapes.lcmlog"
    shapes.write_shapes_log(log)
    recording = read_recording(log, 30.0)
    kinds = [o.shape().kind for o in recording.frames[-1].obstacles]
    assert kinds == ["sphere", "box", "capsule", "plane"], kinds

    # Live: every frame drawn, the scene as it stands after the last.
    arm = load_arm(ROOT / "config" / "robots" / "iiwa14.urdf")
    scene = SceneRecorder()
    view = Scene(scene, arm, None, None)
    view.draw_static()
    for frame in recording.frames:
        view.draw(frame, paths=False)
    obstacles = sorted({p.split("/")[3] for p in scene.objects if "/obstacles/" in p})
    assert obstacles == ["1", "2", "3", "4"], obstacles
    check_shapes_scene(scene, "shape", -0.3 + shapes.SPHERE_TRAVEL)

    # --html: the page's commands (meshcat's export: base64 msgpack blobs).
    html = tmp_path / "shapes.html"
    result = run(ROOT / "tools" / "view", "--log", log, "--html", html)
    print(result.stdout)
    assert result.returncode == 0, result.stderr
    page = html.read_text(encoding="utf-8")
    commands = [
        umsgpack.unpackb(base64.b64decode(blob))
        for blob in re.findall(r"base64,([A-Za-z0-9+/=]+)\"", page)
    ]
    exported = SceneRecorder()
    tracks = {}
    for command in commands:
        if command["type"] == "set_object":
            exported.objects[command["path"]] = command["object"]
        elif command["type"] == "set_transform":
            exported.transforms[command["path"]] = np.array(command["matrix"]).reshape(4, 4).T
        elif command["type"] == "set_animation":
            for animation in command["animations"]:
                for track in animation["clip"]["tracks"]:
                    tracks[(animation["path"], track["name"])] = track["keys"]
    # The animated poses at the start: the obstacles' frames of the first frame.
    for i in ("1", "2", "3", "4"):
        path = f"/meshcat/obstacles/{i}"
        x, y, z, w = tracks[(path, ".quaternion")][0]["value"]  # three.js order
        from dmpfield_tools.plot.shapes import quaternion_matrix

        X = np.eye(4)
        X[:3, :3] = quaternion_matrix([w, x, y, z])
        X[:3, 3] = tracks[(path, ".position")][0]["value"]
        exported.transforms[path] = X
    check_shapes_scene(exported, "0", -0.3)
    sphere = [key["value"][1] for key in tracks[("/meshcat/obstacles/1", ".position")]]
    print(f"the sphere's y in the animation: {sphere[0]:.3f} .. {sphere[-1]:.3f} m")
    assert sphere[0] == pytest.approx(-0.3) and sphere[-1] == pytest.approx(-0.2), "no motion"
    assert all(a <= b for a, b in zip(sphere, sphere[1:], strict=False)), "the sphere goes back"


def test_shapes_change() -> None:
    """An obstacle growing (sphere 0.05 -> 0.1 m) and then turning into a box in an exported
    run."""
    import numpy as np

    from dmpfield_tools.arm import load_arm
    from dmpfield_tools.plot.shapes import Solid
    from dmpfield_tools.view.scene import Frame, ObstacleView, Scene

    def solid(k: int) -> Solid:
        if k >= 7:
            return Solid("box", np.array([0.5, 0, 0.5]), 0.0, half_extents=np.full(3, 0.1))
        return Solid("sphere", np.array([0.5, 0, 0.5]), 0.05 if k < 5 else 0.1)

    frames = [Frame(1_000_000 + 100_000 * k, np.zeros(7), 0, 0, 0, float("inf")) for k in range(10)]
    # And a volumetric field's ellipsoid that stays.
    semi = np.array([0.05, 0.1, 0.2])
    ellipsoid = Solid("sphere", np.array([0.0, 0.5, 0.5]), 0.2, semi_axes=semi)
    for k, frame in enumerate(frames):
        frame.obstacles = [ObstacleView(1, solid(k).centre, solid(k).radius, solid(k))]
        frame.obstacles.append(ObstacleView(2, ellipsoid.centre, 0.2, ellipsoid))

    class Tracks(SceneRecorder):
        def __init__(self) -> None:
            super().__init__()
            self.visible: dict[str, list] = {}

        def send(self, command: object) -> None:
            super().send(command)
            data = command.lower()
            if data["type"] == "set_animation":
                for animation in data["animations"]:
                    for track in animation["clip"]["tracks"]:
                        if track["name"] == ".visible":
                            self.visible[animation["path"]] = [k["value"] for k in track["keys"]]

    scene = Tracks()
    view = Scene(scene, load_arm(ROOT / "config" / "robots" / "iiwa14.urdf"), None, None)
    view.draw_static()
    view.draw(frames[0], paths=False)
    view.animate(frames, frames[0].utime)
    assert scene.geometry("/meshcat/obstacles/1/0/sphere")["radius"] == pytest.approx(0.05)
    assert scene.geometry("/meshcat/obstacles/1/1/sphere")["radius"] == pytest.approx(0.1)
    assert scene.geometry("/meshcat/obstacles/1/2/box")["width"] == pytest.approx(0.2)
    assert not any("/shape" in p for p in scene.objects), "the live drawing's geometry stayed"
    for k, held in ((0, range(0, 5)), (1, range(5, 7)), (2, range(7, 10))):
        expected = [i in held for i in range(10)]
        assert scene.visible[f"/meshcat/obstacles/1/{k}"] == expected, f"geometry {k}"
    # meshcat's ellipsoid: a unit sphere scaled by the semi-axes in its own matrix.
    ball = scene.objects["/meshcat/obstacles/2/0/sphere"]
    scale = np.array(ball["object"]["matrix"]).reshape(4, 4).T
    assert ball["geometries"][0]["radius"] == pytest.approx(1.0)
    assert np.diag(scale)[:3] == pytest.approx(semi), "the ellipsoid's semi-axes"
    assert "/meshcat/obstacles/2/1/sphere" not in scene.objects, "one geometry for one shape"
