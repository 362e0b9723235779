# SPDX-License-Identifier: BSD-3-Clause
"""What tools/view draws, as meshcat commands: the arm (its collision shapes, orange, a link red
while it touches an obstacle), the obstacles the planner acts on (translucent: spheres, a
volumetric field's ellipsoids, boxes, capsules and planes), the demonstrated path (white), the
DMP's desired path so far (cyan), the measured flange path (yellow), the goal frame and one text
line (state, phase, goal errors, clearance, contacts).

Scene paths, under /meshcat: arm/<link>/ok/<k> and arm/<link>/touch/<k> (the k-th collision shape
in the arm's and in the contact colour; one of the two groups is visible), obstacles/<id> (the
obstacle's frame: its centre and rotation, a plane's point moved out by its radius with z along
the normal) holding its geometry at true size in obstacles/<id>/<k>: "sphere" (a sphere or an
ellipsoid), "box" (the box of half_extents + radius), "cylinder", "end0" and "end1" (a capsule:
its cylinder along the local z and the spheres at -/+ half_length), "plane" (a 2 m x 2 m square,
1 mm thick, in the local x-y); k is "shape" live, the index of the obstacle's geometry among those
it had in an exported animation (the others are hidden). paths/{demo,desired,measured}, goal,
status_text. Every frame also sets arm.userData = {"utime": status utime}, so that a page (or a
test) knows which IIWA_STATUS the drawn pose is.
"""

import io
from dataclasses import dataclass, field
from typing import Protocol

import meshcat.geometry as g
import numpy as np
from meshcat.animation import Animation
from meshcat.commands import Delete, SetAnimation, SetObject, SetProperty, SetTransform
from meshcat.path import Path
from PIL import Image, ImageDraw, ImageFont

from dmpfield_tools.arm import Arm, Shape, pose
from dmpfield_tools.messages import NO_OBSTACLE, clearance_text, state_name
from dmpfield_tools.plot.shapes import PLANE_SIZE, Solid, plane_rotation

Command = Delete | SetAnimation | SetObject | SetProperty | SetTransform  # what a Scene sends


class Sender(Protocol):
    """Where a Scene's commands go: a SceneServer (its pages, its HTML export)."""

    def send(self, command: Command) -> None: ...


ARM_COLOUR = 0xFF7000  # orange
CONTACT_COLOUR = 0xFF0000  # red
OBSTACLE_COLOUR = 0x3070FF
OBSTACLE_OPACITY = 0.35
PLANE_OPACITY = 0.2
PLANE_THICKNESS = 0.001  # m
DEMO_COLOUR = 0xFFFFFF
DESIRED_COLOUR = 0x00FFFF
MEASURED_COLOUR = 0xFFD000
_ROOT = ("meshcat",)
_TEXT_SIZE = (2048, 64)  # pixels of the text line's texture
_TEXT_WIDTH = 1.8  # m, its width in the scene
SCENE_DROP = 0.55  # m: the scene is drawn this much lower, so that the view centres on the arm


def scene_path(*parts: object) -> Path:
    return Path(_ROOT + tuple(str(p) for p in parts))


@dataclass
class ObstacleView:
    id: int
    position: np.ndarray  # m, world
    radius: float  # m
    solid: Solid | None = None  # None: the sphere of position and radius

    def shape(self) -> Solid:
        if self.solid is None:
            return Solid("sphere", np.asarray(self.position, dtype=float), self.radius)
        return self.solid


_Y_TO_Z = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # meshcat's cylinders lie along y


def obstacle_pose(solid: Solid) -> np.ndarray:
    """The 4x4 pose of obstacles/<id>: the solid's frame in the world (module comment)."""
    if solid.kind == "plane":
        return pose(plane_rotation(solid.normal), solid.plane_point())
    if solid.kind in ("box", "capsule"):
        return pose(np.asarray(solid.rotation, dtype=float), solid.centre)
    return pose(np.eye(3), solid.centre)


def geometry_key(solid: Solid) -> tuple:
    """What decides the drawn geometry (not the pose), to 0.1 um."""
    if solid.kind == "box":
        sizes = tuple(np.asarray(solid.half_extents) + solid.radius)
    elif solid.kind == "capsule":
        sizes = (solid.radius, solid.half_length)
    elif solid.kind == "plane":
        sizes = ()
    elif solid.semi_axes is not None:
        sizes = ("ellipsoid", *solid.semi_axes)
    else:
        sizes = (solid.radius,)
    return (solid.kind, *(round(float(v), 7) if not isinstance(v, str) else v for v in sizes))


