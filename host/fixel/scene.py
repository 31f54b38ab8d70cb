"""Scene files: JSON (schema in host/SCENE.md) read into plain, validated dataclasses.

Validation is strict and complete before anything is sent: an unknown key, a wrong type or a
bad value is an InputError naming the file and the JSON path, e.g.
    scene.json: objects[1].rotate: expected 3 numbers, got 2
"""
from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from fixel import jsonfile
from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel.errors import InputError

SCHEMA_VERSION = 1
# Largest display width or height: FXL_MAX_DIM of firmware/include/fixel/fixel_config.h, as the
# simulator and the boards are built (test_scene.py checks the two agree).
MAX_DIM = 2048

SHADE = {"flat": 0, "gouraud": 1, "lit": 2}
CULL = {"none": 0, "back": 1, "front": 2}
PERSP = {"exact": 0, "subdiv": 1, "affine": 2}
FILTER = {"nearest": 0, "bilinear": 1}
WRAP = {"repeat": 0, "clamp": 1}

Vec3 = Tuple[float, float, float]
#: (eye, target, up) of the camera a scene without "camera" gets
DEFAULT_CAMERA: Tuple[Vec3, Vec3, Vec3] = ((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))


@dataclass
class State:
    """Per-object render state; maps onto render.h fxl_state_t and the SET_OBJECT fields."""

    shade: int = SHADE["gouraud"]
    cull: int = CULL["back"]
    persp: int = PERSP["exact"]
    depth_test: bool = True
    depth_write: bool = True


@dataclass
class Texture:
    name: str
    path: Path
    width: int
    height: int
    rgb: np.ndarray  # (h, w, 3) uint8
    filter: int = 0
    wrap: int = 0


@dataclass
class MeshEntry:
    name: str
    parts: List[fmesh.QuantizedMesh]
    source: str  # file path or "inline"


@dataclass
class Object:
    name: str
    mesh: str
    model: np.ndarray  # 4x4 float, applied to the mesh as quantized (fit included)
    color: int = 0xFFFFFF
    specular: int = 0
    shininess: int = 16
    texture: Optional[str] = None
    visible: bool = True
    state: State = field(default_factory=State)


@dataclass
class Projection:
    kind: str  # "perspective", "orthographic" or "matrix"
    fovy: float = 60.0
    aspect: Optional[float] = None  # None: the display's width / height
    near: float = 0.1
    far: float = 100.0
    left: float = -1.0
    right: float = 1.0
    bottom: float = -1.0
    top: float = 1.0
    m: Optional[np.ndarray] = None

    def matrix(self, width: int, height: int) -> np.ndarray:
        if self.kind == "matrix":
            assert self.m is not None
            return self.m
        if self.kind == "orthographic":
            return mx.ortho(self.left, self.right, self.bottom, self.top, self.near, self.far)
        aspect = self.aspect if self.aspect is not None else width / float(height)
        return mx.perspective(self.fovy, aspect, self.near, self.far)


@dataclass
class Light:
    direction: Tuple[float, float, float]  # unit, world space, towards the light
    color: int = 0xFFFFFF


@dataclass
class Scene:
    path: Optional[Path]
    meshes: Dict[str, MeshEntry]
    objects: List[Object]
    view: np.ndarray
    projection: Projection
    lights: List[Light]
    textures: Dict[str, Texture]
    clear: int = 0x000000
    ambient: int = 0x202020
    width: Optional[int] = None  # the panel the scene was made for, if stated
    height: Optional[int] = None
    #: (eye, target, up) when `view` came from a look-at camera, to name them in messages
    look_at: Optional[Tuple[Vec3, Vec3, Vec3]] = None

    def proj_matrix(self, width: int, height: int) -> np.ndarray:
        return self.projection.matrix(width, height)

    def device_meshes(self) -> List[Tuple[str, int, fmesh.QuantizedMesh]]:
        """(mesh name, part index, part) in upload order; device mesh id = position in this list."""
        return [(n, i, p) for n, e in self.meshes.items() for i, p in enumerate(e.parts)]

    def device_objects(self) -> List[Tuple[Object, int]]:
        """(object, device mesh id) per device object: a split mesh gives one per part."""
        ids: Dict[Tuple[str, int], int] = {}
        for k, (n, i, _) in enumerate(self.device_meshes()):
            ids[(n, i)] = k
        out = []
        for o in self.objects:
            for i in range(len(self.meshes[o.mesh].parts)):
                out.append((o, ids[(o.mesh, i)]))
        return out

    def device_textures(self) -> List[Tuple[Texture, int]]:
        """(texture, device id) of each texture an object uses, in the order of `textures`.
        Textures share the device's id space with meshes: their ids follow the mesh ids."""
        used = {o.texture for o in self.objects if o.texture is not None}
        first = len(self.device_meshes())
        names = [n for n in self.textures if n in used]
        return [(self.textures[n], first + i) for i, n in enumerate(names)]

    def texture_ids(self) -> Dict[str, int]:
        return {t.name: tid for t, tid in self.device_textures()}

    def summary(self) -> str:
        verts = sum(p.vertex_count for e in self.meshes.values() for p in e.parts)
        tris = sum(p.triangle_count for e in self.meshes.values() for p in e.parts)
        tex = len(self.device_textures())
        return (f"{len(self.meshes)} meshes ({verts} vertices, {tris} triangles), "
                f"{len(self.objects)} objects, {len(self.lights)} lights"
                + (f", {tex} textures" if tex else ""))


# ---------------------------------------------------------------------------------------------
# A small strict reader: every access knows its JSON path.

