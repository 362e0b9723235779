# SPDX-License-Identifier: BSD-3-Clause
"""tools/view: the running system or a recorded run in 3-D, in a web page (meshcat).

    tools/view [--lcm-url URL] [--port P] [--config CONFIG]            live, from LCM
    tools/view --log FILE [--speed X] [--port P] [--config CONFIG]     playback of a log
    tools/view --log FILE --html OUT.html [--config CONFIG]            one self-contained page

Live and playback serve http://127.0.0.1:PORT/static/ (printed on stdout as "view: URL ...");
--port 0, the default, takes a free port. Playback starts when the first page connects and
plays the log at --speed times its status time. The page and the export need no network: meshcat
bundles three.js. --config (a planner configuration) adds the demonstrated path and the goal
frame. Exit codes: 0, 2 for bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dmpfield_tools import REPO_ROOT
from dmpfield_tools.arm import Arm, UrdfError, load_arm, pose
from dmpfield_tools.plot.common import PlotError
from dmpfield_tools.view.frames import (
    CHANNELS,
    Recording,
    Tracker,
    quaternion_matrix,
    read_recording,
)

if TYPE_CHECKING:  # imported where they are used: --html needs neither tornado's loop nor LCM
    import lcm
    from tornado.ioloop import IOLoop

    from dmpfield_tools.view.scene import Scene
    from dmpfield_tools.view.server import SceneServer

ROOT = REPO_ROOT
DRAW_PERIOD_S = 1 / 30  # s between live frames


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="tools/view", description=__doc__.split("\n")[0])
    parser.add_argument("--lcm-url", default="", help="LCM URL (live; default LCM's)")
    parser.add_argument("--port", type=int, default=0, help="TCP port of the page, 0: a free one")
    parser.add_argument("--log", type=Path, help="play this LCM log instead of live messages")
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed (status time)")
    parser.add_argument("--html", type=Path, help="with --log: write the run as one HTML file")
    parser.add_argument("--config", type=Path, help="planner configuration: demo path and goal")
    parser.add_argument("--urdf", type=Path, default=ROOT / "config/robots/iiwa14.urdf")
    parser.add_argument("--fps", type=float, default=30.0, help="frames per second of the log")
    args = parser.parse_args(argv)
    if args.html is not None and args.log is None:
        parser.error("--html needs --log FILE")
    if not args.speed > 0 or not args.fps > 0:
        parser.error("--speed and --fps must be > 0")
    if not 0 <= args.port <= 65535:
        parser.error(f"--port {args.port}: expected 0..65535")
    return args


def demonstration(config: Path | None) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(demo path (n, 3), goal 4x4) of a planner configuration, from dmp-replay --demo-path."""
    if config is None:
        return None, None
    if not config.is_file():
        raise PlotError(f"--config {config}: no such file")
    binary = Path(os.environ.get("DMPFIELD_BIN") or ROOT / "build/bin") / "dmp-replay"
    result = subprocess.run(
        [str(binary), "--demo-path", str(config)], capture_output=True, text=True, check=False
    )
    if result.returncode != 0:
        raise PlotError(f"--config {config}: {result.stderr.strip() or 'dmp-replay failed'}")
    rows = [
        [float(v) for v in line.split(",")]
        for line in result.stdout.splitlines()
        if line and not line.startswith("t,")
    ]
    data = np.array(rows)
    goal = pose(quaternion_matrix(data[-1, 4:8]), data[-1, 1:4])
    return data[:, 1:4], goal