def obstacle_parts(solid: Solid) -> list[tuple[str, g.Mesh, np.ndarray | None]]:
    """(name, mesh, transform in the obstacle's frame or None) of the drawn geometry."""
    opacity = PLANE_OPACITY if solid.kind == "plane" else OBSTACLE_OPACITY
    material = g.MeshLambertMaterial(color=OBSTACLE_COLOUR, opacity=opacity, transparent=True)
    if solid.kind == "box":
        size = 2 * (np.asarray(solid.half_extents, dtype=float) + solid.radius)
        return [("box", g.Mesh(g.Box(list(size)), material), None)]
    if solid.kind == "plane":
        plate = g.Box([PLANE_SIZE, PLANE_SIZE, PLANE_THICKNESS])
        return [("plane", g.Mesh(plate, material), None)]
    if solid.kind == "capsule":
        r, h = max(solid.radius, 1e-4), solid.half_length
        parts = [("end0", g.Mesh(g.Sphere(r), material), pose(np.eye(3), [0, 0, -h]))]
        parts.append(("end1", g.Mesh(g.Sphere(r), material), pose(np.eye(3), [0, 0, h])))
        if h > 0:
            cylinder = g.Mesh(g.Cylinder(2 * h, r), material)
            parts.append(("cylinder", cylinder, pose(_Y_TO_Z, np.zeros(3))))
        return parts
    if solid.semi_axes is not None:
        semi = [max(float(a), 1e-4) for a in solid.semi_axes]
        return [("sphere", g.Mesh(g.Ellipsoid(semi), material), None)]
    return [("sphere", g.Mesh(g.Sphere(max(solid.radius, 1e-4)), material), None)]


@dataclass
class Frame:
    """What one drawn instant shows, from the latest messages."""

    utime: int  # us, IIWA_STATUS.utime of the pose
    q: np.ndarray  # rad
    contact_links: int  # bitmask, IIWA_STATUS.contact_links
    num_contacts: int
    contacts_total: int
    arm_clearance: float  # m, NO_OBSTACLE (+inf): no obstacle
    obstacles: list = field(default_factory=list)  # ObstacleView
    state: int | None = None  # planner_state_t.state, None before any PLANNER_STATE
    phase: float = float("nan")
    time: float = float("nan")
    goal_position_error: float = float("nan")
    goal_orientation_error: float = float("nan")
    min_clearance: float = NO_OBSTACLE
    desired_position: np.ndarray | None = None  # m, while running
    measured_position: np.ndarray | None = None
    fault: str = ""


def status_line(frame: Frame) -> str:
    """The text line: state, phase, goal errors, clearances and contacts."""
    if frame.state is None:
        state = "no PLANNER_STATE"
    else:
        state = state_name(frame.state)
    parts = [f"t {frame.utime / 1e6:.2f} s", state]
    if frame.fault:
        parts[-1] += f" ({frame.fault})"
    if frame.state is not None:
        parts.append(f"phase {frame.phase:.3f}")
        parts.append(
            f"goal {frame.goal_position_error:.4f} m {frame.goal_orientation_error:.4f} rad"
        )
    clearance = "clearance " + clearance_text(frame.min_clearance)
    if frame.arm_clearance != NO_OBSTACLE:
        clearance += f" (arm {clearance_text(frame.arm_clearance)})"
    parts.append(clearance)
    parts.append(f"contacts {frame.num_contacts} (total {frame.contacts_total})")
    return "  ".join(parts)


def _text_png(text: str) -> bytes:
    image = Image.new("RGB", _TEXT_SIZE, (20, 20, 30))
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=34)
    draw.text((16, 10), text, fill=(255, 255, 255), font=font)
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue()


def _shape_object(shape: Shape, colour: int, opacity: float = 1.0) -> g.Mesh:
    material = g.MeshLambertMaterial(color=colour, opacity=opacity, transparent=opacity < 1.0)
    if shape.kind == "cylinder":
        geometry = g.Cylinder(shape.length, shape.radius)
    elif shape.kind == "sphere":
        geometry = g.Sphere(shape.radius)
    else:
        geometry = g.Box(list(shape.size))
    return g.Mesh(geometry, material)


def _shape_transform(shape: Shape) -> np.ndarray:
    """meshcat's cylinders lie along y, the URDF's along z: rotate y onto z."""
    if shape.kind != "cylinder":
        return shape.X_LS
    return shape.X_LS @ pose(_Y_TO_Z, np.zeros(3))


def _line(points: np.ndarray, colour: int) -> g.Line:
    return g.Line(
        g.PointsGeometry(np.asarray(points, dtype=float).T), g.LineBasicMaterial(color=colour)
    )


