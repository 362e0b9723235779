# SPDX-License-Identifier: BSD-3-Clause
"""Reading an LCM log of the running system (lcm-logger, tools/launch --log) for `tools/plot log`
(plotted by dmpfield_tools.plot.lcm_log) and its text summary. Reads the channels PLANNER_STATE
(dmpfield.planner_state_t) and IIWA_STATUS (dmpfield.iiwa_status_t) with the Python types
generated into <build>/python, <build> being $DMPFIELD_BUILD or <repo>/build, and the obstacles:
those the planner reports on PLANNER_OBSTACLES, or, in a log without that channel, the entries
added on OBSTACLES (obstacles_t both); the other channels are counted only. Also opens a log for
tools/view's playback (open_lcm_log).
"""

import struct
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import lcm
import numpy as np

from dmpfield_tools.arm import UrdfError, load_arm
from dmpfield_tools.messages import clearances, lcm_types, state_codes, state_name
from dmpfield_tools.plot.common import PlotError, require_file
from dmpfield_tools.plot.shapes import Solid, solid_of_message


@dataclass
class PlannerSeries:
    """PLANNER_STATE over time, n messages in log order."""

    t: np.ndarray  # (n,) s since the log's first message
    state: np.ndarray  # (n,) planner_state_t.WAITING ... FAULT
    first_fault: str  # reason of the first FAULT, "" without one
    desired_position: np.ndarray  # (n, 3) m, world; NaN before RUNNING
    measured_position: np.ndarray  # (n, 3) m, world; NaN while WAITING
    min_clearance: np.ndarray  # (n,) m, NaN without obstacles or while WAITING
    goal_position_error: np.ndarray  # (n,) m, NaN while WAITING
    goal_orientation_error: np.ndarray  # (n,) rad, NaN while WAITING
    tick_compute_us: np.ndarray  # (n,) us
    period_error_us: np.ndarray  # (n,) us
    overruns: int  # cumulative, last message
    messages_rejected: int  # cumulative, last message
    # (t, state, reason) at the start of every STALLED or GOAL_BLOCKED span, in log order
    stalls: list = field(default_factory=list)


@dataclass
class StatusSeries:
    """IIWA_STATUS over time, n messages in log order, N joints."""

    t: np.ndarray  # (n,) s since the log's first message
    joint_velocity: np.ndarray  # (n, N) rad/s, estimated
    num_contacts: np.ndarray  # (n,) contact pairs in the last step
    contacts_total: int  # cumulative, last message
    watchdog_engaged: np.ndarray  # (n,) bool
    commands_rejected: int  # cumulative, last message
    flange_clearance: np.ndarray  # (n,) m, NaN without obstacles
    arm_clearance: np.ndarray  # (n,) m, NaN without obstacles
    velocity_limits: np.ndarray | None  # (N,) rad/s from the URDF; None when its N differs


@dataclass
class LogObstacle:
    """One obstacle (by id) of the log's obstacle messages: its solid in the last message that
    holds it and its centre in each of them."""

    id: int
    solid: Solid
    centres: np.ndarray  # (m, 3) m, world, in log order
    channel: str  # PLANNER_OBSTACLES or OBSTACLES


@dataclass
class LcmLog:
    """What tools/plot reads from one log."""

    path: Path
    counts: Counter  # channel -> events
    skipped: Counter  # channel -> messages that did not decode (or changed joint count)
    planner: PlannerSeries | None
    status: StatusSeries | None
    obstacles: list = field(default_factory=list)  # LogObstacle, by id


def _log_obstacles(reported: list, sent: list) -> list[LogObstacle]:
    """The obstacles of the PLANNER_OBSTACLES messages `reported`, else of the OBSTACLES
    messages `sent` (their ADD_OR_UPDATE entries, without those that are no valid solid), by
    id."""
    messages, channel = (reported, "PLANNER_OBSTACLES") if reported else (sent, "OBSTACLES")
    solids: dict[int, Solid] = {}
    centres: dict[int, list] = {}
    for message in messages:
        for entry in message.obstacles[: message.num_obstacles]:
            if channel == "OBSTACLES" and entry.action != 0:  # REMOVE, REMOVE_ALL
                continue
            solid = solid_of_message(entry)
            if not solid.drawable():  # an entry the nodes refuse (OBSTACLES is not checked)
                continue
            solids[entry.id] = solid
            centres.setdefault(entry.id, []).append(list(entry.position))
    return [
        LogObstacle(i, solids[i], np.array(centres[i], dtype=float), channel)
        for i in sorted(solids)
    ]


def open_lcm_log(path: Path) -> lcm.EventLog:
    """The LCM log `path` opened for reading; PlotError when it is missing or cannot be opened."""
    require_file(path, "LCM log")
    try:
        return lcm.EventLog(str(path), "r")
    except OSError as error:
        raise PlotError(f"LCM log {path}: cannot open it: {error.strerror or error}") from error