def export_html(
    args: argparse.Namespace, arm: Arm, demo: np.ndarray | None, goal: np.ndarray | None
) -> None:
    from dmpfield_tools.view.scene import Scene
    from dmpfield_tools.view.server import SceneServer

    recording = read_recording(args.log, args.fps)
    server = SceneServer(port=None)
    scene = Scene(server, arm, demo, goal)
    scene.draw_static()
    for _, X in recording.goals[-1:]:
        scene.set_goal(X)
    scene.draw(recording.frames[0], paths=False)
    scene.animate(recording.frames, recording.t0_utime)
    try:
        args.html.parent.mkdir(parents=True, exist_ok=True)
        args.html.write_text(server.static_html(), encoding="utf-8")
    except OSError as error:
        raise PlotError(f"cannot write {args.html}: {error.strerror or error}") from error
    duration = (recording.frames[-1].utime - recording.t0_utime) / 1e6
    print(
        f"view: wrote {args.html} ({args.html.stat().st_size} bytes): {len(recording.frames)} "
        f"frames, {duration:.2f} s of {args.log}; open it in a browser, offline: file://"
        f"{args.html.resolve()}"
    )


def serve(
    args: argparse.Namespace, arm: Arm, demo: np.ndarray | None, goal: np.ndarray | None
) -> None:
    import tornado.ioloop

    from dmpfield_tools.view.scene import Scene
    from dmpfield_tools.view.server import SceneServer

    loop = tornado.ioloop.IOLoop.current()
    server = SceneServer(port=args.port)
    scene = Scene(server, arm, demo, goal)
    scene.draw_static()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: loop.add_callback_from_signal(loop.stop))
    if args.log is None:
        bus = _live(args, loop, scene)  # noqa: F841 (holds the subscriptions)
        print(f"view: URL {server.web_url} (live, LCM {args.lcm_url or 'default URL'})", flush=True)
    else:
        recording = read_recording(args.log, args.fps)
        print(
            f"view: URL {server.web_url} (playback of {args.log}, {len(recording.frames)} frames, "
            f"speed {args.speed:g}; starts when a page connects)",
            flush=True,
        )
        _playback(args, loop, server, scene, recording)
    loop.start()


def _live(args: argparse.Namespace, loop: IOLoop, scene: Scene) -> lcm.LCM:
    import lcm
    import tornado.ioloop

    bus = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    tracker = Tracker()
    latest = {}  # channel -> the latest bytes: only those are decoded

    def receive(channel: str, data: bytes) -> None:
        latest[channel] = data

    for channel in CHANNELS:
        bus.subscribe(channel, receive)

    def readable(fd: int, events: int) -> None:
        while bus.handle_timeout(0) > 0:
            pass

    loop.add_handler(bus.fileno(), readable, tornado.ioloop.IOLoop.READ)
    last = {"utime": None}

    def draw() -> None:
        for channel, data in list(latest.items()):
            tracker.handle(channel, data)
        latest.clear()
        if tracker.goal_changed:
            tracker.goal_changed = False
            scene.set_goal(tracker.goal)
        frame = tracker.frame()
        if frame is not None and frame.utime != last["utime"]:
            last["utime"] = frame.utime
            scene.draw(frame)

    tornado.ioloop.PeriodicCallback(draw, DRAW_PERIOD_S * 1000).start()
    return bus


def _playback(
    args: argparse.Namespace,
    loop: IOLoop,
    server: SceneServer,
    scene: Scene,
    recording: Recording,
) -> None:
    goals = dict(recording.goals)
    state = {"index": 0, "start": None}

    def step() -> None:
        if state["start"] is None:
            if not server.websocket_pool:
                loop.call_later(0.05, step)
                return
            state["start"] = time.monotonic()
        i = state["index"]
        frame = recording.frames[i]
        if i in goals:
            scene.set_goal(goals[i])
        scene.draw(frame)
        state["index"] = i + 1
        if i + 1 == len(recording.frames):
            scene.draw_paths()
            print(f"view: playback done ({len(recording.frames)} frames)", flush=True)
            return
        due = (recording.frames[i + 1].utime - recording.t0_utime) / 1e6 / args.speed
        loop.call_at(loop.time() + max(0.0, state["start"] + due - time.monotonic()), step)

    loop.add_callback(step)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        arm = load_arm(args.urdf)
        demo, goal = demonstration(args.config)
        if args.html is not None:
            export_html(args, arm, demo, goal)
        else:
            serve(args, arm, demo, goal)
    except (PlotError, UrdfError) as error:
        print(f"view: {error}", file=sys.stderr)
        return 2
    return 0