class _Node:
    def __init__(self, value: Any, path: str, file: str) -> None:
        self.v = value
        self.path = path
        self.file = file

    def err(self, msg: str) -> InputError:
        where = self.path or "(top level)"
        return InputError(f"{self.file}: {where}: {msg}")

    def child(self, key: Union[str, int]) -> "_Node":
        if isinstance(key, int):
            p = f"{self.path}[{key}]"
            return _Node(self.v[key], p, self.file)
        p = f"{self.path}.{key}" if self.path else key
        return _Node(self.v[key], p, self.file)

    def obj(self, allowed: Sequence[str]) -> Dict[str, "_Node"]:
        if not isinstance(self.v, dict):
            raise self.err(f"expected an object, got {_tname(self.v)}")
        self.once()
        unknown = [k for k in self.v if k not in allowed]
        if unknown:
            raise self.err(f"unknown key {unknown[0]!r} (allowed: {', '.join(allowed)})")
        return {k: self.child(k) for k in self.v}

    def once(self) -> None:
        """Refuse a key the file gives twice in one object (see fixel.jsonfile)."""
        key = jsonfile.repeated(self.v)
        if key is not None:
            raise self.err(jsonfile.twice_message(key))

    def items(self) -> List["_Node"]:
        if not isinstance(self.v, list):
            raise self.err(f"expected a list, got {_tname(self.v)}")
        return [self.child(i) for i in range(len(self.v))]

    def num(self, lo: Optional[float] = None, hi: Optional[float] = None,
            lo_open: bool = False) -> float:
        if isinstance(self.v, bool) or not isinstance(self.v, (int, float)):
            raise self.err(f"expected a number, got {_tname(self.v)}")
        try:
            x = float(self.v)
        except OverflowError:  # an integer literal beyond the double range
            x = math.inf
        if not math.isfinite(x):
            raise self.err("expected a finite number")
        if lo is not None and (x < lo or (lo_open and x == lo)):
            raise self.err(f"must be {'>' if lo_open else '>='} {lo:g}, got {x:g}")
        if hi is not None and x > hi:
            raise self.err(f"must be <= {hi:g}, got {x:g}")
        return x

    def integer(self, lo: int, hi: int) -> int:
        x = self.num(lo, hi)
        if x != int(x):
            raise self.err(f"expected an integer, got {x:g}")
        return int(x)

    def flag(self) -> bool:
        if not isinstance(self.v, bool):
            raise self.err(f"expected true or false, got {_tname(self.v)}")
        return self.v

    def text(self) -> str:
        if not isinstance(self.v, str):
            raise self.err(f"expected a string, got {_tname(self.v)}")
        return self.v

    def vec(self, n: int) -> List[float]:
        items = self.items()
        if len(items) != n:
            raise self.err(f"expected {n} numbers, got {len(items)}")
        return [i.num() for i in items]

    def enum(self, table: Dict[str, int]) -> int:
        s = self.text()
        if s not in table:
            raise self.err(f"expected one of {', '.join(table)}, got {s!r}")
        return table[s]

    def color(self) -> int:
        if isinstance(self.v, str):
            s = self.v
            if _HEX_COLOR.fullmatch(s):  # int(s, 16) alone took "#-00001" and "#12_345"
                return int(s[1:], 16)
            raise self.err(f"expected a colour \"#rrggbb\" or [r, g, b] (0..255), got {s!r}")
        items = self.items()
        if len(items) != 3:
            raise self.err(f"expected a colour [r, g, b] with 3 components, got {len(items)}")
        r, g, b = (i.integer(0, 255) for i in items)
        return (r << 16) | (g << 8) | b

    def matrix(self) -> np.ndarray:
        """16 numbers column-major (as OpenGL), or 4 rows of 4 ([row][col], as written on paper)."""
        items = self.items()
        if len(items) == 4 and all(isinstance(i.v, list) for i in items):
            rows = [i.vec(4) for i in items]
            return np.asarray(rows, dtype=np.float64)
        if len(items) != 16:
            raise self.err(f"expected a 4x4 matrix: 16 numbers (column-major) or 4 rows of 4, "
                           f"got {len(items)} entries")
        return mx.from_column_major([i.num() for i in items])


_HEX_COLOR = re.compile(r"#[0-9a-fA-F]{6}")


def _tname(v: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            type(None): "null", int: "a number", float: "a number"}.get(type(v), type(v).__name__)


# ---------------------------------------------------------------------------------------------

TOP_KEYS = ("version", "display", "meshes", "textures", "objects", "camera", "projection",
            "lights", "ambient", "clear", "state")


