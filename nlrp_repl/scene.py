"""Tabletop scenes: files in scenes/*.toml -> a validated, immutable Scene."""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError

from nlrp_repl.errors import SceneError, listing
from nlrp_repl.paths import SCENES_DIR
from nlrp_repl.tomlfiles import Loc, Shown, Strict, at, dotted, located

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


Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False, description="a positive finite number")]
Share = Annotated[float, Field(ge=0, le=1)]


XY = Annotated[list[Finite], Field(min_length=2, max_length=2, description="two finite numbers [x, y] in metres")]
XYZ = Annotated[list[Finite], Field(min_length=3, max_length=3, description="three finite numbers [x, y, z]")]
Size = Annotated[
    list[Positive], Field(min_length=3, max_length=3, description="three positive numbers [x, y, z] in metres")
]
Colour = Annotated[
    list[Share], Field(min_length=4, max_length=4, description="four numbers from 0 to 1: [red, green, blue, alpha]")
]


class ObjectTable(Strict):
    """[[objects]]: one object on the table."""

    key: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$", description="a name of letters and digits, e.g. RedCup")
    of: str | None = None
    shape: Literal["box", "cylinder", "mesh"]
    mass: Positive = 0.1
    colour: Colour = Field(default_factory=lambda: [0.6, 0.6, 0.6, 1.0])
    position: XY
    yaw_deg: Finite = 0.0
    size: Size | None = None
    radius: Positive | None = None
    height: Positive | None = None
    urdf: str | None = None
    scale: Positive = 1.0
    fixed: bool = False
    friction: Positive = 1.0


class CameraTable(Strict):
    """[cameras.NAME]: fixed in the world (eye, target, up) or on a robot link (link, offset, tilt_deg)."""

    link: str | None = None
    offset: XYZ = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    eye: XYZ | None = None
    target: XYZ | None = None
    up: XYZ = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    tilt_deg: XYZ = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    fov_deg: Annotated[float, Field(gt=0, lt=180, description="degrees, more than 0 and less than 180")] = 60.0
    width: Annotated[int, Field(gt=0, le=4096, description="pixels, 1 to 4096")] = 320
    height: Annotated[int, Field(gt=0, le=4096, description="pixels, 1 to 4096")] = 240
    near: Positive = 0.02
    far: Positive = 3.0


class RobotTable(Strict):
    """[robot]: the arm's URDF and the names of its parts."""

    urdf: str
    tcp_link: str
    hand_link: str
    finger_joints: list[str]
    finger_links: list[str]


class TableTable(Strict):
    """[table]: the table's box."""

    size: Size
    center: XY = Field(default_factory=lambda: [0.4, 0.0])
    colour: Colour = Field(default_factory=lambda: [0.78, 0.64, 0.47, 1.0])


class SceneFile(Strict):
    """A scene file."""

    name: str | None = None
    description: str = ""
    table: TableTable
    robot: RobotTable
    poses: dict[str, dict[str, Finite]] = Field(
        default_factory=dict, description="a finite number of degrees for each joint (panda_joint1 = 0.0)"
    )
    objects: list[ObjectTable]
    cameras: dict[str, CameraTable] = Field(default_factory=dict)
    light_direction: XYZ | None = None


def _where(data: dict[str, Any]) -> Shown:
    """How this scene names a place: an object by its index and key, "objects[0] (Bottle).shape"."""

    def shown(loc: Loc) -> str:
        if len(loc) < 2 or loc[0] != "objects" or not loc[1].isdigit():
            return dotted(loc)
        bodies = data.get("objects")
        body = bodies[int(loc[1])] if isinstance(bodies, list) and int(loc[1]) < len(bodies) else {}
        key = body.get("key") if isinstance(body, dict) else None
        return (
            f"objects[{loc[1]}]"
            + (f" ({key})" if isinstance(key, str) else "")
            + "".join(f"[{k}]" if k.isdigit() else f".{k}" for k in loc[2:])
        )

    return shown


