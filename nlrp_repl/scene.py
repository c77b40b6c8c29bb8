"""Tabletop scenes: files in scenes/*.toml -> a validated, immutable Scene."""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nlrp_repl.errors import SceneError, listing
from nlrp_repl.paths import SCENES_DIR

SHAPES = ("box", "cylinder", "mesh")
MAX_OPENING_M = 0.08


@dataclass(frozen=True)
class SceneObject:
    """One object on the table; sizes in metres, mass in kg.

    key: its name in this scene (unique); of: the lexicon object it is one of — the same as the key
    unless the scene holds several of a kind ("RedCup" and "BlueCup" are both of "Cup").
    """

    key: str
    shape: str
    mass_kg: float
    colour: tuple[float, float, float, float]
    position_xy: tuple[float, float]
    yaw_deg: float = 0.0
    size: tuple[float, float, float] | None = None
    """Box edge lengths x, y, z [m] (shape "box")."""
    radius_m: float | None = None
    height_m: float | None = None
    urdf: str | None = None
    """A URDF (shape "mesh"): a path beside the scene file (`models/bowl.urdf`, made absolute when loaded), else
    one in pybullet_data (`tray/traybox.urdf`)."""
    scale: float = 1.0
    fixed: bool = False
    of: str = ""
    friction: float = 1.0
    """Its lateral friction coefficient (pybullet's, combined with the fingers' and the table's)."""

    def __post_init__(self) -> None:
        if not self.of:
            object.__setattr__(self, "of", self.key)


@dataclass(frozen=True)
class Camera:
    """A camera: fixed in the world (eye/target/up) or on a robot link (link/offset)."""

    name: str
    width: int
    height: int
    fov_deg: float
    near_m: float
    far_m: float
    link: str | None = None
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    eye: tuple[float, float, float] | None = None
    target: tuple[float, float, float] | None = None
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    tilt_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """A camera on a link: a small turn about its own x, y, z axes [deg] (how it sits in its mount)."""


@dataclass(frozen=True)
class Scene:
    """A tabletop: table, robot (by URDF and link names), objects, named poses, cameras."""

    name: str
    description: str
    path: Path
    table_size: tuple[float, float, float]
    table_center_xy: tuple[float, float]
    table_colour: tuple[float, float, float, float]
    robot: dict[str, Any]
    poses_deg: dict[str, dict[str, float]]
    objects: tuple[SceneObject, ...]
    cameras: dict[str, Camera]
    light_direction: tuple[float, float, float] | None = None
    """Where the light comes from (a vector towards it, base frame); None: the renderer's own."""
    jitter: int | None = None
    """The seed this scene was perturbed with (`--jitter SEED`), None for the scene as written."""

    def object(self, key: str) -> SceneObject:
        """The object with lexicon key `key` (SceneError listing the scene's objects if none)."""
        for o in self.objects:
            if o.key == key:
                return o
        raise SceneError(f"there is no {key} in scene '{self.name}'; it has {listing(o.key for o in self.objects)}")


def available(directory: Path = SCENES_DIR) -> list[str]:
    """The names of the scenes in `directory`."""
    return sorted(p.stem for p in directory.glob("*.toml"))


def descriptions(directory: Path = SCENES_DIR) -> dict[str, str]:
    """Each scene's one-line description, by name (read from its file; a file that cannot be read says so)."""
    out = {}
    for name in available(directory):
        try:
            data = tomllib.loads((directory / f"{name}.toml").read_text(encoding="utf-8"))
            out[name] = str(data.get("description", "")) or "(no description)"
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            out[name] = f"(cannot be read: {exc})"
    return out


