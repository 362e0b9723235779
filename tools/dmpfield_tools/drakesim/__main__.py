# SPDX-License-Identifier: BSD-3-Clause
"""Command line of tools/drake-sim (see __init__.py and `tools/drake-sim --help`)."""

import argparse
import math
import os
import signal
import sys
from types import FrameType

from dmpfield_tools import REPO_ROOT
from dmpfield_tools.drakesim.simulation import DrakeSim, SetupError, SimSettings


def _parse(argv: list[str]) -> argparse.Namespace:
    root = str(REPO_ROOT)
    parser = argparse.ArgumentParser(
        prog="drake-sim",
        description="Drake's simulation of the KUKA iiwa (MultibodyPlant, SimIiwaDriver, "
        "IiwaCommandReceiver, IiwaStatusSender) on LCM: subscribes drake.lcmt_iiwa_command, "
        "publishes drake.lcmt_iiwa_status every status period. Exit codes: 0 after SIGINT, "
        "SIGTERM or --duration, 2 for a bad command line or model, 1 for other errors.",
    )
    parser.add_argument(
        "--urdf",
        default=os.path.join(root, "config", "robots", "iiwa14.urdf"),
        help="the arm (default config/robots/iiwa14.urdf)",
    )
    parser.add_argument(
        "--sim-config",
        default=os.path.join(root, "config", "sim.yaml"),
        help="iiwa-sim's configuration, for its initial_q (default config/sim.yaml)",
    )
    parser.add_argument(
        "--lcm-url",
        default=os.environ.get("LCM_DEFAULT_URL", ""),
        help="LCM URL (default: $LCM_DEFAULT_URL or LCM's multicast default)",
    )
    parser.add_argument(
        "--status-channel",
        default="IIWA_STATUS",
        help="channel of drake.lcmt_iiwa_status (default IIWA_STATUS)",
    )
    parser.add_argument(
        "--command-channel",
        default="IIWA_COMMAND",
        help="channel of drake.lcmt_iiwa_command (default IIWA_COMMAND)",
    )
    parser.add_argument(
        "--time-step",
        type=float,
        default=1e-3,
        help="MultibodyPlant's discrete time step, s (default 0.001)",
    )
    parser.add_argument(
        "--status-period",
        type=float,
        default=0.005,
        help="s between status messages, the driver's period (default 0.005)",
    )
    parser.add_argument(
        "--realtime-rate",
        type=float,
        default=1.0,
        help="target real-time rate, 0: as fast as possible (default 1)",
    )
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="after each status, wait for the command whose utime equals it "
        "(at most --lockstep-timeout s of wall time), then simulate one status "
        "period: deterministic and as fast as the commanding process",
    )
    parser.add_argument(
        "--lockstep-timeout",
        type=float,
        default=1.0,
        help="wall time (s) to wait for a command in lockstep (default 1)",
    )
    parser.add_argument(
        "--duration",
        type=float,
        default=math.inf,
        help="simulated time (s) after which to stop (default: run until SIGINT or SIGTERM)",
    )
    args = parser.parse_args(argv)
    positive = {
        "--time-step": args.time_step,
        "--status-period": args.status_period,
        "--lockstep-timeout": args.lockstep_timeout,
        "--duration": args.duration,
    }
    for name, value in positive.items():
        if not value > 0:
            parser.error(f"{name} {value}: expected a number > 0")
    if not (args.realtime_rate >= 0 and math.isfinite(args.realtime_rate)):
        parser.error(f"--realtime-rate {args.realtime_rate}: expected a finite number >= 0")
    return args


def main(argv: list[str] | None = None) -> int:
    args = _parse(sys.argv[1:] if argv is None else argv)
    stop = {"requested": False}

    def request_stop(signum: int, _frame: FrameType | None) -> None:
        stop["requested"] = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    try:
        sim = DrakeSim(
            SimSettings(
                urdf=args.urdf,
                sim_config=args.sim_config,
                lcm_url=args.lcm_url,
                status_channel=args.status_channel,
                command_channel=args.command_channel,
                time_step=args.time_step,
                status_period=args.status_period,
            )
        )
    except SetupError as e:
        print(f"drake-sim: {e}", file=sys.stderr)
        return 2
    try:
        if args.lockstep:
            sim.run_lockstep(args.duration, args.lockstep_timeout, lambda: stop["requested"])
        else:
            sim.run_realtime(args.duration, args.realtime_rate, lambda: stop["requested"])
    except RuntimeError as e:
        print(f"drake-sim: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