def _object_problems(directory: Path, i: int, body: ObjectTable) -> list[tuple[Loc, str]]:
    """What the model cannot say of one object: the fields its shape needs, a width the hand can grasp, its URDF."""
    here: Loc = ("objects", str(i))
    graspable = not body.fixed  # a fixed thing (a plate, a bowl) is put things on, never grasped
    needs = {"box": ("size",), "cylinder": ("radius", "height"), "mesh": ("urdf",)}[body.shape]
    problems: list[tuple[Loc, str]] = []
    for field in ("size", "radius", "height", "urdf"):
        given = getattr(body, field) is not None
        if field in needs and not given:
            what = "a URDF file name (beside the scene, or from pybullet_data)" if field == "urdf" else f"'{field}'"
            problems.append(((*here, field), f"a {body.shape} object needs {what}"))
        elif given and field not in needs:
            problems.append(((*here, field), f"is not for a {body.shape}; a {body.shape} takes {listing(needs)}"))
    if body.size and graspable and min(body.size[0], body.size[1]) > MAX_OPENING_M:
        problems.append(
            (
                (*here, "size"),
                f"{body.size[0]:.3f} × {body.size[1]:.3f} m is wider than the 0.08 m gripper opening both ways",
            )
        )
    if body.shape == "cylinder" and body.radius and graspable and 2 * body.radius > MAX_OPENING_M:
        problems.append(
            ((*here, "radius"), f"a {2 * body.radius:.3f} m diameter is wider than the 0.08 m gripper opening")
        )
    if body.urdf is not None and model_file(directory, body.urdf) is None:
        problems.append(
            (
                (*here, "urdf"),
                f"no file {body.urdf!r} beside the scene ({directory}) or in pybullet_data;"
                f" the scene's own models: {listing(shipped_models(directory)) or 'none'}",
            )
        )
    return problems


def _problems(directory: Path, table: SceneFile) -> list[tuple[Loc, str]]:
    """What the model cannot say of a scene: its objects' needs, each key once, each camera fixed or on a link."""
    problems: list[tuple[Loc, str]] = []
    seen: set[str] = set()
    for i, body in enumerate(table.objects):
        problems.extend(_object_problems(directory, i, body))
        if body.key in seen:
            problems.append((("objects", str(i), "key"), f"'{body.key}' appears twice"))
        seen.add(body.key)
    for name, camera in table.cameras.items():
        if (camera.link is None) == (camera.eye is None):
            problems.append(
                (("cameras", name), "give either 'link' (a camera on the robot) or 'eye' and 'target' (fixed)")
            )
    return problems


def _scene_object(directory: Path, body: ObjectTable) -> SceneObject:
    c, (x, y) = body.colour, body.position
    urdf = model_file(directory, body.urdf) if body.urdf else None
    return SceneObject(
        key=body.key,
        shape=body.shape,
        mass_kg=body.mass,
        colour=(c[0], c[1], c[2], c[3]),
        position_xy=(x, y),
        yaw_deg=body.yaw_deg,
        size=(body.size[0], body.size[1], body.size[2]) if body.size else None,
        radius_m=body.radius,
        height_m=body.height,
        urdf=str(urdf) if urdf else None,
        scale=body.scale,
        fixed=body.fixed,
        of=body.of or body.key,
        friction=body.friction,
    )


def _camera(name: str, body: CameraTable) -> Camera:
    def xyz(v: list[float]) -> tuple[float, float, float]:
        return (v[0], v[1], v[2])

    return Camera(
        name=name,
        width=body.width,
        height=body.height,
        fov_deg=body.fov_deg,
        near_m=body.near,
        far_m=body.far,
        link=body.link,
        offset=xyz(body.offset),
        eye=xyz(body.eye) if body.eye else None,
        target=xyz(body.target or [0.0, 0.0, 0.0]) if body.eye else None,
        up=xyz(body.up),
        tilt_deg=xyz(body.tilt_deg),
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


_NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")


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


def load_scene(name_or_path: str | Path, directory: Path = SCENES_DIR) -> Scene:
    """Read and validate a scene by name (in `directory`) or path.

    SceneError lists every problem the file's model finds (each with its line), else every problem of what it
    names (an object's shape without its sizes, a URDF that is not there, a key twice).
    """
    path, text = _read(name_or_path, directory)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: syntax error: {exc}") from None
    shown = _where(data)
    try:
        table = SceneFile.model_validate(data)
    except ValidationError as exc:
        problems = located(path, text, SceneFile, exc, shown)
    else:
        problems = [at(path, text, loc, shown) + what for loc, what in _problems(path.parent, table)]
    if problems:
        raise SceneError(f"scene {path} has problems:\n  " + "\n  ".join(problems))
    size, center, colour = table.table.size, table.table.center, table.table.colour
    light = table.light_direction
    return Scene(
        name=table.name or path.stem,
        description=table.description,
        path=path,
        table_size=(size[0], size[1], size[2]),
        table_center_xy=(center[0], center[1]),
        table_colour=(colour[0], colour[1], colour[2], colour[3]),
        robot=table.robot.model_dump(),
        poses_deg={pose: dict(joints) for pose, joints in table.poses.items()},
        objects=tuple(_scene_object(path.parent, body) for body in table.objects),
        cameras={name: _camera(name, body) for name, body in table.cameras.items()},
        light_direction=(light[0], light[1], light[2]) if light else None,
    )
