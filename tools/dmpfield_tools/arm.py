# SPDX-License-Identifier: BSD-3-Clause
"""The arm as the tools see it: the serial chain of a URDF (joint origins, axes and limits) and
the collision shapes of its links, the same ones iiwa-sim collides with (arm_model.cpp reads
them); forward kinematics with numpy. tools/view draws it, tools/plot takes the joint limits
from it.

Frames: the world is the chain's base link (iiwa_link_0). A link joined to its parent by a
fixed joint belongs to the body of the nearest moving joint above it, as in the simulator, so that
IIWA_STATUS.contact_links (bit b = body b, 0 the base, j + 1 the links joint j moves) names it.
"""

import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class UrdfError(Exception):
    """A URDF the viewer cannot use; the message names the file and the element."""


def rpy_matrix(rpy: Sequence[float] | np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (rad): R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues)."""
    x, y, z = axis
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def pose(rotation: np.ndarray, translation: Sequence[float] | np.ndarray) -> np.ndarray:
    """4x4 homogeneous transform."""
    X = np.eye(4)
    X[:3, :3] = rotation
    X[:3, 3] = translation
    return X


@dataclass
class Shape:
    """A collision shape in its link's frame; cylinders along the shape's z (URDF)."""

    kind: str  # "cylinder", "sphere" or "box"
    X_LS: np.ndarray  # 4x4
    radius: float = 0.0  # m
    length: float = 0.0  # m
    size: tuple = (0.0, 0.0, 0.0)  # m, box


@dataclass
class Link:
    name: str
    body: int  # 0 the base, j + 1 the links moved by joint j
    shapes: list = field(default_factory=list)


@dataclass
class Joint:
    """The joint into `child`, from `parent` (names of links)."""

    parent: str
    child: str
    X_PJ: np.ndarray  # 4x4, joint frame in the parent link's frame
    axis: np.ndarray | None  # unit vector in the joint frame; None for fixed joints
    lower: float = -np.inf  # rad, position limit (URDF <limit lower>; none for continuous)
    upper: float = np.inf  # rad
    velocity: float = np.inf  # rad/s, speed limit (URDF <limit velocity>)


@dataclass
class Arm:
    """The chain base_link -> tip_link of a URDF."""

    source: Path
    links: list  # Link, base first, in chain order
    joints: list  # Joint into links[1:], one per link after the base
    num_joints: int  # moving joints

    def moving_joints(self) -> list:
        """The joints with an axis, base to tip (num_joints of them)."""
        return [joint for joint in self.joints if joint.axis is not None]

    def velocity_limits(self) -> np.ndarray:
        """(num_joints,) rad/s, the URDF's speed limit of each moving joint."""
        return np.array([joint.velocity for joint in self.moving_joints()])

    def link_poses(self, q: Sequence[float] | np.ndarray) -> dict:
        """Link name -> 4x4 pose in the world (base) frame at joint positions q (rad)."""
        if len(q) != self.num_joints:
            raise ValueError(f"{len(q)} joint positions for an arm of {self.num_joints} joints")
        poses = {self.links[0].name: np.eye(4)}
        X = np.eye(4)
        j = 0
        for link, joint in zip(self.links[1:], self.joints, strict=False):
            X = X @ joint.X_PJ
            if joint.axis is not None:
                X = X @ pose(axis_rotation(joint.axis, q[j]), np.zeros(3))
                j += 1
            poses[link.name] = X
        return poses


def _floats(
    element: ElementTree.Element | None, key: str, count: int, default: str, where: str
) -> np.ndarray:
    text = element.get(key, default) if element is not None else default
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError as error:
        raise UrdfError(f"{where}: {key}='{text}' is not {count} numbers") from error
    if values.size != count or not np.all(np.isfinite(values)):
        raise UrdfError(f"{where}: {key}='{text}' is not {count} finite numbers")
    return values


def _origin(element: ElementTree.Element | None, where: str) -> np.ndarray:
    origin = element.find("origin")
    return pose(
        rpy_matrix(_floats(origin, "rpy", 3, "0 0 0", where)),
        _floats(origin, "xyz", 3, "0 0 0", where),
    )


