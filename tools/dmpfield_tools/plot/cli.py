# SPDX-License-Identifier: BSD-3-Clause
"""The command line of tools/plot: `rollout`, `log` and `sweep` modes; bad input exits 2 with
one line."""

import argparse
import sys
from pathlib import Path

from dmpfield_tools import REPO_ROOT
from dmpfield_tools.plot.common import PlotError

DEFAULT_URDF = REPO_ROOT / "config" / "robots" / "iiwa14.urdf"

_DESCRIPTION = """\
Plots the project's outputs into a PNG.

  tools/plot rollout CSV [--config YAML] [--out PNG]
      A CSV written by dmp-rollout (config/README.md "What dmp-rollout writes"). D = 2: the x-y
      path of the rollout and the demonstration with start and end markers, the deviation
      |y - y_demo| and the clearance over time (report figures 3.1-3.4); D = 3: the path in 3-D
      and its top (x-y) and side (x-z) views;
      other D: each dimension over time vs the demonstration; an orientation part: the
      quaternion components and the angle to the demonstration over time. Moving obstacles
      (o<i>_x columns) are drawn as their centres' paths. Static obstacles are not in the CSV:
      --config reads the experiment file's `obstacles:` list and draws them as circles (2-D) or
      spheres (3-D) of their radius, points as crosses, boxes, capsules and planes (3-D: `shape`,
      `half_extents`, `half_length`, `rpy` = [roll, pitch, yaw] rad with R = Rz(yaw) Ry(pitch)
      Rx(roll), `normal`) as wireframes; clearances are to the solid's surface.

  tools/plot log LCMLOG [--out PNG]
      An LCM log of the running system (lcm-logger, tools/launch --log). Panels over message
      time: flange desired vs measured position (PLANNER_STATE), goal position and orientation
      errors, clearance (PLANNER_STATE.min_clearance, IIWA_STATUS.flange_clearance and
      arm_clearance; "no obstacle" is left out) with contacts, joint speeds |qd_i| / limit_i
      against the URDF's limits (IIWA_STATUS.joint_velocity_estimated; --urdf), the planner's tick
      compute time and period error; the planner's state shades them. Below, the flange's path
      and the log's obstacles (PLANNER_OBSTACLES, else OBSTACLES: spheres, boxes, capsules,
      planes) in a top view (x-y), a side view (x-z) and in 3-D. Prints a summary: duration,
      states, goal errors, minimum clearances, obstacles, largest velocity ratio, contacts,
      timing. The message types come from $DMPFIELD_BUILD/python (default <repo>/build/python).

  tools/plot sweep JSON [--out PNG]
      The scaling curves of `dmp-bench --sweep` (its last line, saved to a file): the DMP step
      and fit against N, dimensions and samples, and the whole-arm tick against the obstacles,
      each beside the code it replaced (tools/dmpfield_tools/plot/sweep.py).

Exit codes: 0 done, 2 bad command line or input (one line on stderr)."""


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line of stderr and exit code 2."""

    def error(self, message: str) -> None:
        self.exit(2, f"plot: {message} (see tools/plot --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="tools/plot",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    modes = parser.add_subparsers(
        dest="mode", required=True, metavar="{rollout,log,sweep}", parser_class=_Parser
    )
    rollout = modes.add_parser(
        "rollout",
        help="plot a dmp-rollout CSV",
        description="Plots a dmp-rollout CSV (see tools/plot --help).",
    )
    rollout.add_argument(
        "csv", type=Path, metavar="CSV", help="the CSV written by dmp-rollout --csv"
    )
    rollout.add_argument(
        "--config",
        type=Path,
        metavar="YAML",
        help="the experiment file, for its obstacles (static ones are not in the CSV)",
    )
    rollout.add_argument(
        "--out", type=Path, metavar="PNG", help="output PNG (default: the CSV's path with .png)"
    )
    log = modes.add_parser(
        "log",
        help="plot an LCM log of the running system",
        description="Plots an LCM log (see tools/plot --help).",
    )
    log.add_argument("log", type=Path, metavar="LCMLOG", help="an LCM log file (lcm-logger)")
    log.add_argument("--out", type=Path, metavar="PNG", help="output PNG (default: LCMLOG.png)")
    log.add_argument(
        "--urdf",
        type=Path,
        metavar="URDF",
        default=DEFAULT_URDF,
        help="the arm's URDF, for the joint speed limits (default: config/robots/iiwa14.urdf)",
    )
    sweep = modes.add_parser(
        "sweep",
        help="plot dmp-bench --sweep's curves",
        description="Plots dmp-bench --sweep's last line (see tools/plot --help).",
    )
    sweep.add_argument("json", type=Path, metavar="JSON", help="dmp-bench --sweep's output")
    sweep.add_argument("--out", type=Path, metavar="PNG", help="output PNG (default: JSON.png)")
    return parser


def _run_sweep(args: argparse.Namespace) -> None:
    from dmpfield_tools.plot.sweep import plot_sweep

    out = args.out or args.json.with_suffix(".png")
    print(f"{args.json}: {plot_sweep(args.json, out)}")
    print(f"wrote {out}")


def _run_rollout(args: argparse.Namespace) -> None:
    from dmpfield_tools.plot.config_obstacles import read_config_obstacles
    from dmpfield_tools.plot.rollout import plot_rollout, read_rollout_csv

    rollout = read_rollout_csv(args.csv)
    obstacles = read_config_obstacles(args.config) if args.config is not None else None
    out = args.out or args.csv.with_suffix(".png")
    summary = plot_rollout(rollout, obstacles, out)
    print(f"{args.csv}: {summary}")
    print(f"wrote {out}")


def _run_log(args: argparse.Namespace) -> None:
    from dmpfield_tools.plot.lcm_log import plot_lcm_log, read_lcm_log, summarize

    data = read_lcm_log(args.log, args.urdf)
    out = args.out or args.log.with_name(args.log.name + ".png")
    plot_lcm_log(data, out)
    print("\n".join(summarize(data)))
    print(f"wrote {out}")


def main(argv: list[str]) -> int:
    """Runs tools/plot with the arguments `argv`; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        {"rollout": _run_rollout, "log": _run_log, "sweep": _run_sweep}[args.mode](args)
    except PlotError as error:
        print(f"plot: {error}", file=sys.stderr)
        return 2
    return 0