def read_lcm_log(path: Path, urdf: Path) -> LcmLog:
    """Reads PLANNER_STATE and IIWA_STATUS from the log `path`, the joint speed limits from the
    arm's `urdf`; PlotError when the log holds neither channel or the URDF is unreadable."""
    try:
        velocity_limits = load_arm(urdf).velocity_limits()
    except UrdfError as error:
        raise PlotError(str(error)) from error
    types = lcm_types()
    planner_state_t, iiwa_status_t = types.planner_state_t, types.iiwa_status_t
    obstacle_messages = {"PLANNER_OBSTACLES": [], "OBSTACLES": []}
    counts: Counter = Counter()
    skipped: Counter = Counter()
    planner_messages = []
    status_messages = []
    log = open_lcm_log(path)
    for event in log:
        counts[event.channel] += 1
        if event.channel == "PLANNER_STATE":
            kind, messages = planner_state_t, planner_messages
        elif event.channel == "IIWA_STATUS":
            kind, messages = iiwa_status_t, status_messages
        elif event.channel in obstacle_messages:
            kind, messages = types.obstacles_t, obstacle_messages[event.channel]
        else:
            continue
        try:
            messages.append(kind.decode(event.data))
        except (ValueError, struct.error):
            skipped[event.channel] += 1
    log.close()
    if not counts:
        raise PlotError(f"LCM log {path}: no events (not an LCM log file?)")
    if not planner_messages and not status_messages:
        channels = ", ".join(f"{channel} {n}" for channel, n in sorted(counts.items()))
        undecodable = "".join(f"; {n} {channel} did not decode" for channel, n in skipped.items())
        raise PlotError(
            f"LCM log {path}: no PLANNER_STATE or IIWA_STATUS messages (events: {channels}"
            f"{undecodable})"
        )
    t0 = min(m[0].utime for m in (planner_messages, status_messages) if m)
    return LcmLog(
        path=path,
        counts=counts,
        skipped=skipped,
        planner=_planner_series(planner_messages, t0) if planner_messages else None,
        status=(
            _status_series(status_messages, t0, skipped, velocity_limits)
            if status_messages
            else None
        ),
        obstacles=_log_obstacles(
            obstacle_messages["PLANNER_OBSTACLES"], obstacle_messages["OBSTACLES"]
        ),
    )


def _planner_series(messages: list, t0: int) -> PlannerSeries:
    """The messages as arrays; what the planner does not know yet is NaN: everything while
    WAITING (no IIWA_STATUS yet), the desired position while APPROACHING (no DMP yet)."""
    codes = state_codes()
    faults = [m.fault for m in messages if m.state == codes["fault"]]
    state = np.array([m.state for m in messages])
    paused = (codes["stalled"], codes["goal_blocked"])
    stalls = [
        ((m.utime - t0) * 1e-6, m.state, m.fault)
        for k, m in enumerate(messages)
        if m.state in paused and (k == 0 or messages[k - 1].state != m.state)
    ]

    def known(values: list, first_state: int) -> np.ndarray:
        array = np.array(values, dtype=float)
        array[state < first_state] = np.nan
        return array

    return PlannerSeries(
        t=(np.array([m.utime for m in messages], dtype=np.int64) - t0) * 1e-6,
        state=state,
        first_fault=faults[0] if faults else "",
        desired_position=known([m.desired_position for m in messages], codes["running"]),
        measured_position=known([m.measured_position for m in messages], codes["approaching"]),
        min_clearance=known(clearances([m.min_clearance for m in messages]), codes["approaching"]),
        goal_position_error=known([m.goal_position_error for m in messages], codes["approaching"]),
        goal_orientation_error=known(
            [m.goal_orientation_error for m in messages], codes["approaching"]
        ),
        tick_compute_us=np.array([m.tick_compute_us for m in messages]),
        period_error_us=np.array([m.period_error_us for m in messages]),
        overruns=messages[-1].overruns,
        messages_rejected=messages[-1].messages_rejected,
        stalls=stalls,
    )


def _status_series(
    messages: list, t0: int, skipped: Counter, velocity_limits: np.ndarray
) -> StatusSeries:
    joints = messages[0].num_joints
    kept = [m for m in messages if m.num_joints == joints]
    if len(kept) < len(messages):
        skipped["IIWA_STATUS"] += len(messages) - len(kept)
    return StatusSeries(
        t=(np.array([m.utime for m in kept], dtype=np.int64) - t0) * 1e-6,
        joint_velocity=np.array([m.joint_velocity_estimated for m in kept]).reshape(-1, joints),
        num_contacts=np.array([m.num_contacts for m in kept]),
        contacts_total=kept[-1].contacts_total,
        watchdog_engaged=np.array([m.watchdog_engaged for m in kept], dtype=bool),
        commands_rejected=kept[-1].commands_rejected,
        flange_clearance=clearances([m.flange_clearance for m in kept]),
        arm_clearance=clearances([m.arm_clearance for m in kept]),
        velocity_limits=velocity_limits if len(velocity_limits) == joints else None,
    )


def duration(data: LcmLog) -> float:
    """s from the first to the last PLANNER_STATE or IIWA_STATUS (by utime)."""
    return max(series.t.max() for series in (data.planner, data.status) if series is not None)


