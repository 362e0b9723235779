# SPDX-License-Identifier: BSD-3-Clause
"""tools/view in a real browser: Debian's chromium, headless, driven by Playwright (never
`playwright install`). pytest; one test function per ctest test (view.browser_*), each in its
own network namespace (tools/netns-run runs pytest in one):

    test_live      the closed loop running (tools/launch --view, real time): the canvas
                   shows the arm (orange pixels above a threshold), two screenshots
                   1 s apart differ (taken until they do, within a deadline that
                   scales), and the page asks for nothing but its own server;
    test_html      a recorded lockstep run exported with --html, opened from file://:
                   it plays (its animation time advances), frames at two times differ,
                   and it makes no network request;
    test_playback  tools/view --log: every arm pose the viewer sends (the scene data on
                   its websocket, not pixels) equals the forward kinematics (iiwa-kin,
                   the C++ kinematics) of the recorded IIWA_STATUS it names;
    test_shapes    the --html page of a synthetic log with one obstacle of each shape
                   (tests/plot/shape_obstacles.py): the four render, the pixels where
                   each one's centre projects (three.js's own camera projection) change
                   when it alone is shown (the arm hidden, it stands in front of some).

Skipped with the reason (the run exits 77, tests/conftest.py) when chromium or Playwright is
missing. With $DMPFIELD_SCREENSHOT_DIR set, test_html saves its frame of the arm beside the
obstacle there (docs/view.png in the README comes from it).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import pytest

if TYPE_CHECKING:  # imported where used: without them the test skips with the reason
    import numpy as np
    from playwright.sync_api import Browser, Playwright

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
BIN = Path(os.environ.get("DMPFIELD_BIN") or ROOT / "build/bin")
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",  # as root
    "--headless",
    "--enable-unsafe-swiftshader",  # WebGL without a GPU
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
CONFIG = ROOT / "config/iiwa_6dof_obstacle.yaml"
VIEWPORT = {"width": 1000, "height": 700}

# Every timeout times $DMPFIELD_TEST_TIME_SCALE (tests/test_support.hpp, time_scale).
TIME_SCALE = float(os.environ.get("DMPFIELD_TEST_TIME_SCALE") or 1)


def fail(message: str) -> NoReturn:
    pytest.fail(message, pytrace=False)


def browser(playwright: Playwright) -> Browser:
    return playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)


def arm_pixels(png: bytes) -> float:
    """Share of the screenshot's pixels in the arm's orange (0xFF7000, lit or shaded)."""
    from io import BytesIO

    import numpy as np
    from PIL import Image

    rgb = np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    orange = (r > 120) & (r - g > 60) & (g > 0.2 * r) & (g < 0.75 * r) & (b < 0.35 * r)
    return float(orange.mean())


def differing_pixels(a: bytes, b: bytes) -> int:
    from io import BytesIO

    import numpy as np
    from PIL import Image

    x = np.asarray(Image.open(BytesIO(a)).convert("RGB")).astype(int)
    y = np.asarray(Image.open(BytesIO(b)).convert("RGB")).astype(int)
    return int((np.abs(x - y).sum(axis=2) > 30).sum())


def record(work: Path) -> Path:
    """A lockstep closed-loop run of CONFIG with its LCM log (already inside a namespace)."""
    log = work / "run.lcmlog"
    result = subprocess.run(
        [str(ROOT / "tools/launch"), str(CONFIG), "--lockstep", "--log", str(log)],
        capture_output=True,
        text=True,
        env=dict(os.environ, DMPFIELD_RUN_DIR=str(work / "run")),
        check=False,
    )
    if result.returncode != 0:
        fail(f"tools/launch exited {result.returncode}: {result.stderr[-2000:]}")
    print(f"ok: recorded {log} ({log.stat().st_size} bytes)")
    return log


def wait_for_url(process: subprocess.Popen, what: str) -> str:
    """The URL a tools/view (or tools/launch --view) prints on its stdout."""
    deadline = time.monotonic() + 60 * TIME_SCALE
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            fail(f"{what} ended without printing its URL")
        match = re.search(r"view: URL (http://127\.0\.0\.1:\d+/static/)", line)
        if match:
            return match.group(1)
    fail(f"{what} printed no URL within 60 s")


def case_live(playwright: Playwright, work: Path) -> None:
    launch = subprocess.Popen(
        [str(ROOT / "tools/launch"), str(CONFIG), "--view"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=dict(os.environ, DMPFIELD_RUN_DIR=str(work / "run")),
    )
    try:
        url = wait_for_url(launch, "tools/launch --view")
        origin = url.split("/static/")[0]
        b = browser(playwright)
        page = b.new_page(viewport=VIEWPORT)
        requests, sockets = [], []
        page.on("request", lambda r: requests.append(r.url))
        page.on("websocket", lambda w: sockets.append(w.url))
        page.goto(url)
        # Screenshots 1 s apart until two show the arm and differ: however long the processes
        # take to start on a loaded machine (a deadline that scales, not a fixed window).
        deadline = time.monotonic() + 60 * TIME_SCALE
        share, changed = 0.0, 0
        first = page.screenshot()
        while time.monotonic() < deadline:
            page.wait_for_timeout(1000)
            second = page.screenshot()
            share, changed = arm_pixels(second), differing_pixels(first, second)
            if share >= 0.003 and changed >= 50:
                break
            first = second
        b.close()
    finally:
        launch.terminate()
        launch.wait(timeout=30 * TIME_SCALE)
    print(f"arm-coloured pixels: {share:.4f} of the canvas")
    if share < 0.003:
        fail(f"only {share:.4f} of the pixels have the arm's colour")
    print(f"pixels that changed in 1 s: {changed}")
    if changed < 50:
        fail(
            f"no two screenshots 1 s apart differ in more than {changed} pixels: the arm does not "
            "move"
        )
    foreign = [
        u
        for u in requests + sockets
        if not re.match(rf"(http|ws)://127\.0\.0\.1:{origin.rsplit(':', 1)[1]}/", u + "/")
    ]
    print(f"requests: {len(requests)} HTTP, websockets {sockets}")
    if foreign:
        fail(f"the page asked for something else than its own server: {foreign[:5]}")
    if not sockets:
        fail("the page opened no websocket to its server")
    print("ok: live view shows the moving arm, only its own server asked")


def case_html(playwright: Playwright, work: Path) -> None:
    log = record(work)
    html = work / "run.html"
    subprocess.run(
        [str(ROOT / "tools/view"), "--log", str(log), "--html", str(html), "--config", str(CONFIG)],
        check=True,
    )
    b = browser(playwright)
    page = b.new_page(viewport=VIEWPORT)
    requests = []
    page.on("request", lambda r: requests.append(r.url))
    page.on("websocket", lambda w: requests.append(w.url))
    page.goto(html.as_uri())
    page.wait_for_timeout(1500)
    t1 = page.evaluate("viewer.animator.time")
    page.wait_for_timeout(1000)
    t2 = page.evaluate("viewer.animator.time")
    print(f"animation time {t1:.3f} s, 1 s later {t2:.3f} s")
    if not t2 > t1:
        fail("the exported animation does not play")
    frames = []
    for t in (1.0, 6.5):
        page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({t})")
        page.wait_for_timeout(500)
        frames.append(page.screenshot())
    b.close()
    changed = differing_pixels(*frames)
    print(f"pixels that differ between t = 1 s and t = 6.5 s: {changed}")
    if changed < 200:
        fail("the frames at 1 s and 6.5 s do not differ")
    foreign = [u for u in requests if not (u.startswith("file://") or u.startswith("data:"))]
    if foreign:
        fail(f"the exported page made network requests: {foreign[:5]}")
    if os.environ.get("DMPFIELD_SCREENSHOT_DIR"):
        out = Path(os.environ["DMPFIELD_SCREENSHOT_DIR"]) / "view.png"
        out.write_bytes(frames[1])
        print(f"saved {out}")
    print("ok: the exported HTML plays offline")


# Each obstacle's centre in canvas pixels (three.js projects with the page's camera).
PROJECT_OBSTACLES = """() => {
  const canvas = viewer.renderer.domElement.getBoundingClientRect();
  const out = {};
  for (const id of ["1", "2", "3", "4"]) {
    const node = viewer.scene_tree.find(["meshcat", "obstacles", id]).object;
    const p = node.position.clone();  // a Vector3 (THREE is not a global of the page)
    node.getWorldPosition(p);
    p.project(viewer.camera);
    out[id] = [canvas.left + (p.x + 1) / 2 * canvas.width,
               canvas.top + (1 - p.y) / 2 * canvas.height];
  }
  return out;
}"""


def case_shapes(playwright: Playwright, work: Path) -> None:
    import sys
    from io import BytesIO

    import numpy as np
    from PIL import Image

    sys.path.insert(0, str(ROOT / "tests" / "plot"))
    import shape_obstacles

    log = work / "shapes.lcmlog"
    shape_obstacles.write_shapes_log(log)
    html = work / "shapes.html"
    subprocess.run([str(ROOT / "tools/view"), "--log", str(log), "--html", str(html)], check=True)
    b = browser(playwright)
    page = b.new_page(viewport=VIEWPORT)
    page.goto(html.as_uri())
    page.wait_for_timeout(1500)
    page.evaluate("viewer.animator.pause(); viewer.animator.seek(0.5); viewer.set_dirty()")
    page.wait_for_timeout(500)
    centres = page.evaluate(PROJECT_OBSTACLES)
    # Each obstacle alone (the arm and the others hidden by scaling their nodes to nothing;
    # the animation drives only the poses and visibility) against none of them.
    scale = "viewer.scene_tree.find({}).object.scale.setScalar({}); viewer.set_dirty()"
    page.evaluate(scale.format('["meshcat", "arm"]', 1e-9))
    page.wait_for_timeout(500)
    if os.environ.get("DMPFIELD_SCREENSHOT_DIR"):
        out = Path(os.environ["DMPFIELD_SCREENSHOT_DIR"]) / "view_shapes.png"
        out.write_bytes(page.screenshot())
        print(f"saved {out}")
    for i in centres:
        page.evaluate(scale.format(f'["meshcat", "obstacles", "{i}"]', 1e-9))
    page.wait_for_timeout(500)
    empty = page.screenshot()
    alone = {}
    for i in centres:
        page.evaluate(scale.format(f'["meshcat", "obstacles", "{i}"]', 1))
        page.wait_for_timeout(500)
        alone[i] = page.screenshot()
        page.evaluate(scale.format(f'["meshcat", "obstacles", "{i}"]', 1e-9))
    b.close()

    def rgb(png: bytes) -> np.ndarray:
        return np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)

    x = rgb(empty)
    names = {"1": "sphere", "2": "box", "3": "capsule", "4": "plane"}
    for i, (u, v) in sorted(centres.items()):
        changed = np.abs(x - rgb(alone[i])).sum(axis=2) > 30
        u, v = int(round(u)), int(round(v))
        if not (3 <= u < x.shape[1] - 3 and 3 <= v < x.shape[0] - 3):
            fail(f"the {names[i]}'s centre projects outside the page: ({u}, {v})")
        share = float(changed[v - 3 : v + 4, u - 3 : u + 4].mean())
        print(
            f"{names[i]}: {int(changed.sum())} pixels change when it alone is shown; its centre at "
            f"pixel ({u}, {v}), {share:.2f} of the 7 x 7 around it change"
        )
        if share < 0.5:
            fail(f"the {names[i]} is not drawn where its centre projects ({share:.2f} changed)")
    print("ok: the four shapes render where they are")


def fk(q: list[float] | np.ndarray, link: str) -> tuple[np.ndarray, np.ndarray]:
    import numpy as np

    result = subprocess.run(
        [
            str(BIN / "iiwa-kin"),
            "fk",
            "--q",
            ",".join(repr(float(v)) for v in q),
            "--frame",
            link,
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    data = json.loads(result.stdout.splitlines()[-1])
    w, x, y, z = data["orientation_wxyz"]
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return R, np.array(data["position"])


def case_playback(playwright: Playwright, work: Path) -> None:
    import lcm
    import numpy as np
    import umsgpack

    from dmpfield_tools.messages import lcm_types

    iiwa_status_t = lcm_types().iiwa_status_t

    log = record(work)
    statuses = {}
    for event in lcm.EventLog(str(log), "r"):
        if event.channel == "IIWA_STATUS":
            s = iiwa_status_t.decode(event.data)
            statuses[s.utime] = list(s.joint_position_measured)
    view = subprocess.Popen(
        [str(ROOT / "tools/view"), "--log", str(log), "--speed", "8", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    frames = []  # (utime, {link: 4x4}) in the order the viewer sent them
    try:
        url = wait_for_url(view, "tools/view --log")
        b = browser(playwright)
        page = b.new_page(viewport=VIEWPORT)
        poses = {}

        def on_frame(payload: str | bytes) -> None:
            if isinstance(payload, str):
                return
            command = umsgpack.unpackb(payload)
            path = command.get("path", "")
            if command["type"] == "set_transform" and re.fullmatch(r"/meshcat/arm/[^/]+", path):
                poses[path.rsplit("/", 1)[1]] = np.array(command["matrix"]).reshape(4, 4).T
            elif command["type"] == "set_property" and path == "/meshcat/arm":
                if command["property"] == "userdata" and poses:
                    frames.append((command["value"]["utime"], dict(poses)))

        page.on("websocket", lambda ws: ws.on("framereceived", on_frame))
        page.goto(url)
        deadline = time.monotonic() + 120 * TIME_SCALE
        while time.monotonic() < deadline:
            line = view.stdout.readline()
            if "playback done" in line or not line:
                break
        # Playwright delivers the frames with a delay: until the last status's frame is in.
        last = max(statuses)
        while time.monotonic() < deadline and not (frames and frames[-1][0] == last):
            page.wait_for_timeout(200)
        b.close()
    finally:
        view.terminate()
        view.wait(timeout=30 * TIME_SCALE)
    print(f"frames the viewer sent: {len(frames)}")
    if len(frames) < 100:
        fail(f"only {len(frames)} frames reached the page")
    utimes = [u for u, _ in frames]
    if utimes != sorted(utimes) or utimes[-1] != max(statuses):
        fail("the frames do not run through the recording in order up to its last status")
    worst = 0.0
    checked = 0
    for utime, poses in frames[:: max(1, len(frames) // 12)]:
        if utime not in statuses:
            fail(f"a frame names status utime {utime}, which the log does not hold")
        for link in ("iiwa_link_2", "iiwa_link_4", "iiwa_link_7", "iiwa_link_ee"):
            R, p = fk(statuses[utime], link)
            X = poses[link]
            worst = max(worst, np.abs(X[:3, :3] - R).max(), np.abs(X[:3, 3] - p).max())
            checked += 1
    print(f"{checked} link poses against iiwa-kin: largest difference {worst:.3g}")
    if worst > 1e-9:
        fail(f"the drawn pose differs from the recorded status by {worst:.3g}")
    print("ok: the poses in playback are the recorded statuses'")


@pytest.fixture
def playwright() -> Iterator[Playwright]:
    """Playwright's sync API with Debian's chromium; the test skips when either is missing."""
    if not Path(CHROMIUM).is_file():
        pytest.skip(f"{CHROMIUM} is missing (tools/setup installs Debian's chromium as root)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("Playwright is not installed in .venv (tools/setup installs it)")
    with sync_playwright() as driver:
        yield driver


def test_live(playwright: Playwright, tmp_path: Path) -> None:
    case_live(playwright, tmp_path)


def test_html(playwright: Playwright, tmp_path: Path) -> None:
    case_html(playwright, tmp_path)


def test_playback(playwright: Playwright, tmp_path: Path) -> None:
    case_playback(playwright, tmp_path)


def test_shapes(playwright: Playwright, tmp_path: Path) -> None:
    case_shapes(playwright, tmp_path)