class Scene:
    """Draws frames into a sender (SceneServer) for live viewing, or into an animation."""

    PATH_REDRAW_S = 0.25  # s of status time between redraws of the growing paths

    def __init__(
        self, sender: Sender, arm: Arm, demo_path: np.ndarray | None, goal: np.ndarray | None
    ) -> None:
        self.sender = sender
        self.arm = arm
        self.demo_path = demo_path  # (n, 3) m, or None
        self.goal = goal  # 4x4 goal frame, or None
        self._touching = {}  # link -> drawn as touching
        self._obstacles = {}  # id -> geometry_key drawn
        self._desired = []
        self._measured = []
        self._last_path_utime = None
        self._text = None

    def send(self, command: Command) -> None:
        self.sender.send(command)

    def draw_static(self) -> None:
        """The arm's shapes, the demonstrated path, the goal frame and the camera."""
        for link in self.arm.links:
            for variant, colour in (("ok", ARM_COLOUR), ("touch", CONTACT_COLOUR)):
                for k, shape in enumerate(link.shapes):
                    path = scene_path("arm", link.name, variant, k)
                    self.send(SetObject(_shape_object(shape, colour), path=path))
                    self.send(SetTransform(_shape_transform(shape), path))
            self.send(SetProperty("visible", False, scene_path("arm", link.name, "touch")))
            self._touching[link.name] = False
        if self.demo_path is not None and len(self.demo_path) > 1:
            self.send(
                SetObject(_line(self.demo_path, DEMO_COLOUR), path=scene_path("paths", "demo"))
            )
        if self.goal is not None:
            self._draw_goal(self.goal)
        # The camera looks at the origin: the scene (under /meshcat) is lowered by SCENE_DROP so
        # that the middle of the arm is there, and meshcat's grid and axes (at the origin) are
        # hidden. The camera at (1.5, -1.3, 1.0) m (its frame is y up: position [x, z, -y]).
        self.send(SetTransform(pose(np.eye(3), [0.0, 0.0, -SCENE_DROP]), Path(_ROOT)))
        for helper in ("Grid", "Axes"):
            self.send(SetProperty("visible", False, Path((helper,))))
        camera = Path(("Cameras", "default", "rotated", "<object>"))
        self.send(SetProperty("position", [1.5, 1.0, 1.3], camera))
        self.send(SetProperty("zoom", 1.3, camera))

    def _draw_goal(self, X_WG: np.ndarray) -> None:
        for axis, colour in enumerate((0xFF0000, 0x00C000, 0x0000FF)):
            direction = np.zeros(3)
            direction[axis] = 1.0
            # A cylinder (along its y) from the goal's origin along the axis, 0.12 m long.
            R = np.eye(3)
            if axis == 0:
                R = np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])
            elif axis == 2:
                R = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
            path = scene_path("goal", "xyz"[axis])
            self.send(
                SetObject(
                    g.Mesh(g.Cylinder(0.12, 0.006), g.MeshLambertMaterial(color=colour)), path=path
                )
            )
            self.send(SetTransform(pose(R, 0.06 * direction), path))
        self.send(SetTransform(X_WG, scene_path("goal")))

    def set_goal(self, X_WG: np.ndarray) -> None:
        self.goal = X_WG
        self._draw_goal(X_WG)

    def draw(self, frame: Frame, paths: bool = True) -> None:
        """One live frame: pose, contact colours, obstacles, paths (every PATH_REDRAW_S), text."""
        for link, X in self.arm.link_poses(frame.q).items():
            self.send(SetTransform(X, scene_path("arm", link)))
        for link in self.arm.links:
            touching = bool(frame.contact_links >> link.body & 1)
            if touching != self._touching[link.name]:
                self._touching[link.name] = touching
                self.send(SetProperty("visible", not touching, scene_path("arm", link.name, "ok")))
                self.send(SetProperty("visible", touching, scene_path("arm", link.name, "touch")))
        self._draw_obstacles(frame.obstacles)
        if frame.desired_position is not None:
            self._desired.append(frame.desired_position)
        if frame.measured_position is not None:
            self._measured.append(frame.measured_position)
        if paths and (
            self._last_path_utime is None
            or frame.utime - self._last_path_utime >= self.PATH_REDRAW_S * 1e6
            or frame.utime < self._last_path_utime
        ):
            self._last_path_utime = frame.utime
            self.draw_paths()
        text = status_line(frame)
        if text != self._text:
            self._text = text
            self.draw_text(text)
        self.send(SetProperty("userData", {"utime": int(frame.utime)}, scene_path("arm")))

    def draw_paths(self) -> None:
        for name, points, colour in (
            ("desired", self._desired, DESIRED_COLOUR),
            ("measured", self._measured, MEASURED_COLOUR),
        ):
            if len(points) > 1:
                self.send(
                    SetObject(_line(np.array(points), colour), path=scene_path("paths", name))
                )

    def _send_parts(self, solid: Solid, *path: object) -> None:
        for name, mesh, X in obstacle_parts(solid):
            self.send(SetObject(mesh, path=scene_path(*path, name)))
            if X is not None:
                self.send(SetTransform(X, scene_path(*path, name)))

    def _draw_obstacles(self, obstacles: list) -> None:
        seen = {}
        for obstacle in obstacles:
            solid = obstacle.shape()
            key = geometry_key(solid)
            seen[obstacle.id] = key
            if self._obstacles.get(obstacle.id) != key:
                self.send(Delete(scene_path("obstacles", obstacle.id, "shape")))
                self._send_parts(solid, "obstacles", obstacle.id, "shape")
            self.send(SetTransform(obstacle_pose(solid), scene_path("obstacles", obstacle.id)))
        for gone in self._obstacles.keys() - seen.keys():
            self.send(Delete(scene_path("obstacles", gone)))
        self._obstacles = seen

    def draw_text(self, text: str) -> None:
        """The text line as a textured plate below the arm, turned toward the camera."""
        texture = g.ImageTexture(image=g.PngImage(_text_png(text)))
        height = _TEXT_WIDTH * _TEXT_SIZE[1] / _TEXT_SIZE[0]
        # A box's +x face shows its texture with u along -z and v along y (three.js), so the
        # plate is long along its z, then stood up: its z along the world's -y, its y up.
        plate = g.Mesh(g.Box([0.002, height, _TEXT_WIDTH]), g.MeshBasicMaterial(map=texture))
        self.send(SetObject(plate, path=scene_path("status_text")))
        yaw = np.arctan2(-1.3, 1.5)
        Rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
        Rx = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
        self.send(SetTransform(pose(Rz @ Rx, [0.2, -0.2, -0.25]), scene_path("status_text")))

    def animate(self, frames: list, t0_utime: int) -> None:
        """The whole run as one meshcat animation (time in s of status time from t0_utime):
        link poses, contact colours and obstacles per frame; the full paths and the final text."""
        animation = Animation(default_framerate=1)  # frame numbers are seconds
        # Each obstacle's geometries over the run, each drawn once (obstacles/<id>/<k>), shown
        # while it is the obstacle's; the live drawing's (a frame drawn before) is replaced.
        self.send(Delete(scene_path("obstacles")))
        self._obstacles = {}
        keys: dict[int, list] = {}
        for frame in frames:
            for o in frame.obstacles:
                solid = o.shape()
                known = keys.setdefault(o.id, [])
                if geometry_key(solid) not in known:
                    self._send_parts(solid, "obstacles", o.id, len(known))
                    known.append(geometry_key(solid))
        obstacle_ids = sorted(keys)
        for frame in frames:
            t = (frame.utime - t0_utime) / 1e6
            with animation.at_frame(_Root(), t) as at:
                for link, X in self.arm.link_poses(frame.q).items():
                    at["arm"][link].set_transform(X)
                for link in self.arm.links:
                    touching = bool(frame.contact_links >> link.body & 1)
                    at["arm"][link.name]["ok"].set_property("visible", "boolean", not touching)
                    at["arm"][link.name]["touch"].set_property("visible", "boolean", touching)
                present = {o.id: o.shape() for o in frame.obstacles}
                for i in obstacle_ids:
                    node = at["obstacles"][str(i)]
                    shown = None
                    if i in present:
                        node.set_transform(obstacle_pose(present[i]))
                        shown = keys[i].index(geometry_key(present[i]))
                    node.set_property("visible", "boolean", i in present)
                    if len(keys[i]) > 1:
                        for k in range(len(keys[i])):
                            node[str(k)].set_property("visible", "boolean", k == shown)
            if frame.desired_position is not None:
                self._desired.append(frame.desired_position)
            if frame.measured_position is not None:
                self._measured.append(frame.measured_position)
        self.draw_paths()
        if frames:
            self.draw_text(status_line(frames[-1]))
            self.send(SetProperty("userData", {"utime": int(frames[-1].utime)}, scene_path("arm")))
        self.send(SetAnimation(animation, play=True, repetitions=1))


class _Root:
    """The path root for meshcat's Animation.at_frame (it needs only `.path`)."""

    path = Path(_ROOT)
