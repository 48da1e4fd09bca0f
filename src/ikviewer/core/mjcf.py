"""MJCF (MuJoCo XML) reader: the kinematic tree, joint ranges and geoms of a robot.

Read: ``<compiler angle="radian|degree" eulerseq autolimits meshdir assetdir>``,
``<default>`` classes (nested, inheriting) with ``class``/``childclass``, ``<include>``,
``<body pos quat|axisangle|euler|xyaxes|zaxis>``, ``<frame>``, ``<joint>`` (hinge, slide,
free) and ``<freejoint>``, ``<geom>`` (mesh, capsule, cylinder, sphere, box, with
``fromto``), ``<mesh file scale>``. Ball joints are refused (their qpos is a quaternion).
Angles are converted to radians here; MuJoCo's default is degrees.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .robot import Robot, RobotBody, RobotGeom, RobotJoint, RobotTree, build_robot
from .robot_xml import error, floats, parse_xml
from .rotations import axis_angle_matrix, quat_matrix, vector_turn

_DEFAULT_SIZES = {"sphere": 1, "capsule": 2, "cylinder": 2, "box": 3}


class _Mjcf:
    def __init__(self, path: Path):
        self.path = path
        self.degree = True
        self.eulerseq = "xyz"
        self.autolimits = True
        self.meshdir = path.parent
        self.defaults: dict[str, dict[str, dict[str, str]]] = {}
        self.meshes: dict[str, tuple[str, np.ndarray]] = {}
        self.bodies: list[RobotBody] = []

    def error(self, el: ET.Element, msg: str) -> Exception:
        return error(el, msg)

    # ----- compiler, defaults, assets --------------------------------------------------
    def read(self, root: ET.Element) -> RobotTree:
        if root.tag != "mujoco":
            raise self.error(root, f"expected a <mujoco> root element, found <{root.tag}>")
        for c in root.iter("compiler"):
            self.compiler(c)
        for d in root.findall("default"):
            self.default(d, {})
        for asset in root.findall("asset"):
            for m in asset.findall("mesh"):
                self.mesh(m)
        worlds = root.findall("worldbody")
        if not worlds:
            raise self.error(root, "no <worldbody> element")
        for w in worlds:
            self.children(w, -1, np.zeros(3), np.eye(3), "main")
        return RobotTree(root.get("model", self.path.stem), self.bodies, str(self.path), "mjcf")

    def compiler(self, c: ET.Element) -> None:
        angle = c.get("angle")
        if angle is not None:
            if angle not in ("radian", "degree"):
                raise self.error(c, f'angle must be "radian" or "degree", got {angle!r}')
            self.degree = angle == "degree"
        seq = c.get("eulerseq")
        if seq is not None:
            if len(seq) != 3 or any(ch not in "xyzXYZ" for ch in seq):
                raise self.error(c, f"eulerseq must be 3 of x y z X Y Z, got {seq!r}")
            self.eulerseq = seq
        if c.get("autolimits") is not None:
            self.autolimits = c.get("autolimits") == "true"
        base = self.path.parent
        d = c.get("meshdir") or c.get("assetdir")
        if d is not None:
            self.meshdir = base / d

    def default(self, el: ET.Element, inherited: dict[str, dict[str, str]]) -> None:
        name = el.get("class", "main")
        mine = {tag: dict(attrs) for tag, attrs in inherited.items()}
        for child in el:
            if child.tag != "default":
                mine.setdefault(child.tag, {}).update(child.attrib)
        self.defaults[name] = mine
        for child in el.findall("default"):
            if "class" not in child.attrib:
                raise self.error(child, "a nested <default> needs a class attribute")
            self.default(child, mine)

    def attrs(self, el: ET.Element, cls: str) -> dict[str, str]:
        """``el``'s attributes over those of its default class."""
        name = el.get("class", cls)
        if name not in self.defaults and name != "main":
            raise self.error(el, f"unknown default class {name!r}")
        tag = "joint" if el.tag == "freejoint" else el.tag
        out = dict(self.defaults.get(name, {}).get(tag, {}))
        out.update(el.attrib)
        return out

    def mesh(self, m: ET.Element) -> None:
        a = self.attrs(m, "main")
        file = a.get("file")
        if file is None:
            raise self.error(m, "a <mesh> without a file attribute is not supported")
        name = a.get("name", Path(file).stem)
        self.meshes[name] = (str(self.meshdir / file), self.vec(m, a, "scale", 3, "1 1 1"))

    # ----- numbers and frames --------------------------------------------------------
    def vec(self, el, a, key, n, default=None) -> np.ndarray:
        text = a.get(key, default)
        if text is None:
            raise self.error(el, f"missing {key}")
        return floats(text, n, lambda msg: self.error(el, f"{key}: {msg}"))

    def angle(self, v):
        return np.deg2rad(v) if self.degree else v

    def orientation(self, el, a) -> np.ndarray:
        given = [k for k in ("quat", "axisangle", "euler", "xyaxes", "zaxis") if k in a]
        if len(given) > 1:
            raise self.error(el, f"more than one orientation given: {', '.join(given)}")
        if not given:
            return np.eye(3)
        k = given[0]
        if k == "quat":
            q = self.vec(el, a, k, 4)
            if not np.linalg.norm(q) > 0:
                raise self.error(el, "quat must not be zero")
            return quat_matrix(q)
        if k == "axisangle":
            v = self.vec(el, a, k, 4)
            return axis_angle_matrix(self.unit(el, v[:3], k), self.angle(v[3]))
        if k == "euler":
            return self.euler(self.angle(self.vec(el, a, k, 3)))
        if k == "zaxis":
            return _z_onto(self.unit(el, self.vec(el, a, k, 3), k))
        v = self.vec(el, a, k, 6)
        x = self.unit(el, v[:3], k)
        y = v[3:] - x * np.dot(x, v[3:])
        y = self.unit(el, y, k)
        return np.column_stack([x, y, np.cross(x, y)])

    def unit(self, el, v, key) -> np.ndarray:
        n = np.linalg.norm(v)
        if not n > 1e-14:
            raise self.error(el, f"{key}: the axis must not be zero")
        return v / n

    def euler(self, angles) -> np.ndarray:
        """MuJoCo's eulerseq: lower case turns about the moving axes, upper case fixed."""
        r = np.eye(3)
        for ch, ang in zip(self.eulerseq, angles, strict=True):
            step = axis_angle_matrix(np.eye(3)["xyz".index(ch.lower())], ang)
            r = r @ step if ch.islower() else step @ r
        return r

    # ----- the tree ------------------------------------------------------------------
    def children(self, el, parent, pos, rot, cls) -> None:
        """Bodies under ``el`` (a body, the worldbody or a frame at pos/rot in it)."""
        for child in el:
            if child.tag == "body":
                self.body(child, parent, pos, rot, cls)
            elif child.tag == "frame":
                a = self.attrs(child, cls)
                fp = pos + rot @ self.vec(child, a, "pos", 3, "0 0 0")
                fr = rot @ self.orientation(child, a)
                self.children(child, parent, fp, fr, child.get("childclass", cls))

    def body(self, el, parent, fpos, frot, cls) -> None:
        name = el.get("name") or f"body{len(self.bodies)}"
        a = self.attrs(el, cls)
        cls = el.get("childclass", cls)
        pos = fpos + frot @ self.vec(el, a, "pos", 3, "0 0 0")
        body = RobotBody(name, parent, pos, frot @ self.orientation(el, a))
        index = len(self.bodies)
        self.bodies.append(body)
        for child in el:
            if child.tag in ("joint", "freejoint"):
                self.joint(child, body, cls)
            elif child.tag == "geom":
                geom = self.geom(child, cls)
                if geom is not None:
                    body.geoms.append(geom)
        self.children(el, index, np.zeros(3), np.eye(3), cls)

    def joint(self, el, body: RobotBody, cls) -> None:
        a = self.attrs(el, cls)
        kind = "free" if el.tag == "freejoint" else a.get("type", "hinge")
        name = a.get("name") or f"{body.name}_joint{len(body.joints)}"
        if kind == "free":
            if body.joints or body.free:
                raise self.error(el, "a free joint must be its body's only joint")
            body.free, body.free_name = True, name
            return
        if kind not in ("hinge", "slide"):
            raise self.error(el, f"joint type {kind!r} is not supported (hinge, slide, free)")
        if body.free:
            raise self.error(el, "a free joint must be its body's only joint")
        axis = self.unit(el, self.vec(el, a, "axis", 3, "0 0 1"), "axis")
        limited = a.get("limited", "auto")
        has_range = "range" in a
        on = limited == "true" or (limited == "auto" and self.autolimits and has_range)
        lim = np.array([-np.inf, np.inf])
        if on:
            lim = self.vec(el, a, "range", 2, "0 0")
            if kind == "hinge":
                lim = self.angle(lim)
            if not lim[0] <= lim[1]:
                raise self.error(el, f"range lower {lim[0]} above upper {lim[1]}")
        anchor = self.vec(el, a, "pos", 3, "0 0 0")
        body.joints.append(RobotJoint(name, kind, axis, anchor, lim))

    def geom(self, el, cls) -> RobotGeom | None:
        a = self.attrs(el, cls)
        kind = a.get("type", "sphere")
        rgba = self.vec(el, a, "rgba", 4, "0.5 0.5 0.5 1")
        if kind == "mesh":
            ref = a.get("mesh")
            if ref not in self.meshes:
                raise self.error(el, f"mesh {ref!r} is not declared in <asset>")
            file, scale = self.meshes[ref]
            pos = self.vec(el, a, "pos", 3, "0 0 0")
            return RobotGeom(
                "mesh", pos, self.orientation(el, a), mesh=file, scale=scale, rgba=rgba
            )
        if kind not in _DEFAULT_SIZES:
            return None  # planes, height fields...: nothing of the robot's own to draw
        size = np.zeros(3)
        raw = a.get("size", "0.005 0.005 0.005")
        vals = floats(raw, None, lambda msg: self.error(el, f"size: {msg}"))
        size[: min(3, vals.size)] = vals[:3]
        if "fromto" in a and kind in ("capsule", "cylinder", "box"):
            ft = self.vec(el, a, "fromto", 6)
            axis = ft[3:] - ft[:3]
            half = np.linalg.norm(axis) / 2
            rot = _z_onto(axis)
            size[1 if kind != "box" else 2] = half
            return RobotGeom(kind, (ft[:3] + ft[3:]) / 2, rot, size=size, rgba=rgba)
        pos = self.vec(el, a, "pos", 3, "0 0 0")
        return RobotGeom(kind, pos, self.orientation(el, a), size=size, rgba=rgba)


def _z_onto(v: np.ndarray) -> np.ndarray:
    """A rotation taking +z onto the direction of ``v`` (identity for a zero vector)."""
    n = np.linalg.norm(v)
    return np.eye(3) if n == 0 else vector_turn([0.0, 0.0, 1.0], v / n)


def read_mjcf(path: str | Path) -> RobotTree:
    """The kinematic tree of an MJCF file; :class:`RobotError` naming file and element."""
    p = Path(path)
    return _Mjcf(p).read(parse_xml(p, include=True))


def load_mjcf(path: str | Path) -> Robot:
    """An MJCF robot as a :class:`Robot` (its skeleton, qpos layout and bodies)."""
    return build_robot(read_mjcf(path))