class _Checker:
    """Collects every problem of one scene file, each with the key where it is."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.problems: list[str] = []

    def fail(self, where: str, message: str) -> None:
        self.problems.append(f"{self.path.name}: {where}: {message}")

    def keys(self, where: str, table: dict[str, Any], allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> None:
        for k in table:
            if k not in allowed:
                self.fail(f"{where}.{k}" if where else k, f"unknown key; valid: {', '.join(allowed)}")
        for k in required:
            if k not in table:
                self.fail(where or "(top)", f"missing '{k}'")

    def vector(self, where: str, value: Any, n: int, positive: bool = False) -> tuple[float, ...]:
        ok = isinstance(value, list) and len(value) == n and all(_finite(v) for v in value)
        if ok and positive and any(v <= 0 for v in value):
            ok = False
        if not ok:
            self.fail(where, f"must be {n} {'positive ' if positive else ''}finite numbers, not {value!r}")
            return tuple([0.1] * n)
        return tuple(float(v) for v in value)

    def number(self, where: str, value: Any, positive: bool = True) -> float:
        if not _finite(value) or (positive and value <= 0):
            self.fail(where, f"must be a {'positive ' if positive else ''}finite number, not {value!r}")
            return 0.1
        return float(value)


OBJECT_KEYS = (
    "key",
    "of",
    "shape",
    "mass",
    "colour",
    "position",
    "yaw_deg",
    "size",
    "radius",
    "height",
    "urdf",
    "scale",
    "fixed",
    "friction",
)
CAMERA_KEYS = ("link", "offset", "eye", "target", "up", "fov_deg", "width", "height", "near", "far", "tilt_deg")
ROBOT_KEYS = ("urdf", "tcp_link", "hand_link", "finger_joints", "finger_links")


def _object(ck: _Checker, i: int, body: dict[str, Any]) -> SceneObject | None:
    where = f"objects[{i}]" + (f" ({body.get('key')})" if isinstance(body.get("key"), str) else "")
    ck.keys(where, body, OBJECT_KEYS, ("key", "shape", "position"))
    shape = body.get("shape")
    if shape not in SHAPES:
        ck.fail(f"{where}.shape", f"is {shape!r}; valid: {', '.join(SHAPES)}")
        return None
    size = radius = height = None
    urdf: Path | None = None
    graspable = not body.get("fixed", False)  # a fixed thing (a plate, a bowl) is put things on, never grasped
    if shape == "box":
        size = ck.vector(f"{where}.size", body.get("size"), 3, positive=True)
        if graspable and min(size[0], size[1]) > MAX_OPENING_M:
            ck.fail(
                f"{where}.size", f"{size[0]:.3f} × {size[1]:.3f} m is wider than the 0.08 m gripper opening both ways"
            )
    elif shape == "cylinder":
        radius = ck.number(f"{where}.radius", body.get("radius"))
        height = ck.number(f"{where}.height", body.get("height"))
        if graspable and 2 * radius > MAX_OPENING_M:
            ck.fail(f"{where}.radius", f"a {2 * radius:.3f} m diameter is wider than the 0.08 m gripper opening")
    elif not isinstance(body.get("urdf"), str):
        ck.fail(f"{where}.urdf", "a mesh object needs a URDF file name (beside the scene, or from pybullet_data)")
    else:
        urdf = model_file(ck.path.parent, body["urdf"])
        if urdf is None:
            ck.fail(
                f"{where}.urdf",
                f"no file {body['urdf']!r} beside the scene ({ck.path.parent}) or in pybullet_data;"
                f" the scene's own models: {listing(shipped_models(ck.path.parent)) or 'none'}",
            )
    colour = ck.vector(f"{where}.colour", body.get("colour", [0.6, 0.6, 0.6, 1.0]), 4)
    position = ck.vector(f"{where}.position", body.get("position"), 2)
    return SceneObject(
        key=str(body.get("key")),
        shape=shape,
        mass_kg=ck.number(f"{where}.mass", body.get("mass", 0.1)),
        colour=(colour[0], colour[1], colour[2], colour[3]),
        position_xy=(position[0], position[1]),
        yaw_deg=ck.number(f"{where}.yaw_deg", body.get("yaw_deg", 0.0), positive=False),
        size=(size[0], size[1], size[2]) if size else None,
        radius_m=radius,
        height_m=height,
        urdf=str(urdf or body.get("urdf")) if shape == "mesh" else None,
        scale=ck.number(f"{where}.scale", body.get("scale", 1.0)),
        fixed=bool(body.get("fixed", False)),
        of=str(body.get("of") or body.get("key")),
        friction=ck.number(f"{where}.friction", body.get("friction", 1.0)),
    )


def model_file(directory: Path, urdf: str) -> Path | None:
    """Where a mesh object's URDF is: beside the scene (`models/bowl.urdf`), else in pybullet_data; None if neither.

    A file of the scene's own comes back absolute; one of pybullet_data as it was named (the simulator
    searches pybullet_data).
    """
    own = directory / urdf
    if own.is_file():
        return own.resolve()
    import importlib.util

    spec = importlib.util.find_spec("pybullet_data")
    roots = list(spec.submodule_search_locations or []) if spec is not None else []
    return Path(urdf) if any((Path(root) / urdf).is_file() for root in roots) else None


def shipped_models(directory: Path) -> list[str]:
    """The URDFs beside the scenes in `directory` (under models/), as a scene names them."""
    return sorted(str(p.relative_to(directory)) for p in (directory / "models").glob("*.urdf"))


def _camera(ck: _Checker, name: str, body: dict[str, Any]) -> Camera:
    where = f"cameras.{name}"
    ck.keys(where, body, CAMERA_KEYS)
    if ("link" in body) == ("eye" in body):
        ck.fail(where, "give either 'link' (a camera on the robot) or 'eye' and 'target' (fixed)")
    vec = ck.vector
    return Camera(
        name=name,
        width=int(ck.number(f"{where}.width", body.get("width", 320))),
        height=int(ck.number(f"{where}.height", body.get("height", 240))),
        fov_deg=ck.number(f"{where}.fov_deg", body.get("fov_deg", 60.0)),
        near_m=ck.number(f"{where}.near", body.get("near", 0.02)),
        far_m=ck.number(f"{where}.far", body.get("far", 3.0)),
        link=body.get("link"),
        offset=vec(f"{where}.offset", body.get("offset", [0, 0, 0]), 3),  # type: ignore[arg-type]
        eye=vec(f"{where}.eye", body["eye"], 3) if "eye" in body else None,  # type: ignore[arg-type]
        target=vec(f"{where}.target", body.get("target", [0, 0, 0]), 3) if "eye" in body else None,  # type: ignore[arg-type]
        up=vec(f"{where}.up", body.get("up", [0, 0, 1]), 3),  # type: ignore[arg-type]
        tilt_deg=vec(f"{where}.tilt_deg", body.get("tilt_deg", [0, 0, 0]), 3),  # type: ignore[arg-type]
    )


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


_NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")
_NON_FINITE = re.compile(r"(?<![\w.\-+])[+-]?(?:nan|inf)(?![\w])")


def _non_finite_lines(text: str) -> list[tuple[int, str]]:
    """(line, token) of each TOML `nan` / `inf` value: a scene's numbers are finite."""
    found: list[tuple[int, str]] = []
    for n, line in enumerate(text.splitlines(), 1):
        bare = re.sub(r'"[^"]*"|\'[^\']*\'', '""', line).split("#", 1)[0]  # not inside strings or comments
        found.extend((n, m.group(0)) for m in _NON_FINITE.finditer(bare))
    return found


