# SPDX-License-Identifier: BSD-3-Clause
"""The project's Python tools, one package (tools/pyproject.toml, name dmpfield-tools):

- dmpfield_tools.plot: tools/plot, dmp-rollout CSVs and LCM logs into PNGs;
- dmpfield_tools.plot_scenarios: tools/plot-scenarios, the report of dmp-scenarios --json;
- dmpfield_tools.view: tools/view, the arm, its obstacles and paths in 3-D with meshcat;
- dmpfield_tools.drakesim: tools/drake-sim, Drake's simulation of the iiwa on LCM;
- dmpfield_tools.launch: tools/launch, the loop's processes started, supervised and stopped;
- dmpfield_tools.teach: tools/teach, a waypoint demonstration in the simulator, recorded;
- what they share: the arm read from its URDF (arm.py), the LCM message types generated at
  build time with the planner's state names and the "no obstacle" clearance (messages.py), and
  the tools' input error (errors.py).

Each fact has one source: joint limits and shapes come from the URDF, state codes and names from
lcmtypes/planner_state_t.lcm through lcm-gen's classes. tools/setup makes the package importable
from .venv (a .pth file naming tools/); the bash launchers in tools/ run `python -m` on it.
"""

import re
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
"""The checkout the package lives in (tools/dmpfield_tools/ -> the repository's root)."""


def _version() -> str:
    """The version of project(dmpfield VERSION X.Y.Z ...) in CMakeLists.txt (tools/version reads
    the same line); "0+unknown" outside a checkout."""
    try:
        text = (REPO_ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    except OSError:
        return "0+unknown"
    found = re.search(r"^project\(dmpfield VERSION ([0-9][0-9.]*) ", text, re.MULTILINE)
    return found.group(1) if found else "0+unknown"


__version__ = _version()
