# SPDX-License-Identifier: BSD-3-Clause
"""Teaching, the whole path with the real processes (issue 19): tools/teach moves the simulated
arm through joint-space waypoints and records it, dmp-learn learns the recording into a model
file, the planner runs the model with an obstacle the demonstration never saw (tools/launch
--lockstep --isolated), and tools/replay --check re-runs that log to the same commands. Exit
code 77 (skipped) without network namespaces."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
BIN = Path(os.environ.get("DMPFIELD_BIN") or ROOT / "build" / "bin")
SKIPPED = 77

WAYPOINTS = """# q1..q7 (rad): a reach from the simulator's start pose, through one waypoint
0.3, 0.6, 0.0, -1.0, 0.0, 0.9, 0.2
0.5, 0.7, 0.1, -0.9, 0.1, 1.0, 0.3
"""


def run(*command: str | Path, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(c) for c in command], capture_output=True, text=True, check=False, timeout=timeout
    )


def test_whole_path(tmp_path: Path) -> None:
    waypoints = tmp_path / "waypoints.txt"
    waypoints.write_text(WAYPOINTS)
    demo = tmp_path / "demo.lcm"
    taught = run(
        ROOT / "tools" / "netns-run",
        ROOT / "tools" / "teach",
        "--waypoints",
        waypoints,
        "--log",
        demo,
    )
    if taught.returncode == SKIPPED:
        pytest.skip(taught.stderr.strip())
    assert taught.returncode == 0, taught.stderr[-2000:]
    assert "from the last waypoint" in taught.stderr

    model = tmp_path / "model.json"
    learned = run(BIN / "dmp-learn", demo, "--out", model, "--mode", "pose")
    assert learned.returncode == 0, learned.stderr
    report = json.loads(learned.stdout.strip().splitlines()[-1])
    print("dmp-learn:", report)
    assert report["rmse_m"] < 2e-3 and report["goal_error_m"] < 1e-3

    # A sphere 6 cm beside the taught path's middle, which the demonstration never saw.
    path = np.array(json.loads(model.read_text())["demonstration"]["position"]["value"])
    middle = path[len(path) // 2]
    centre = middle + np.array([0.0, 0.0, 0.06])
    config = tmp_path / "taught.yaml"
    config.write_text(
        f"dmp: {{model: {model}}}\n"
        "obstacles:\n"
        f"  - {{position: [{centre[0]:.6f}, {centre[1]:.6f}, {centre[2]:.6f}], radius: 0.03, "
        "field: modulation}\n"
        "planner:\n"
        "  mode: pose\n"
        f"  urdf: {ROOT / 'config' / 'robots' / 'iiwa14.urdf'}\n"
    )
    log = tmp_path / "run.lcm"
    launched = run(
        ROOT / "tools" / "launch",
        config,
        "--lockstep",
        "--isolated",
        "--log",
        log,
        "--timeout",
        "300",
    )
    if launched.returncode == SKIPPED:
        pytest.skip(launched.stderr.strip())
    summary = json.loads(launched.stdout.strip().splitlines()[-1])
    print("launch:", summary)
    assert launched.returncode == 0, launched.stderr[-2000:]
    assert summary["state"] == "done"
    assert summary["contacts"] == 0
    assert summary["goal_position_error_m"] <= 2e-3
    assert summary["min_clearance_m"] > 0.0

    replayed = run(ROOT / "tools" / "replay", log, "--config", config, "--check")
    print("replay:", replayed.stdout[-500:])
    assert replayed.returncode == 0, replayed.stdout[-2000:] + replayed.stderr[-2000:]
