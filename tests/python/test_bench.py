# SPDX-License-Identifier: BSD-3-Clause
"""python -m dmpfield.bench and the docs example (docs/python_example.py). The bench: refused
with exit code 2 and one line when movement_primitives is not installed (it is never a dependency
of the module); the steering case stays out of the formulas' differences. The example runs and
writes its PNG."""

import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import pytest

import dmpfield.bench as bench


@pytest.mark.skipif(
    importlib.util.find_spec("movement_primitives") is not None,
    reason="movement_primitives is installed here",
)
def test_bench_without_the_peer_exits_2() -> None:
    run = subprocess.run([sys.executable, "-m", "dmpfield.bench"], capture_output=True, text=True)
    assert run.returncode == 2
    assert "movement_primitives is not installed" in run.stderr


def test_bench_rejects_bad_rounds() -> None:
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--rounds", "0"])
    assert exit_info.value.code == 2


def test_steering_case_is_off_the_path_and_below_the_cut() -> None:
    s = bench.STEER
    # The term past 90 degrees is below 1e-9 of gamma |v| (dmpfield cuts it there).
    assert (math.pi / 2) * math.exp(-s["beta"] * math.pi / 2) < 1e-8
    assert s["alpha"] / 4 == s["beta_y"]


def test_the_docs_example_runs_and_writes_its_png(root: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "example.png"
    run = subprocess.run(
        [sys.executable, str(root / "docs" / "python_example.py"), str(out)],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    assert out.stat().st_size > 10000 and out.read_bytes()[:4] == b"\x89PNG"