def _read(name_or_path: str | Path, directory: Path) -> tuple[Path, str]:
    """The scene file's path and text; SceneError for a bad name, a missing file or one that cannot be read."""
    path = Path(name_or_path)
    shown = str(name_or_path) if len(str(name_or_path)) <= 80 else str(name_or_path)[:80] + "…"
    choices = f"available: {', '.join(available(directory)) or 'none'}"
    if path.suffix != ".toml":
        if not _NAME.fullmatch(str(name_or_path)):
            raise SceneError(
                f"no scene '{shown}': a scene name is 1 to 64 letters, digits, '-' or '_' (or a path to a .toml"
                f" file); {choices}"
            )
        path = directory / f"{name_or_path}.toml"
    try:
        if not path.is_file():
            raise SceneError(f"no scene '{shown}'; {choices}")
        return path, path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"cannot read the scene file {shown}: {getattr(exc, 'strerror', None) or exc}") from None


def _poses(ck: _Checker, poses: Any) -> dict[str, dict[str, float]]:
    """Named poses: joint names to degrees."""
    out: dict[str, dict[str, float]] = {}
    for pose_name, joints in poses.items():
        if not isinstance(joints, dict):
            ck.fail(f"poses.{pose_name}", "must map joint names to degrees")
            continue
        out[pose_name] = {j: ck.number(f"poses.{pose_name}.{j}", v, positive=False) for j, v in joints.items()}
    return out


def _objects(ck: _Checker, bodies: Any) -> list[SceneObject]:
    """The scene's objects, each key once."""
    objects: list[SceneObject] = []
    seen: set[str] = set()
    for i, body in enumerate(bodies):
        if not isinstance(body, dict):
            ck.fail(f"objects[{i}]", "must be a table")
            continue
        obj = _object(ck, i, body)
        if obj is not None:
            if obj.key in seen:
                ck.fail(f"objects[{i}].key", f"'{obj.key}' appears twice")
            seen.add(obj.key)
            objects.append(obj)
    return objects


def load_scene(name_or_path: str | Path, directory: Path = SCENES_DIR) -> Scene:
    """Read and validate a scene by name (in `directory`) or path; SceneError lists every problem."""
    path, text = _read(name_or_path, directory)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: syntax error: {exc}") from None
    ck = _Checker(path)
    for n, token in _non_finite_lines(text):
        ck.problems.append(f"{path.name}:{n}: '{token}' is not a finite number; every number must be finite")
    ck.keys(
        "",
        data,
        ("name", "description", "table", "robot", "poses", "objects", "cameras", "light_direction"),
        ("table", "robot", "objects"),
    )
    table = data.get("table", {})
    ck.keys("table", table, ("size", "center", "colour"), ("size",))
    robot = data.get("robot", {})
    ck.keys("robot", robot, ROBOT_KEYS, ROBOT_KEYS)
    poses = _poses(ck, data.get("poses", {}))
    objects = _objects(ck, data.get("objects", []))
    cameras = {n: _camera(ck, n, b) for n, b in data.get("cameras", {}).items() if isinstance(b, dict)}
    size = ck.vector("table.size", table.get("size"), 3, positive=True)
    center = ck.vector("table.center", table.get("center", [0.4, 0.0]), 2)
    colour = ck.vector("table.colour", table.get("colour", [0.78, 0.64, 0.47, 1.0]), 4)
    light = ck.vector("light_direction", data["light_direction"], 3) if "light_direction" in data else None
    if ck.problems:
        raise SceneError(f"scene {path} has problems:\n  " + "\n  ".join(ck.problems))
    return Scene(
        name=str(data.get("name", path.stem)),
        description=str(data.get("description", "")),
        path=path,
        table_size=(size[0], size[1], size[2]),
        table_center_xy=(center[0], center[1]),
        table_colour=(colour[0], colour[1], colour[2], colour[3]),
        robot=dict(robot),
        poses_deg=poses,
        objects=tuple(objects),
        cameras=cameras,
        light_direction=(light[0], light[1], light[2]) if light else None,
    )