def velocity_ratio(status: StatusSeries) -> np.ndarray | None:
    """(n, N) |qd_i| / limit_i with the URDF's limits, None when its joint count differs."""
    if status.velocity_limits is None:
        return None
    return np.abs(status.joint_velocity) / status.velocity_limits


def state_spans(planner: PlannerSeries) -> list[tuple[int, float, float]]:
    """(state, t_begin, t_end) for each run of equal planner states."""
    changes = np.flatnonzero(np.diff(planner.state)) + 1
    begins = np.concatenate([[0], changes])
    ends = np.concatenate([changes, [len(planner.t) - 1]])
    return [
        (int(planner.state[b]), planner.t[b], planner.t[e])
        for b, e in zip(begins, ends, strict=False)
    ]


def tracking_error(planner: PlannerSeries) -> np.ndarray:
    """(n,) |p_desired - p_measured| in m, NaN before the DMP runs."""
    return np.linalg.norm(planner.desired_position - planner.measured_position, axis=1)


def _maximum_text(values: np.ndarray, unit: str) -> str:
    """ "2.31 mm" for the largest non-NaN value, "-" when all are NaN."""
    return "-" if np.all(np.isnan(values)) else f"{np.nanmax(values):.3g} {unit}"


def _minimum(t: np.ndarray, values: np.ndarray, unit: str) -> str:
    """ "0.210 m at 7.20 s" for the smallest non-NaN value, "no obstacle" when all are NaN."""
    if np.all(np.isnan(values)):
        return "no obstacle"
    k = int(np.nanargmin(values))
    return f"{values[k]:.4f} {unit} at {t[k]:.2f} s"


def summarize(data: LcmLog) -> list[str]:
    """The text summary: duration, states, errors, clearance, joint speeds, contacts, timing."""
    counts = ", ".join(f"{channel} {n}" for channel, n in sorted(data.counts.items()))
    lines = [f"log {data.path}: {sum(data.counts.values())} events ({counts})"]
    if data.skipped:
        lines.append(
            "skipped (undecodable or inconsistent): "
            + ", ".join(f"{c} {n}" for c, n in sorted(data.skipped.items()))
        )
    lines.append(f"duration: {duration(data):.3f} s of message time (utime)")
    planner, status = data.planner, data.status
    clearance = []
    if planner is not None:
        starts = ", ".join(f"{state_name(s)} from {b:.3f} s" for s, b, _ in state_spans(planner))
        lines.append(f"planner states: {starts}")
        if planner.first_fault:
            lines.append(f"planner fault: {planner.first_fault}")
        for t, code, reason in planner.stalls:
            lines.append(f"planner {state_name(code)} at {t:.3f} s: {reason}")
        tracking = tracking_error(planner)
        lines.append(
            f"goal error at the end: {planner.goal_position_error[-1]:.4g} m, "
            f"{planner.goal_orientation_error[-1]:.4g} rad; max tracking error "
            f"|p_desired - p_measured| {_maximum_text(1e3 * tracking, 'mm')}"
        )
        clearance.append(f"planner flange {_minimum(planner.t, planner.min_clearance, 'm')}")
    if status is not None:
        clearance.append(f"sim flange {_minimum(status.t, status.flange_clearance, 'm')}")
        clearance.append(f"sim arm {_minimum(status.t, status.arm_clearance, 'm')}")
    lines.append("min clearance: " + "; ".join(clearance))
    if data.obstacles:
        kinds = Counter(o.solid.kind for o in data.obstacles)
        shapes = ", ".join(f"{n} {kind}" for kind, n in sorted(kinds.items()))
        lines.append(
            f"obstacles: {len(data.obstacles)} ({shapes}) from {data.obstacles[0].channel}"
        )
    if status is not None:
        ratio = velocity_ratio(status)
        if ratio is not None:
            k, joint = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
            lines.append(
                f"max velocity ratio |qd_i|/limit_i: {ratio[k, joint]:.3f} "
                f"(joint {joint + 1} at {status.t[k]:.2f} s)"
            )
        else:
            lines.append(
                f"max |qd_i|: {np.max(np.abs(status.joint_velocity)):.3f} rad/s "
                f"({status.joint_velocity.shape[1]} joints: not the URDF's)"
            )
        lines.append(
            f"contacts: {int(np.count_nonzero(status.num_contacts))} statuses with contacts "
            f"(contacts_total {status.contacts_total}); watchdog engaged in "
            f"{int(np.count_nonzero(status.watchdog_engaged))} statuses; commands rejected "
            f"{status.commands_rejected}"
        )
    if planner is not None:
        lines.append(
            f"ticks: compute mean {np.mean(planner.tick_compute_us):.1f} us, max "
            f"{np.max(planner.tick_compute_us):.1f} us; |period error| max "
            f"{np.max(np.abs(planner.period_error_us)):.1f} us; overruns {planner.overruns}; "
            f"messages rejected {planner.messages_rejected}"
        )
    return lines
