# SPDX-License-Identifier: BSD-3-Clause
"""One obstacle of each shape, as obstacle_t entries in a synthetic LCM log and as a
configuration's `obstacles:` list, for tests/plot/test_plot.py and tests/view/test_view.py (and
test_browser.py). The log: 100 IIWA_STATUS and PLANNER_STATE messages of 10 ms (the arm at rest,
the planner's flange moving along x), PLANNER_OBSTACLES every 10th with the four obstacles; the
sphere moves 0.1 m along y over the run, the others stand.
"""

from pathlib import Path

import numpy as np

# id -> what the obstacle is (the position of the first message; the sphere moves along y).
SPHERE = {"id": 1, "position": [0.5, -0.3, 0.4], "radius": 0.08}
BOX = {
    "id": 2,
    "position": [0.55, 0.25, 0.3],
    "half_extents": [0.1, 0.05, 0.15],
    "yaw": np.radians(30.0),  # about z: the rotated rectangle in the top view
}
CAPSULE = {
    "id": 3,
    "position": [0.3, 0.5, 0.6],
    "radius": 0.04,
    "half_length": 0.12,
    "roll": np.radians(60.0),  # about x: its axis (the local z) tilted toward -y
}
PLANE = {"id": 4, "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "radius": 0.01}
SPHERE_TRAVEL = 0.1  # m along y over the run


def entries(types: object, k: int) -> list:
    """The four obstacle_t entries of the k-th PLANNER_OBSTACLES message (k = 0..9)."""
    obstacle_t = types.obstacle_t

    def entry(spec: dict, shape: int) -> object:
        e = obstacle_t()
        e.id = spec["id"]
        e.action = obstacle_t.ADD_OR_UPDATE
        e.position = list(spec["position"])
        e.radius = spec.get("radius", 0.0)
        e.field = obstacle_t.FIELD_DEFAULT
        e.shape = shape
        return e

    sphere = entry(SPHERE, obstacle_t.SHAPE_SPHERE)
    sphere.position = [0.5, -0.3 + SPHERE_TRAVEL * k / 9, 0.4]
    box = entry(BOX, obstacle_t.SHAPE_BOX)
    half = BOX["yaw"] / 2
    box.orientation = [np.cos(half), 0.0, 0.0, np.sin(half)]
    box.half_extents = list(BOX["half_extents"])
    capsule = entry(CAPSULE, obstacle_t.SHAPE_CAPSULE)
    half = CAPSULE["roll"] / 2
    capsule.orientation = [np.cos(half), np.sin(half), 0.0, 0.0]
    capsule.half_length = CAPSULE["half_length"]
    plane = entry(PLANE, obstacle_t.SHAPE_PLANE)
    plane.normal = list(PLANE["normal"])
    return [sphere, box, capsule, plane]


def write_shapes_log(path: Path) -> None:
    """The synthetic log (module comment) into `path`."""
    import lcm

    from dmpfield_tools.messages import lcm_types

    types = lcm_types()
    log = lcm.EventLog(str(path), "w", overwrite=True)
    q = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]
    for k in range(100):
        utime = 1_000_000 + 10_000 * k
        status = types.iiwa_status_t()
        status.utime = utime
        status.num_joints = 7
        status.joint_position_measured = q
        status.joint_velocity_estimated = [0.0] * 7
        status.joint_velocity_commanded = [0.0] * 7
        status.joint_torque_measured = [0.0] * 7
        status.num_obstacles = 4
        status.sim_time = utime * 1e-6
        status.flange_clearance = 0.2
        status.arm_clearance = 0.1
        state = types.planner_state_t()
        state.utime = utime
        state.state = types.planner_state_t.RUNNING
        state.desired_position = [0.4 + 0.002 * k, 0.0, 0.5]
        state.desired_orientation = [1.0, 0.0, 0.0, 0.0]
        state.measured_position = [0.4 + 0.002 * k, 0.001, 0.5]
        state.measured_orientation = [1.0, 0.0, 0.0, 0.0]
        state.min_clearance = 0.1
        state.num_obstacles = 4
        state.num_links = 0
        state.link_clearance = []
        if k % 10 == 0:
            message = types.obstacles_t()
            message.utime = 0
            message.obstacles = entries(types, k // 10)
            message.num_obstacles = len(message.obstacles)
            log.write_event(utime, "PLANNER_OBSTACLES", message.encode())
        log.write_event(utime, "IIWA_STATUS", status.encode())
        log.write_event(utime, "PLANNER_STATE", state.encode())
    log.close()


def config_text() -> str:
    """The same four obstacles (as in the log's first message) as an `obstacles:` list."""
    b, c, p = BOX, CAPSULE, PLANE
    return (
        "obstacles:\n"
        f"  - {{position: {SPHERE['position']}, radius: {SPHERE['radius']}}}\n"
        f"  - {{shape: box, position: {b['position']}, half_extents: {b['half_extents']},"
        f" rpy: [0, 0, {float(b['yaw'])!r}]}}\n"
        f"  - {{shape: capsule, position: {c['position']}, radius: {c['radius']},"
        f" half_length: {c['half_length']}, rpy: [{float(c['roll'])!r}, 0, 0]}}\n"
        f"  - {{shape: plane, position: {p['position']}, normal: {p['normal']},"
        f" radius: {p['radius']}}}\n"
    )


def box_rotation() -> np.ndarray:
    """The box's frame in the world: the yaw about z."""
    c, s = np.cos(BOX["yaw"]), np.sin(BOX["yaw"])
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def box_corners() -> np.ndarray:
    """(8, 3) the box's corners in the world."""
    R = box_rotation()
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return np.asarray(BOX["position"]) + (signs * BOX["half_extents"]) @ R.T


def capsule_axis() -> np.ndarray:
    """The capsule's unit axis (its local z) in the world."""
    return np.array([0.0, -np.sin(CAPSULE["roll"]), np.cos(CAPSULE["roll"])])