def _shapes(link_element: ElementTree.Element, source: Path) -> list:
    shapes = []
    for index, collision in enumerate(link_element.findall("collision")):
        where = f"{source}: link {link_element.get('name')} collision {index}"
        geometry = collision.find("geometry")
        if geometry is None or len(geometry) == 0:
            raise UrdfError(f"{where}: no geometry")
        g = geometry[0]
        X_LS = _origin(collision, where)
        try:
            if g.tag == "cylinder":
                shapes.append(
                    Shape("cylinder", X_LS, float(g.get("radius")), float(g.get("length")))
                )
            elif g.tag == "sphere":
                shapes.append(Shape("sphere", X_LS, float(g.get("radius"))))
            elif g.tag == "box":
                size = tuple(_floats(g, "size", 3, "", where))
                shapes.append(Shape("box", X_LS, size=size))
            else:
                raise UrdfError(f"{where}: geometry {g.tag} (expected cylinder, sphere or box)")
        except (TypeError, ValueError) as error:
            raise UrdfError(f"{where}: bad {g.tag} attributes {dict(g.attrib)}") from error
    return shapes


def _limits(
    element: ElementTree.Element | None, kind: str, where: str
) -> tuple[float, float, float]:
    """(lower, upper, velocity) of a moving joint's <limit>: a revolute joint needs one with a
    positive velocity; a continuous joint has no position limits."""
    limit = element.find("limit")
    if limit is None:
        if kind == "revolute":
            raise UrdfError(f"{where}: revolute joint without <limit>")
        return -np.inf, np.inf, np.inf
    try:
        velocity = float(limit.get("velocity"))
        lower = float(limit.get("lower", "0")) if kind == "revolute" else -np.inf
        upper = float(limit.get("upper", "0")) if kind == "revolute" else np.inf
    except (TypeError, ValueError) as error:
        raise UrdfError(f"{where}: bad <limit> attributes {dict(limit.attrib)}") from error
    if not velocity > 0 or not lower <= upper:
        raise UrdfError(
            f"{where}: <limit> {dict(limit.attrib)}: expected velocity > 0, lower <= upper"
        )
    return lower, upper, velocity


def load_arm(source: Path, base_link: str = "iiwa_link_0", tip_link: str = "iiwa_link_ee") -> Arm:
    """Reads the chain base_link -> tip_link of the URDF `source`; UrdfError when it is not one."""
    try:
        root = ElementTree.parse(source).getroot()
    except (OSError, ElementTree.ParseError) as error:
        raise UrdfError(f"{source}: cannot read it as a URDF: {error}") from error
    link_elements = {link.get("name"): link for link in root.findall("link")}
    into = {}  # child link -> joint element
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            raise UrdfError(f"{source}: joint {joint.get('name')} lacks a parent or a child")
        into[child.get("link")] = joint
    for name in (base_link, tip_link):
        if name not in link_elements:
            raise UrdfError(f"{source}: no link named {name}")
    chain = [tip_link]
    while chain[-1] != base_link:
        if chain[-1] not in into:
            raise UrdfError(f"{source}: {tip_link} is not below {base_link}")
        chain.append(into[chain[-1]].find("parent").get("link"))
    chain.reverse()
    links = [Link(base_link, 0, _shapes(link_elements[base_link], source))]
    joints = []
    body = 0
    for parent, child in zip(chain, chain[1:], strict=False):
        element = into[child]
        where = f"{source}: joint {element.get('name')}"
        kind = element.get("type")
        if kind in ("revolute", "continuous"):
            axis = _floats(element.find("axis"), "xyz", 3, "1 0 0", where)
            norm = np.linalg.norm(axis)
            if norm == 0:
                raise UrdfError(f"{where}: axis is zero")
            axis = axis / norm
            body += 1
        elif kind == "fixed":
            axis = None
        else:
            raise UrdfError(f"{where}: type {kind} (expected revolute, continuous or fixed)")
        joint = Joint(parent, child, _origin(element, where), axis)
        if axis is not None:
            joint.lower, joint.upper, joint.velocity = _limits(element, kind, where)
        joints.append(joint)
        links.append(Link(child, body, _shapes(link_elements[child], source)))
    return Arm(source=source, links=links, joints=joints, num_joints=body)
