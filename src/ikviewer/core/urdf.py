"""URDF reader: links, joints (revolute, continuous, prismatic, fixed, floating), limits and
visuals of a robot.

The root link gets a free joint (a floating base: qpos = position, quaternion w x y z, then
the movable joints in file order) unless it is a link named ``world``. A joint's ``origin
xyz rpy`` places the child link in the parent's frame (``rpy``: roll about x first, then
pitch about y, then yaw about z, all fixed axes); its ``axis`` (default x) is in the
child's frame. Mesh file names may be relative to the URDF's folder or ``package://``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .robot import Robot, RobotBody, RobotGeom, RobotJoint, RobotTree, build_robot
from .robot_xml import error, floats, parse_xml
from .rotations import euler_matrix

_KINDS = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


def _vec(el: ET.Element | None, key: str, n: int, default: str) -> np.ndarray:
    if el is None:
        return floats(default, n, ValueError)
    return floats(el.get(key, default), n, lambda msg: error(el, f"{key}: {msg}"))


def _origin(el: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    o = el.find("origin")
    return _vec(o, "xyz", 3, "0 0 0"), euler_matrix("xyz", _vec(o, "rpy", 3, "0 0 0"))


def _mesh_path(base: Path, name: str) -> str:
    rest = name
    if name.startswith("package://"):
        rest = name[len("package://") :].split("/", 1)[-1]
    elif name.startswith("file://"):
        rest = name[len("file://") :]
    candidates = [base / rest, base / Path(rest).name, base / "meshes" / Path(rest).name]
    for c in candidates:
        if c.is_file():
            return str(c)
    return str(candidates[0])


class _Urdf:
    def __init__(self, path: Path, root: ET.Element):
        if root.tag != "robot":
            raise error(root, f"expected a <robot> root element, found <{root.tag}>")
        self.path, self.root = path, root
        self.colors = {
            m.get("name"): _vec(m.find("color"), "rgba", 4, "0.7 0.7 0.7 1")
            for m in root.findall("material")
            if m.find("color") is not None
        }

    def links(self) -> dict[str, ET.Element]:
        out: dict[str, ET.Element] = {}
        for link in self.root.findall("link"):
            name = link.get("name")
            if not name:
                raise error(link, "a <link> needs a name")
            if name in out:
                raise error(link, f"link {name!r} is defined twice")
            out[name] = link
        if not out:
            raise error(self.root, "the robot has no <link>")
        return out

    def joint_links(self, j: ET.Element, links) -> tuple[str, str]:
        ends = []
        for tag in ("parent", "child"):
            e = j.find(tag)
            if e is None or e.get("link") not in links:
                got = None if e is None else e.get("link")
                raise error(j, f"<{tag} link> must name a link, got {got!r}")
            ends.append(e.get("link"))
        return ends[0], ends[1]

    def read(self) -> RobotTree:
        links = self.links()
        joints = self.root.findall("joint")
        by_parent: dict[str, list[ET.Element]] = {}
        parent_of: dict[str, str] = {}
        for j in joints:
            parent, child = self.joint_links(j, links)
            if child in parent_of:
                raise error(j, f"link {child!r} is the child of two joints")
            parent_of[child] = parent
            by_parent.setdefault(parent, []).append(j)
        roots = [n for n in links if n not in parent_of]
        if len(roots) != 1:
            raise error(self.root, f"expected one root link, found {len(roots)}: {roots}")
        bodies: list[RobotBody] = []
        root = RobotBody(roots[0], -1, np.zeros(3), np.eye(3), free=roots[0] != "world")
        root.free_name = "floating_base"
        self.visuals(links[roots[0]], root)
        bodies.append(root)
        queue = [(roots[0], 0)]
        while queue:
            link, index = queue.pop(0)
            for j in by_parent.get(link, []):
                child = j.find("child").get("link")
                body = self.body(j, child, index, bodies)
                self.visuals(links[child], body)
                bodies.append(body)
                queue.append((child, len(bodies) - 1))
        if len(bodies) != len(links):
            raise error(self.root, "the joints do not join every link into one tree")
        order = tuple(j.get("name") for j in joints if j.get("type") in _KINDS)
        name = self.root.get("name", self.path.stem)
        return RobotTree(name, bodies, str(self.path), "urdf", order)

    def body(self, j: ET.Element, child: str, parent: int, bodies) -> RobotBody:
        kind = j.get("type")
        name = j.get("name")
        if not name:
            raise error(j, "a <joint> needs a name")
        pos, rot = _origin(j)
        body = RobotBody(child, parent, pos, rot)
        if kind == "floating":
            if parent != 0 or bodies[0].geoms or bodies[0].name != "world":
                raise error(j, "a floating joint is supported only from a bare 'world' link")
            body.free, body.free_name = True, name
            bodies[0].free = False
            return body
        if kind == "fixed":
            return body
        if kind not in _KINDS:
            raise error(j, f"joint type {kind!r} is not supported")
        axis = _vec(j.find("axis"), "xyz", 3, "1 0 0")
        n = np.linalg.norm(axis)
        if not n > 1e-14:
            raise error(j, "the axis must not be zero")
        lim = np.array([-np.inf, np.inf])
        limit = j.find("limit")
        if kind != "continuous":
            if limit is None:
                raise error(j, f"a {kind} joint needs a <limit lower upper>")
            lim = np.array([_vec(limit, "lower", 1, "0")[0], _vec(limit, "upper", 1, "0")[0]])
            if not lim[0] <= lim[1]:
                raise error(limit, f"lower {lim[0]} above upper {lim[1]}")
        body.joints.append(RobotJoint(name, _KINDS[kind], axis / n, np.zeros(3), lim))
        return body

    def visuals(self, link: ET.Element, body: RobotBody) -> None:
        for v in link.findall("visual"):
            geom = v.find("geometry")
            if geom is None or len(geom) == 0:
                raise error(v, "a <visual> needs a <geometry>")
            shape = geom[0]
            pos, rot = _origin(v)
            rgba = self.color(v)
            if shape.tag == "mesh":
                file = shape.get("filename")
                if not file:
                    raise error(shape, "a <mesh> needs a filename")
                body.geoms.append(
                    RobotGeom(
                        "mesh",
                        pos,
                        rot,
                        mesh=_mesh_path(self.path.parent, file),
                        scale=_vec(shape, "scale", 3, "1 1 1"),
                        rgba=rgba,
                    )
                )
            elif shape.tag == "box":
                size = _vec(shape, "size", 3, "0 0 0") / 2
                body.geoms.append(RobotGeom("box", pos, rot, size=size, rgba=rgba))
            elif shape.tag in ("cylinder", "sphere"):
                r = _vec(shape, "radius", 1, "0")[0]
                half = _vec(shape, "length", 1, "0")[0] / 2
                body.geoms.append(
                    RobotGeom(shape.tag, pos, rot, size=np.array([r, half, 0.0]), rgba=rgba)
                )
            else:
                raise error(shape, f"geometry <{shape.tag}> is not supported")

    def color(self, visual: ET.Element) -> np.ndarray:
        m = visual.find("material")
        if m is None:
            return np.array([0.7, 0.7, 0.7, 1.0])
        if m.find("color") is not None:
            return _vec(m.find("color"), "rgba", 4, "0.7 0.7 0.7 1")
        return self.colors.get(m.get("name"), np.array([0.7, 0.7, 0.7, 1.0]))


def read_urdf(path: str | Path) -> RobotTree:
    """The kinematic tree of a URDF file; :class:`RobotError` naming file and element."""
    p = Path(path)
    return _Urdf(p, parse_xml(p)).read()


def load_urdf(path: str | Path) -> Robot:
    """A URDF robot as a :class:`Robot` (a free root, then the joints in file order)."""
    return build_robot(read_urdf(path))