def load(path: Union[str, os.PathLike[str]]) -> Scene:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise InputError(f"{p}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise InputError(f"{p}: not UTF-8 text") from None
    try:
        data = jsonfile.loads(text, str(p))
    except json.JSONDecodeError as e:
        raise InputError(f"{p}: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
    except ValueError as e:  # an integer literal of more digits than Python converts
        raise InputError(f"{p}: invalid JSON: {e}") from None
    return parse(data, base=p.parent, file=str(p))


def parse(data: Any, base: Union[str, os.PathLike[str]] = ".", file: str = "scene") -> Scene:
    """Validate a decoded scene document. Relative file paths are relative to base."""
    root = _Node(data, "", file)
    top = root.obj(TOP_KEYS)
    basep = Path(base)
    if "version" in top and top["version"].integer(0, 1 << 30) != SCHEMA_VERSION:
        raise top["version"].err(f"this tool reads scene version {SCHEMA_VERSION}")
    width = height = None
    if "display" in top:
        d = top["display"].obj(("width", "height"))
        width = d["width"].integer(1, MAX_DIM) if "width" in d else None
        height = d["height"].integer(1, MAX_DIM) if "height" in d else None
    defaults = _state(top["state"], State()) if "state" in top else State()
    textures = {}
    if "textures" in top:
        for k, node in _named(top["textures"]):
            textures[k] = _texture(k, node, basep)
    if "meshes" not in top:
        raise root.err("a scene needs \"meshes\"")
    meshes: Dict[str, MeshEntry] = {}
    for k, node in _named(top["meshes"]):
        meshes[k] = _mesh(k, node, basep)
    if not meshes:
        raise top["meshes"].err("no meshes")
    if "objects" not in top:
        raise root.err("a scene needs \"objects\"")
    objects = [_object(i, n, meshes, textures, defaults) for i, n in enumerate(top["objects"].items())]
    view, look_at = (_camera(top["camera"]) if "camera" in top
                     else (mx.look_at(*DEFAULT_CAMERA), DEFAULT_CAMERA))
    proj = _projection(top["projection"]) if "projection" in top else Projection("perspective")
    lights = [_light(n) for n in top["lights"].items()] if "lights" in top else []
    clear = top["clear"].color() if "clear" in top else 0x000000
    ambient = top["ambient"].color() if "ambient" in top else 0x202020
    sc = Scene(path=Path(file) if file else None, meshes=meshes, objects=objects, view=view,
               projection=proj, lights=lights, textures=textures, clear=clear, ambient=ambient,
               width=width, height=height, look_at=look_at)
    _check_q16(root, sc)
    return sc


def _named(node: _Node) -> List[Tuple[str, _Node]]:
    if not isinstance(node.v, dict):
        raise node.err(f"expected an object of named entries, got {_tname(node.v)}")
    node.once()
    for k in node.v:
        if not k or not isinstance(k, str):
            raise node.err("names must be non-empty strings")
    return [(k, node.child(k)) for k in node.v]


def _state(node: _Node, base: State) -> State:
    f = node.obj(("shade", "cull", "persp", "depth_test", "depth_write"))
    return State(
        shade=f["shade"].enum(SHADE) if "shade" in f else base.shade,
        cull=f["cull"].enum(CULL) if "cull" in f else base.cull,
        persp=f["persp"].enum(PERSP) if "persp" in f else base.persp,
        depth_test=f["depth_test"].flag() if "depth_test" in f else base.depth_test,
        depth_write=f["depth_write"].flag() if "depth_write" in f else base.depth_write)


MESH_KEYS = ("file", "format", "fit", "split", "positions", "indices", "colors", "normals", "uvs")


def _mesh(name: str, node: _Node, base: Path) -> MeshEntry:
    f = node.obj(MESH_KEYS)
    allow_split = f["split"].flag() if "split" in f else False
    if "file" in f:
        for k in ("positions", "indices", "colors", "normals", "uvs"):
            if k in f:
                raise f[k].err("give either \"file\" or inline data, not both")
        rel = f["file"].text()
        fp = (base / rel) if not os.path.isabs(rel) else Path(rel)
        fmt_name = None
        if "format" in f:
            f["format"].enum({k: 0 for k in fmesh.FORMATS})
            fmt_name = f["format"].text()
        fit = f["fit"].flag() if "fit" in f else True
        try:
            m = fmesh.with_name(fmesh.load(fp, fmt_name), name)
            parts = fmesh.prepare(m, fit=fit, allow_split=allow_split)
        except InputError as e:
            raise node.err(f"mesh file {rel}: {e}") from None
        return MeshEntry(name, parts, str(fp))
    if "format" in f:
        raise f["format"].err("\"format\" goes with \"file\"")
    for k in ("positions", "indices"):
        if k not in f:
            raise node.err(f"an inline mesh needs \"positions\" and \"indices\" (or a \"file\")")
    positions = _rows(f["positions"], 3)
    n = len(positions)
    idx = _indices(f["indices"], n)
    colors = None
    if "colors" in f:
        cl = f["colors"].items()
        if len(cl) != n:
            raise f["colors"].err(f"expected one colour per vertex ({n}), got {len(cl)}")
        colors = [[(c >> 16) & 255, (c >> 8) & 255, c & 255] for c in (x.color() for x in cl)]
    normals = _rows(f["normals"], 3, n) if "normals" in f else None
    uvs = _rows(f["uvs"], 2, n) if "uvs" in f else None
    fit = f["fit"].flag() if "fit" in f else False
    try:
        m = fmesh.from_arrays(positions, idx, normals=normals, colors=colors, uvs=uvs, name=name)
        parts = fmesh.prepare(m, fit=fit, allow_split=allow_split)
    except InputError as e:
        raise node.err(str(e)) from None
    return MeshEntry(name, parts, "inline")


def _rows(node: _Node, width: int, count: Optional[int] = None) -> List[List[float]]:
    items = node.items()
    if count is not None and len(items) != count:
        raise node.err(f"expected one entry per vertex ({count}), got {len(items)}")
    if not items:
        raise node.err("is empty")
    return [i.vec(width) for i in items]


def _indices(node: _Node, n: int) -> List[int]:
    items = node.items()
    flat: List[_Node] = []
    for i in items:
        if isinstance(i.v, list):
            tri = i.items()
            if len(tri) != 3:
                raise i.err(f"a triangle has 3 indices, got {len(tri)}")
            flat += tri
        else:
            flat.append(i)
    if not flat:
        raise node.err("no triangles")
    if len(flat) % 3:
        raise node.err(f"{len(flat)} indices is not a whole number of triangles")
    out = []
    for k, i in enumerate(flat):
        v = i.num()
        if v != int(v):
            raise i.err(f"expected an integer vertex index, got {v:g}")
        if not 0 <= v < n:
            raise i.err(f"vertex index {int(v)} out of range: the mesh has {n} vertices "
                        f"(triangle {k // 3})")
        out.append(int(v))
    return out


def _texture(name: str, node: _Node, base: Path) -> Texture:
    f = node.obj(("file", "filter", "wrap"))
    if "file" not in f:
        raise node.err("a texture needs \"file\" (a PNG)")
    rel = f["file"].text()
    fp = (base / rel) if not os.path.isabs(rel) else Path(rel)
    try:
        from PIL import Image

        with Image.open(fp) as im:
            if im.format != "PNG":
                raise f["file"].err(f"{rel} is {im.format}, not PNG")
            # the size from the header, before the pixels are decoded
            for dim, label in zip(im.size, ("width", "height")):
                if dim < 1 or dim > 1024 or dim & (dim - 1):
                    raise f["file"].err(f"{rel}: texture {label} {dim} must be a power of two, "
                                        f"1..1024")
            rgb = np.asarray(im.convert("RGB"), dtype=np.uint8)
    except InputError:
        raise
    except Image.DecompressionBombError as e:  # a header naming hundreds of millions of pixels
        raise f["file"].err(f"{rel}: {e}") from None
    except (OSError, SyntaxError, ValueError, EOFError) as e:  # Pillow's errors for broken files
        raise f["file"].err(f"cannot read PNG {rel}: {e}") from None
    h, w = rgb.shape[:2]
    return Texture(name, fp, w, h, rgb,
                   f["filter"].enum(FILTER) if "filter" in f else 0,
                   f["wrap"].enum(WRAP) if "wrap" in f else 0)


OBJECT_KEYS = ("name", "mesh", "matrix", "translate", "rotate", "scale", "color", "specular",
               "shininess", "texture", "visible", "state")


def _object(i: int, node: _Node, meshes: Dict[str, MeshEntry], textures: Dict[str, Texture],
            defaults: State) -> Object:
    f = node.obj(OBJECT_KEYS)
    if "mesh" not in f:
        raise node.err("an object needs \"mesh\"")
    mname = f["mesh"].text()
    if mname not in meshes:
        raise f["mesh"].err(f"no mesh named {mname!r} (meshes: {', '.join(meshes)})")
    if "matrix" in f:
        for k in ("translate", "rotate", "scale"):
            if k in f:
                raise f[k].err("give either \"matrix\" or translate/rotate/scale, not both")
        model = f["matrix"].matrix()
    else:
        t = f["translate"].vec(3) if "translate" in f else [0.0, 0.0, 0.0]
        r = _rotation(f["rotate"]) if "rotate" in f else np.eye(4)
        if "scale" in f:
            sn = f["scale"]
            s = [sn.num()] * 3 if not isinstance(sn.v, list) else sn.vec(3)
            if any(v == 0 for v in s):
                raise sn.err("scale must not be zero")
        else:
            s = [1.0, 1.0, 1.0]
        model = mx.translate(*t) @ r @ mx.scale(*s)
    field_ = f["matrix"] if "matrix" in f else f["scale"] if "scale" in f else node
    singular = _singular(model, 3, "the model matrix")
    if singular:
        raise field_.err(f"{singular}: the object would be drawn flat or not at all")
    lost = _shape_lost(model, "the model matrix")
    if lost:
        raise field_.err(f"{lost}: the object would be drawn distorted")
    tex = None
    if "texture" in f:
        tex = f["texture"].text()
        if tex not in textures:
            raise f["texture"].err(f"no texture named {tex!r}")
    return Object(
        name=f["name"].text() if "name" in f else f"object{i}", mesh=mname, model=model,
        color=f["color"].color() if "color" in f else 0xFFFFFF,
        specular=f["specular"].color() if "specular" in f else 0,
        shininess=f["shininess"].integer(1, 255) if "shininess" in f else 16,
        texture=tex, visible=f["visible"].flag() if "visible" in f else True,
        state=_state(f["state"], defaults) if "state" in f else defaults)


def _rotation(node: _Node) -> np.ndarray:
    """[rx, ry, rz] Euler degrees (x first), or {"axis": [x, y, z], "angle": degrees}."""
    if isinstance(node.v, dict):
        f = node.obj(("axis", "angle"))
        if "axis" not in f or "angle" not in f:
            raise node.err("an axis rotation needs \"axis\" and \"angle\" (degrees)")
        axis = f["axis"].vec(3)
        if not any(axis):
            raise f["axis"].err("axis must not be zero")
        try:
            return mx.rotate(f["angle"].num(), mx.unit(axis))
        except ValueError as e:
            raise f["axis"].err(str(e)) from None
    return mx.rotate_xyz(*node.vec(3))


def _camera(node: _Node) -> Tuple[np.ndarray, Optional[Tuple[Vec3, Vec3, Vec3]]]:
    """The view matrix, and (eye, target, up) if it came from them."""
    f = node.obj(("view", "eye", "target", "up"))
    if "view" in f:
        for k in ("eye", "target", "up"):
            if k in f:
                raise f[k].err("give either \"view\" or eye/target/up, not both")
        view = f["view"].matrix()
        singular = _singular(view, 3, "the view matrix")
        if singular:
            raise f["view"].err(f"{singular}: the scene would be drawn flat or not at all")
        lost = _shape_lost(view, "the view matrix")
        if lost:
            raise f["view"].err(f"{lost}: the scene would be drawn distorted")
        return view, None
    if "eye" not in f:
        raise node.err("a camera needs \"view\" (4x4) or \"eye\" (with \"target\", \"up\")")
    eye = f["eye"].vec(3)
    target = f["target"].vec(3) if "target" in f else [0.0, 0.0, 0.0]
    up = f["up"].vec(3) if "up" in f else [0.0, 1.0, 0.0]
    return _look_at_camera(node, eye, target, up)


def _look_at_camera(node: _Node, eye: List[float], target: List[float],
                    up: List[float]) -> Tuple[np.ndarray, Tuple[Vec3, Vec3, Vec3]]:
    look = ((eye[0], eye[1], eye[2]), (target[0], target[1], target[2]), (up[0], up[1], up[2]))
    try:
        view = mx.look_at(*look)
    except ValueError as e:
        raise node.err(str(e)) from None
    bad = _outside_q16(view)
    if bad:
        raise node.err(f"{_eye_text(look)}: the view matrix: {bad}")
    return view, look


def _eye_text(look: Tuple[Vec3, Vec3, Vec3]) -> str:
    return f"eye {_vec_text(look[0])}, target {_vec_text(look[1])}"


def _view_what(sc: Scene) -> str:
    """How messages name the scene's view matrix: by the camera's eye and target when it
    came from them (and still is what they give)."""
    if sc.look_at is not None and np.array_equal(mx.look_at(*sc.look_at), sc.view):
        return f"camera: {_eye_text(sc.look_at)}: the view matrix"
    return "camera: view matrix"


def _vec_text(v: Sequence[float]) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"


def _projection(node: _Node) -> Projection:
    keys = ("type", "fovy", "aspect", "near", "far", "left", "right", "bottom", "top", "matrix")
    f = node.obj(keys)
    kind = f["type"].text() if "type" in f else ("matrix" if "matrix" in f else "perspective")
    if kind == "matrix":
        if "matrix" not in f:
            raise node.err("type \"matrix\" needs \"matrix\"")
        return Projection("matrix", m=f["matrix"].matrix())
    if "matrix" in f:
        raise f["matrix"].err("\"matrix\" goes with type \"matrix\"")
    if kind == "perspective":
        for k in ("left", "right", "bottom", "top"):
            if k in f:
                raise f[k].err("belongs to an orthographic projection")
        p = Projection("perspective",
                       fovy=f["fovy"].num(0, 180, lo_open=True) if "fovy" in f else 60.0,
                       aspect=f["aspect"].num(0, None, lo_open=True) if "aspect" in f else None,
                       near=f["near"].num(0, None, lo_open=True) if "near" in f else 0.1,
                       far=f["far"].num() if "far" in f else 100.0)
        if p.fovy >= 180:
            raise f["fovy"].err("must be below 180 degrees")
        if p.far <= p.near:
            raise (f["far"] if "far" in f else node).err(f"far ({p.far:g}) must be greater than "
                                                         f"near ({p.near:g})")
        return p
    if kind == "orthographic":
        for k in ("fovy", "aspect"):
            if k in f:
                raise f[k].err("belongs to a perspective projection")
        def get(k: str, default: float) -> float:
            return f[k].num() if k in f else default
        p = Projection("orthographic", left=get("left", -1.0), right=get("right", 1.0),
                       bottom=get("bottom", -1.0), top=get("top", 1.0), near=get("near", -10.0),
                       far=get("far", 10.0))
        for a, b in (("left", "right"), ("bottom", "top"), ("near", "far")):
            if getattr(p, a) == getattr(p, b):
                raise node.err(f"{a} and {b} are equal: the view volume is empty")
        return p
    raise f["type"].err(f"expected perspective, orthographic or matrix, got {kind!r}")


def _light(node: _Node) -> Light:
    f = node.obj(("direction", "color", "type"))
    if "type" in f and f["type"].text() != "directional":
        raise f["type"].err("only \"directional\" lights are supported")
    if "direction" not in f:
        raise node.err("a light needs \"direction\" (from the surface towards the light)")
    d = mx.unit(f["direction"].vec(3))
    if not d.any():
        raise f["direction"].err("direction must not be zero")
    return Light((float(d[0]), float(d[1]), float(d[2])),
                 f["color"].color() if "color" in f else 0xFFFFFF)


def _check_q16(root: _Node, sc: Scene) -> None:
    """Every matrix must be representable in Q16.16 before the scene is accepted."""
    for i, o in enumerate(sc.objects):
        bad = _outside_q16(o.model)
        if bad:
            raise InputError(f"{root.file}: objects[{i}]: model matrix: {bad}")
    bad = _outside_q16(sc.view)
    if bad:
        raise InputError(f"{root.file}: camera: view matrix: {bad}")
    view_q = mx.to_q16(sc.view)
    for i, o in enumerate(sc.objects):
        lost = _view_model_lost(mx.to_q16(o.model), view_q) if o.visible else None
        if lost:
            raise InputError(f"{root.file}: objects[{i}] ({o.name}): {lost}: the object would be "
                             f"drawn distorted (its lighting and culling use this product)")
    # The display's aspect ratio is known here only if the scene states it; check_limits
    # checks again with the device's.
    w, h = (sc.width, sc.height) if sc.width and sc.height else (1, 1)
    problem = _projection_range(sc.projection, w, h)
    if problem:
        raise InputError(f"{root.file}: projection: {problem}")
    singular = _projection_singular(sc.projection, w, h)
    if singular:
        raise InputError(f"{root.file}: projection: {singular}")


def _outside_q16(m: np.ndarray) -> Optional[str]:
    """Which entry of m has no Q16.16 value (not finite, or |x| past about 32768), and why;
    None if every entry has one."""
    for c in range(4):
        for r in range(4):
            why = _no_q16(float(m[r, c]))
            if why:
                return f"entry [{r}][{c}] = {float(m[r, c]):g} {why}"
    return None


def _no_q16(v: float) -> Optional[str]:
    """Why v has no Q16.16 value; None if it has one."""
    if not math.isfinite(v):
        return "is not finite"
    try:
        mx.q16(v)
    except ValueError:
        return "is outside the Q16.16 range (about +-32768)"
    return None


#: the entries of a perspective or orthographic matrix that are never 0, and the fields each
#: comes from (gluPerspective, glOrtho)
_PROJECTION_ENTRIES = {
    "perspective": (((0, 0), ("fovy", "aspect")), ((1, 1), ("fovy",)),
                    ((2, 2), ("near", "far")), ((2, 3), ("near", "far"))),
    "orthographic": (((0, 0), ("left", "right")), ((1, 1), ("bottom", "top")),
                     ((2, 2), ("near", "far"))),
}


def _projection_range(p: Projection, width: int, height: int) -> Optional[str]:
    """Why the projection has no Q16.16 matrix, naming the fields (and their values) of the
    first entry that is not finite, is past the Q16.16 range, or came out 0 where it cannot
    be (the double range overflowed or underflowed: near and far of -1e308 and 1e308);
    None if it has one. far 1e308 gave "cannot quantize non-finite values", naming nothing."""
    m = p.matrix(width, height)
    if p.kind == "matrix":
        bad = _outside_q16(m)
        return f"matrix: {bad}" if bad else None
    for (r, c), names in _PROJECTION_ENTRIES[p.kind]:
        v = float(m[r, c])
        why = "comes out 0 (the numbers overflow or underflow a double)" if v == 0 else _no_q16(v)
        if why is None:
            continue
        values = ", ".join(f"{n} {_field_value(p, n, width, height)}" for n in names)
        entry = f"entry [{r}][{c}]" + (f" = {v:g}" if v else "")
        return f"{values}: the projection matrix: {entry} {why}"
    return None


def _field_value(p: Projection, name: str, width: int, height: int) -> str:
    if name == "aspect" and p.aspect is None:
        return f"{width / float(height):g} (the display's)"
    return f"{getattr(p, name):g}"


# Q16.16 rounds what is below half its step (2^-17, about 7.6e-6) to 0: a scale of 1e-30, or an
# orthographic left and right of -1e30 and 1e30, gave a matrix of zeros, and the object (or
# the whole frame) was not drawn, without a word.

def _det(a: List[List[int]]) -> int:
    """The exact determinant of a small square matrix of integers: written out for 3x3 and
    4x4 (by the 2x2 minors of the top and bottom rows), which fixel.api.Device checks on every
    set_matrix and set_camera; cofactors along row 0 otherwise."""
    if len(a) == 3:
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = a
        return a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0)
    if len(a) == 4:
        (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = a
        return ((a0 * b1 - a1 * b0) * (c2 * d3 - c3 * d2) - (a0 * b2 - a2 * b0) * (c1 * d3 - c3 * d1)
                + (a0 * b3 - a3 * b0) * (c1 * d2 - c2 * d1) + (a1 * b2 - a2 * b1) * (c0 * d3 - c3 * d0)
                - (a1 * b3 - a3 * b1) * (c0 * d2 - c2 * d0) + (a2 * b3 - a3 * b2) * (c0 * d1 - c1 * d0))
    if len(a) == 1:
        return a[0][0]
    return sum((-1) ** c * a[0][c] * _det([row[:c] + row[c + 1:] for row in a[1:]])
               for c in range(len(a)) if a[0][c])


def _rounded(m: np.ndarray, q: Optional[Sequence[int]]) -> Optional[Sequence[int]]:
    """q, m as to_q16 rounds it (column-major), when the caller has it already (fixel.api
    rounds each matrix once, with the same arithmetic); else to_q16(m), None if m has no
    Q16.16 value (_check_q16 says so)."""
    if q is not None:
        return q
    try:
        return mx.to_q16(m)
    except ValueError:
        return None


def _singular(m: np.ndarray, n: int, what: str, fields: Sequence[str] = (),
              q: Optional[Sequence[int]] = None) -> Optional[str]:
    """Why the top-left n x n part of m is singular as the device gets it (Q16.16, determinant
    0 exactly) because rounding set entries to 0, naming the first of them and the fields of its
    row (fields[r]); None if it is not singular, if it was singular as given (no entry lost:
    a flattening matrix is meant), or if m has no Q16.16 value (_check_q16 says so). q: m
    rounded already (_rounded)."""
    q = _rounded(m, q)
    if q is None:
        return None
    a = [[q[c * 4 + r] for c in range(n)] for r in range(n)]
    if _det(a):
        return None
    lost = [(r, c) for r in range(n) for c in range(n) if a[r][c] == 0 and m[r, c] != 0]
    if not lost:  # singular as given: meant (a planar shadow, an object flattened on purpose)
        return None
    r, c = lost[0]
    src = f" (from {fields[r]})" if r < len(fields) and fields[r] else ""
    return (f"{what} rounds to a singular one in Q16.16: entry [{r}][{c}] = {m[r, c]:g}{src} "
            f"becomes 0 (magnitudes below 7.6e-06 round to 0)")


# Past singularity, a matrix whose 3x3 part is only a few Q16.16 steps wide also changes its
# shape when rounded: a cube rotated 20 degrees and scaled by 2e-5 (1.3 steps) was drawn as a
# squashed box turned the wrong way, without a word. A uniform scale lost to rounding only
# changes the size, so the shape is compared up to one: the rounded part may differ from the
# given one times the best uniform factor by at most 1/64 of its largest entry.
SHAPE_TOLERANCE = 1.0 / 64


def _distorted(exact: np.ndarray, rounded: np.ndarray, what: str) -> Optional[str]:
    """Why rounded (the 3x3 part as the device gets it, in units of 1.0) is not exact (3x3) up
    to a uniform scale, within SHAPE_TOLERANCE of its largest entry; None if it is, or if
    either is all zeros (_singular speaks of those)."""
    big = float(np.abs(rounded).max())
    norm = float((exact * exact).sum())
    if big == 0 or norm == 0:
        return None
    factor = float((rounded * exact).sum()) / norm
    err = np.abs(rounded - factor * exact)
    r, c = (int(i) for i in np.unravel_index(int(np.argmax(err)), err.shape))
    if err[r, c] <= SHAPE_TOLERANCE * big:
        return None
    return (f"{what} loses its shape in Q16.16: entry [{r}][{c}] = {exact[r, c]:g} becomes "
            f"{rounded[r, c]:g}, its largest entry being {big:g} (a Q16.16 step is 1.5e-05; "
            f"scale the mesh's positions instead)")


# Rounding moves each entry by at most half a step h (2^-17), so the rounded 3x3 part differs
# from the given one times the best uniform factor by at most 4 h an entry (h itself, plus the
# factor's share: |<D, E>| / |E|^2 * |E_rc| <= |D| <= 3 h). Below SHAPE_TOLERANCE of the
# largest entry whenever that is at least 256 h (128 steps); from 1024 steps on there is room
# for the floating-point error of _distorted's sums many times over, and it is not computed.
_SHAPE_KEPT = 1024


def _shape_lost(m: np.ndarray, what: str, q: Optional[Sequence[int]] = None) -> Optional[str]:
    """_distorted for the 3x3 part of m as to_q16 rounds it; None if m has no Q16.16 value,
    or if its largest entry is _SHAPE_KEPT steps or more (no rounding distorts it). q: m
    rounded already (_rounded)."""
    q = _rounded(m, q)
    if q is None:
        return None
    if max(abs(q[0]), abs(q[1]), abs(q[2]), abs(q[4]), abs(q[5]), abs(q[6]),
           abs(q[8]), abs(q[9]), abs(q[10])) >= _SHAPE_KEPT:
        return None
    rounded = np.asarray(q, dtype=np.float64).reshape(4, 4).T[:3, :3] / mx.Q16_ONE
    return _distorted(np.asarray(m, dtype=np.float64)[:3, :3], rounded, what)


def _round16(v: int) -> int:
    """v / 65536 rounded to nearest, ties away from zero, as q16_round64_sat."""
    return (v + (0x7FFF if v < 0 else 0x8000)) >> 16


def _view_model_lost(model: Sequence[int], view: Sequence[int]) -> Optional[str]:
    """Whether view * model's 3x3 part (column-major Q16.16, as sent) as the renderer forms it
    for lighting and culling (firmware/core/mat4.c q16_mat4_mul: each entry's exact sum rounded
    once, to nearest) is singular or has lost its shape where the exact product of the two
    has not: each fine alone (a view scaled by 1e-3, a model by 1e-2), their product can be a
    few Q16.16 steps wide."""
    rounded = [[_round16(sum(view[j * 4 + r] * model[c * 4 + j] for j in range(4)))
                for c in range(3)] for r in range(3)]
    exact = (np.asarray(view, dtype=np.float64).reshape(4, 4).T
             @ np.asarray(model, dtype=np.float64).reshape(4, 4).T)[:3, :3] / 2.0**32
    what = "view * model, as the device rounds it to Q16.16,"
    if _det(rounded) == 0:
        if abs(float(np.linalg.det(exact))) > 0:
            return f"{what} is singular (magnitudes below 7.6e-06 round to 0)"
        return None
    return _distorted(exact, np.asarray(rounded, dtype=np.float64) / mx.Q16_ONE, what)


#: the fields each row of a projection matrix comes from, for messages
_PROJECTION_FIELDS = {"orthographic": ("left, right", "bottom, top", "near, far"),
                      "perspective": ("fovy, aspect", "fovy", "near, far")}


#: the rows of a projection matrix without which nothing is drawn, as the device gets it
_PROJECTION_ROWS = ((0, "x"), (1, "y"), (3, "w, the last"))


def _projection_singular(p: Projection, width: int, height: int) -> Optional[str]:
    """Why the projection draws nothing or a flat frame: singular by Q16.16 rounding
    (_singular), or, singular as given, with its x, y or last row all zeros. A projection of
    zeros loaded as "singular as given, meant" and drew nothing: every clip x, y (or w) is 0.
    A zero z row alone still draws (every depth the same)."""
    return _projection_lost(p.matrix(width, height), "the projection matrix",
                            _PROJECTION_FIELDS.get(p.kind, ()))


def _projection_lost(m: np.ndarray, what: str, fields: Sequence[str] = (),
                     q: Optional[Sequence[int]] = None) -> Optional[str]:
    q = _rounded(m, q)
    if q is None:
        return None
    singular = _singular(m, 4, what, fields, q)
    if singular:
        return f"{singular}: the frame would be drawn flat or not at all"
    for r, name in _PROJECTION_ROWS:
        if not any(q[c * 4 + r] for c in range(4)):
            return f"{what}'s {name} row is all zeros in Q16.16: nothing would be drawn"
    return None


def rounding_problem(m: np.ndarray, what: str, kind: str = "affine",
                     q: Optional[Sequence[int]] = None) -> Optional[str]:
    """What the loader refuses in a matrix as Q16.16 rounds it, for fixel.api.Device's
    set_matrix and set_camera: a model or view matrix (affine) made singular or distorted by
    rounding, a projection made singular or with a zero x, y or last row; None if it draws
    as given. A matrix singular as given (a planar shadow) passes. q: m as to_q16 rounds it,
    when the caller has rounded it already (the same integers: not rounded again)."""
    m = np.asarray(m, dtype=np.float64)
    if kind == "projection":
        return _projection_lost(m, what, (), q)
    q = _rounded(m, q)
    singular = _singular(m, 3, what, (), q)
    if singular:
        return f"{singular}: it would be drawn flat or not at all"
    lost = _shape_lost(m, what, q)
    return f"{lost}: it would be drawn distorted" if lost else None


# ---------------------------------------------------------------------------------------------
# Sending a scene to a device (fixel.api.Device or anything with its methods)

def blob_size(q: fmesh.QuantizedMesh) -> int:
    """Bytes of a mesh's kind-1 blob (PROTOCOL.md): header, positions, colours, normals, uvs,
    indices."""
    per_vertex = 12 + 12 + (4 if q.colors is not None else 0) + (8 if q.uvs is not None else 0)
    return 8 + q.vertex_count * per_vertex + 6 * q.triangle_count


def texture_blob_size(t: Texture) -> int:
    """Bytes of a texture's kind-2 blob as fixel.api.Device.upload_texture sends it (RGB565)."""
    return 12 + 2 * t.width * t.height


def blob_sizes(sc: Scene) -> List[int]:
    """Bytes of each device blob in upload order: the meshes, then the textures objects use."""
    return ([blob_size(q) for _, _, q in sc.device_meshes()]
            + [texture_blob_size(t) for t, _ in sc.device_textures()])


# The renderer's range (render.h): view-space coordinates below 16384.0. DRAW_FRAME leaves out
# an object whose bounding sphere would pass it and answers E_ARG (firmware/app/app_scene.c
# object_in_range); the arithmetic below is the device's, in Q16.16 integers, with its limits
# (fixel.api.LIM_LINEAR 256.0 for the 3x3 part of view * model, LIM_RANGE 16384.0 for its
# translation and the sphere's reach along each view axis).


def _view_coordinate(mv: Sequence[int], r: int, p: Sequence[int]) -> int:
    """View coordinate r of object point p under mv (_view_model), as the renderer transforms
    a vertex (pipeline.c fxl__row): each product floored to Q30, the sum rounded to nearest."""
    s = sum((mv[k * 3 + r] * p[k]) >> 2 for k in range(3)) + mv[9 + r] * 16384
    return (s + 8192) >> 14


def _view_model(model: Sequence[int], view: Sequence[int]) -> List[int]:
    """The 3x4 top of view * model (column-major Q16.16, as sent), each column's 3 entries in
    turn, as the device checks it: the renderer's own product (q16_mat4_mul), each entry's
    exact sum of four products rounded once to nearest and saturated to 32 bits."""
    mv = [0] * 12
    for r in range(3):
        for k in range(4):
            acc = _round16(sum(view[j * 4 + r] * model[k * 4 + j] for j in range(4)))
            mv[k * 3 + r] = min(max(acc, -(1 << 31)), (1 << 31) - 1)
    return mv


def view_reach(centre: Sequence[int], radius: int, model: Sequence[int], view: Sequence[int]) -> int:
    """How far (Q16.16) the bounding sphere (centre, radius: fxl_mesh_compute_bounds, as
    fixel.header.bounds gives them) of a mesh under model and view (column-major Q16.16, as
    sent) reaches along a view axis: the centre's largest view coordinate plus the radius
    scaled by view * model's largest row, as the device computes it (object_in_range): the
    centre as the renderer transforms a vertex, the radius rounded up (12 Q32 units more for
    the renderer's floors), so that no vertex of the sphere lands farther out. The device
    draws the object when this is below 16384.0 (2^30) and view * model is inside its own
    ranges (_view_model_problem)."""
    mv = _view_model(model, view)
    rad = (max(sum(abs(mv[k * 3 + r]) for k in range(3)) for r in range(3)) * radius + 12 + 65535) // 65536
    return max(abs(_view_coordinate(mv, r, centre)) for r in range(3)) + rad


def _view_model_problem(model: Sequence[int], view: Sequence[int]) -> Optional[str]:
    from fixel.api import LIM_LINEAR, LIM_RANGE

    mv = _view_model(model, view)
    linear = max(abs(v) for v in mv[:9])
    if linear >= LIM_LINEAR:
        return f"view * model has a 3x3 entry of {linear / 65536:g}, the renderer takes them below 256"
    origin = max(abs(v) for v in mv[9:])
    if origin >= LIM_RANGE:
        return f"its origin is {origin / 65536:.4f} from the camera along a view axis"
    return None


def _out_of_range(sc: Scene) -> List[str]:
    """The visible objects (the device skips the others) DRAW_FRAME would leave out."""
    from fixel.api import device_matrix
    from fixel.header import bounds

    view = device_matrix("view matrix", sc.view)
    out = []
    spheres: Dict[Tuple[str, int], Tuple[Sequence[int], int]] = {}
    for i, o in enumerate(sc.objects):
        if not o.visible:
            continue
        model = device_matrix("model matrix", o.model)
        problem = _view_model_problem(model, view)
        for part, q in enumerate(sc.meshes[o.mesh].parts):
            if problem is None and (o.mesh, part) not in spheres:
                spheres[(o.mesh, part)] = bounds(q)
            what = problem or _sphere_problem(spheres[(o.mesh, part)], model, view)
            if what:
                name = f"mesh {o.mesh!r}" + (f" part {part}" if len(sc.meshes[o.mesh].parts) > 1 else "")
                out.append(f"objects[{i}] ({o.name}, {name}): {what}")
    return out


def _sphere_problem(sphere: Tuple[Sequence[int], int], model: Sequence[int], view: Sequence[int]) -> Optional[str]:
    from fixel.api import LIM_RANGE

    reach = view_reach(sphere[0], sphere[1], model, view)
    if reach < LIM_RANGE:
        return None
    return f"its bounding sphere reaches {reach / 65536:.4f} from the camera along a view axis"


def check_limits(sc: Scene, info: Any, where: str = "scene") -> None:
    """Refuse, before anything is sent, a scene the connected device cannot hold (HELLO_INFO),
    or would not draw: a matrix outside the device's ranges is an InputError, a visible object
    outside the renderer's view-space range (DRAW_FRAME's E_ARG) a UsageError naming it."""
    from fixel.errors import UsageError

    from fixel.api import device_matrix

    w, h = getattr(info, "width", 0), getattr(info, "height", 0)
    if w and h:
        problem = _projection_range(sc.projection, w, h)
        if problem:
            raise InputError(f"{where}: projection for the device's {w}x{h} display: {problem}")
        try:
            device_matrix("projection", sc.proj_matrix(w, h), "projection")
        except UsageError as e:
            raise InputError(f"{where}: projection for the device's {w}x{h} display: {e}") from None
        singular = _projection_singular(sc.projection, w, h)
        if singular:
            raise InputError(f"{where}: projection for the device's {w}x{h} display: {singular}")
    # what SET_MATRIX and SET_CAMERA take (the device's ranges), checked here: refused by
    # set_matrix, the scene was left half sent (reset, meshes uploaded, some objects set)
    try:
        device_matrix(_view_what(sc), sc.view)
        # per scene object (objects[i] of the JSON): a split mesh's parts share its matrix
        for i, o in enumerate(sc.objects):
            device_matrix(f"objects[{i}] ({o.name}): model matrix" if o.name
                          else f"objects[{i}]: model matrix", o.model)
    except UsageError as e:
        raise InputError(f"{where}: {e}") from None
    far = _out_of_range(sc)
    if far:
        raise UsageError(f"{where}: outside the renderer's range (view-space coordinates below "
                         f"16384; DRAW_FRAME would leave it out, E_ARG): " + "; ".join(far[:8]))
    meshes = sc.device_meshes()
    objects = sc.device_objects()
    problems = []
    textures = sc.device_textures()
    if getattr(info, "max_meshes", 0) and len(meshes) + len(textures) > info.max_meshes:
        what = f"{len(meshes)} meshes" + (f" and {len(textures)} textures" if textures else "")
        problems.append(f"{what}, the device holds {info.max_meshes} (meshes and textures share ids)")
    features = getattr(info, "features", None)
    if textures and features is not None and not features & (1 << 2):
        problems.append("the scene has textures, the device has no texture support")
    if features is not None and not features & 1:
        deep = [f"objects[{i}] ({o.name})" for i, o in enumerate(sc.objects)
                if o.state.depth_test or o.state.depth_write]
        if deep:
            more = f" and {len(deep) - 8} more" if len(deep) > 8 else ""
            problems.append(f"{', '.join(deep[:8])}{more} use the depth buffer, the device has "
                            f"none (give them \"depth_test\": false, \"depth_write\": false)")
    if getattr(info, "max_objects", 0) and len(objects) > info.max_objects:
        problems.append(f"{len(objects)} objects, the device holds {info.max_objects}")
    if len(sc.lights) > getattr(info, "max_lights", len(sc.lights)):
        problems.append(f"{len(sc.lights)} lights, the device has {info.max_lights}")
    maxv = getattr(info, "max_vertices", 0)
    for name, part, q in meshes:
        if maxv and q.vertex_count > maxv:
            problems.append(f"mesh {name!r} part {part} has {q.vertex_count} vertices, the device "
                            f"takes {maxv} per mesh")
    total = sum(blob_sizes(sc))
    mem = getattr(info, "mesh_memory", 0)
    if mem and total > mem:
        problems.append(f"meshes{' and textures' if textures else ''} need {total} bytes, the "
                        f"device has {mem} bytes of mesh memory")
    if problems:
        raise UsageError(f"{where}: too large for this device: " + "; ".join(problems))


def stepper(progress: Optional[Callable[[int], None]]) -> Callable[[int, int], None]:
    """One blob's upload progress (offset, size), as fixel.api.Device.upload_mesh and
    upload_texture report it, turned into increments of progress(n): only offsets past the
    highest one so far count. After a device reset the upload starts again from offset 0
    (fixel.api.Device): taken as it was, progress went back by what had been sent. Make one
    stepper per blob."""
    done = [0]

    def step(offset: int, total: int) -> None:
        if offset > done[0]:
            if progress is not None:
                progress(offset - done[0])
            done[0] = offset
    return step


def send(sc: Scene, dev: Any, progress: Optional[Callable[[int], None]] = None) -> None:
    """Reset the device's scene, then upload meshes and the textures objects use (ids after the
    meshes', Scene.device_textures), and set objects (bound to their textures), camera, lights
    and state. `progress(n)` is called with the bytes of blob data newly sent since the last
    call (n > 0), adding up to sum(blob_sizes(sc)). Bytes sent again after a device reset (an
    upload started over, the blobs already sent restored) are not counted a second time: the
    count holds still until the upload passes what it had reached. A scene the device cannot
    hold (check_limits) is refused before anything is sent."""
    info = getattr(dev, "info", None)
    if info is not None:
        check_limits(sc, info, str(sc.path) if sc.path else "scene")
    dev.reset()
    for mesh_id, (_, _, q) in enumerate(sc.device_meshes()):
        dev.upload_mesh(mesh_id, q, progress=stepper(progress))
    for tex, tex_id in sc.device_textures():
        dev.upload_texture(tex_id, tex.rgb, filter=tex.filter, wrap=tex.wrap, progress=stepper(progress))
    tex_ids = sc.texture_ids()
    for object_id, (o, mesh_id) in enumerate(sc.device_objects()):
        dev.set_object(object_id, mesh_id, visible=o.visible, color=o.color, specular=o.specular,
                       shininess=o.shininess, shade=o.state.shade, cull=o.state.cull,
                       persp=o.state.persp, depth_test=o.state.depth_test,
                       depth_write=o.state.depth_write,
                       texture=None if o.texture is None else tex_ids[o.texture])
        dev.set_matrix(object_id, o.model)
    dev.set_camera(sc.view, sc.proj_matrix(dev.width, dev.height))
    for i, light in enumerate(sc.lights):
        dev.set_light(i, light.direction, light.color)
    dev.set_state(clear_color=sc.clear, ambient=sc.ambient, full_redraw=True)
