# SPDX-License-Identifier: BSD-3-Clause
"""From LCM messages to drawn frames: the latest IIWA_STATUS, PLANNER_STATE, PLANNER_OBSTACLES
and PLANNER_GOAL, decoded with the project's Python message classes (lcm-gen --python, read
through dmpfield_tools.messages.lcm_types), and log playback
(dmpfield_tools.plot.lcm_log_data.open_lcm_log).

Time of a frame: the utime of its IIWA_STATUS (simulated time, the same in realtime and lockstep
runs). A log's frames are its statuses thinned to `fps` per second of status time, each with the
planner's state and obstacles received before it in the log; the last status ends them.
"""

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dmpfield_tools.arm import pose
from dmpfield_tools.messages import lcm_types
from dmpfield_tools.plot.common import PlotError
from dmpfield_tools.plot.lcm_log_data import open_lcm_log
from dmpfield_tools.plot.shapes import quaternion_matrix, solid_of_message
from dmpfield_tools.view.scene import Frame, ObstacleView

CHANNELS = ("IIWA_STATUS", "PLANNER_STATE", "PLANNER_OBSTACLES", "PLANNER_GOAL")


class Tracker:
    """The latest message of each channel the viewer reads; frame() combines them."""

    def __init__(self) -> None:
        types = lcm_types()
        self._decoders = {
            "IIWA_STATUS": types.iiwa_status_t,
            "PLANNER_STATE": types.planner_state_t,
            "PLANNER_OBSTACLES": types.obstacles_t,
            "PLANNER_GOAL": types.planner_goal_t,
        }
        self.status = None
        self.state = None
        self.obstacles = []
        self.goal = None  # 4x4, from the latest PLANNER_GOAL
        self.goal_changed = False
        self.rejected = 0  # messages that did not decode

    def handle(self, channel: str, data: bytes) -> bool:
        """Takes one message; True when it was a new IIWA_STATUS."""
        decoder = self._decoders.get(channel)
        if decoder is None:
            return False
        try:
            message = decoder.decode(data)
        except (ValueError, struct.error):
            self.rejected += 1
            return False
        if channel == "IIWA_STATUS":
            self.status = message
            return True
        if channel == "PLANNER_STATE":
            self.state = message
        elif channel == "PLANNER_OBSTACLES":
            views = [
                ObstacleView(
                    o.id, np.array(o.position, dtype=float), float(o.radius), solid_of_message(o)
                )
                for o in message.obstacles[: message.num_obstacles]
            ]
            # The planner never reports an invalid solid; a damaged log could hold one.
            self.obstacles = [v for v in views if v.solid.drawable()]
        else:
            rotation = np.eye(3) if self.goal is None else self.goal[:3, :3]
            if message.has_orientation:
                rotation = quaternion_matrix(message.orientation)
            self.goal = pose(rotation, message.position)
            self.goal_changed = True
        return False

    def frame(self) -> Frame | None:
        s = self.status
        if s is None:
            return None
        frame = Frame(
            utime=s.utime,
            q=np.array(s.joint_position_measured[: s.num_joints], dtype=float),
            contact_links=s.contact_links,
            num_contacts=s.num_contacts,
            contacts_total=s.contacts_total,
            arm_clearance=s.arm_clearance,
            obstacles=list(self.obstacles),
        )
        p = self.state
        if p is not None:
            frame.state = p.state
            frame.fault = p.fault
            frame.phase = p.phase
            frame.time = p.time
            frame.goal_position_error = p.goal_position_error
            frame.goal_orientation_error = p.goal_orientation_error
            frame.min_clearance = p.min_clearance
            if p.state in (1, 2, 3):  # approaching, running, done: the poses are known
                frame.measured_position = np.array(p.measured_position, dtype=float)
            if p.state in (2, 3):  # the DMP's desired pose exists once it runs
                frame.desired_position = np.array(p.desired_position, dtype=float)
        return frame


@dataclass
class Recording:
    """A log's frames (in status-time order) and its PLANNER_GOAL poses with their frame index."""

    frames: list
    goals: list  # (frame index from which it holds, 4x4)
    t0_utime: int
    counts: dict


def read_recording(path: Path, fps: float) -> Recording:
    """The frames of the LCM log `path`, `fps` per second of status time; PlotError on bad input."""
    tracker = Tracker()
    frames = []
    goals = []
    counts = {}
    next_utime = None
    log = open_lcm_log(path)
    for event in log:
        counts[event.channel] = counts.get(event.channel, 0) + 1
        if not tracker.handle(event.channel, event.data):
            if tracker.goal_changed:
                tracker.goal_changed = False
                goals.append((len(frames), tracker.goal))
            continue
        utime = tracker.status.utime
        if next_utime is None or utime >= next_utime or utime < frames[-1].utime:
            frames.append(tracker.frame())
            next_utime = utime + 1e6 / fps
    log.close()
    if frames and tracker.status.utime != frames[-1].utime:
        frames.append(tracker.frame())  # the run's last status ends the playback
    if not counts:
        raise PlotError(f"LCM log {path}: no events (not an LCM log file?)")
    if not frames:
        channels = ", ".join(f"{c} {n}" for c, n in sorted(counts.items()))
        raise PlotError(f"LCM log {path}: no IIWA_STATUS messages (events: {channels})")
    return Recording(frames=frames, goals=goals, t0_utime=frames[0].utime, counts=counts)
