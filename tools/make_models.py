"""Make the object models the scenes ship (scenes/models/): a bowl, and a cabinet with a sliding drawer.

Run once after changing a size here:  python tools/make_models.py
The bowl is a surface of revolution (an OBJ to look at) with a floor and a ring of tilted slabs to collide
with (pybullet's primitives, so a bowl that moves collides as well as a fixed one).  The cabinet is a
URDF of boxes: a carcass open at the front, and a drawer on a prismatic joint with a bar handle.
Nothing is downloaded; the files are small, plain text and deterministic.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

MODELS = Path(__file__).resolve().parent.parent / "scenes" / "models"

# -- the bowl ------------------------------------------------------------------------------------
RIM_RADIUS_M = 0.10
FLOOR_RADIUS_M = 0.075
HEIGHT_M = 0.05
WALL_M = 0.006
SEGMENTS = 48
"""Around the visual mesh."""
WALL_SLABS = 20
"""Around the collision ring."""


def _profile() -> list[tuple[float, float, tuple[float, float]]]:
    """(radius, height, outward normal in the r-z plane) of the bowl's section, outside bottom to inside floor."""
    flare = math.atan2(RIM_RADIUS_M - FLOOR_RADIUS_M, HEIGHT_M)
    out = (math.cos(flare), -math.sin(flare))  # the outer wall's normal leans down and out
    inner = (-math.cos(flare), math.sin(flare))
    t = WALL_M
    return [
        (0.0, 0.0, (0.0, -1.0)),
        (FLOOR_RADIUS_M, 0.0, (0.0, -1.0)),
        (FLOOR_RADIUS_M, 0.0, out),
        (RIM_RADIUS_M, HEIGHT_M, out),
        (RIM_RADIUS_M, HEIGHT_M, (0.0, 1.0)),
        (RIM_RADIUS_M - t, HEIGHT_M, (0.0, 1.0)),
        (RIM_RADIUS_M - t, HEIGHT_M, inner),
        (FLOOR_RADIUS_M - t, t, inner),
        (FLOOR_RADIUS_M - t, t, (0.0, 1.0)),
        (0.0, t, (0.0, 1.0)),
    ]


def bowl_obj() -> str:
    """The bowl's visual mesh: each pair of profile points swept round, with smooth normals along the wall."""
    profile = _profile()
    lines = ["# A bowl made by tools/make_models.py: rim radius, floor radius and height in metres.", "o bowl"]
    for k in range(SEGMENTS):
        a = 2 * math.pi * k / SEGMENTS
        c, s = math.cos(a), math.sin(a)
        for r, z, _ in profile:
            lines.append(f"v {r * c:.5f} {r * s:.5f} {z:.5f}")
    for k in range(SEGMENTS):
        a = 2 * math.pi * k / SEGMENTS
        c, s = math.cos(a), math.sin(a)
        for _, _, (nr, nz) in profile:
            lines.append(f"vn {nr * c:.5f} {nr * s:.5f} {nz:.5f}")
    n = len(profile)
    for k in range(SEGMENTS):
        k2 = (k + 1) % SEGMENTS
        for i in range(0, n - 1):
            if profile[i][:2] == profile[i + 1][:2]:
                continue  # a crease: the same point twice, with two normals
            a, b = k * n + i + 1, k * n + i + 2
            c_, d = k2 * n + i + 2, k2 * n + i + 1
            # the outside is on the left walking round anticlockwise seen from the normal's side
            lines.append(f"f {a}//{a} {d}//{d} {c_}//{c_}")
            lines.append(f"f {a}//{a} {c_}//{c_} {b}//{b}")
    return "\n".join(lines) + "\n"


def _box(xyz: tuple[float, float, float], rpy: tuple[float, float, float], size: tuple[float, float, float]) -> str:
    x, y, z = (f"{v:.5f}" for v in xyz)
    r, p, w = (f"{v:.5f}" for v in rpy)
    sx, sy, sz = (f"{v:.5f}" for v in size)
    return (
        f'    <collision>\n      <origin xyz="{x} {y} {z}" rpy="{r} {p} {w}"/>\n'
        f'      <geometry><box size="{sx} {sy} {sz}"/></geometry>\n    </collision>\n'
    )


def bowl_urdf() -> str:
    """The bowl's URDF: the mesh to look at; a floor disc and a ring of tilted slabs to collide with."""
    flare = math.atan2(RIM_RADIUS_M - FLOOR_RADIUS_M, HEIGHT_M)
    slant = math.hypot(RIM_RADIUS_M - FLOOR_RADIUS_M, HEIGHT_M)
    mid_r = (RIM_RADIUS_M + FLOOR_RADIUS_M) / 2 - WALL_M / 2
    width = 2 * (RIM_RADIUS_M * math.tan(math.pi / WALL_SLABS)) * 1.08
    parts = [
        f'    <collision>\n      <origin xyz="0 0 {WALL_M / 2:.5f}"/>\n'
        f'      <geometry><cylinder radius="{FLOOR_RADIUS_M:.5f}" length="{WALL_M:.5f}"/></geometry>\n'
        "    </collision>\n"
    ]
    for k in range(WALL_SLABS):
        a = 2 * math.pi * k / WALL_SLABS
        parts.append(
            _box(
                (mid_r * math.cos(a), mid_r * math.sin(a), HEIGHT_M / 2),
                (0.0, flare, a),
                (WALL_M, width, slant),
            )
        )
    return (
        '<?xml version="1.0"?>\n<!-- A bowl made by tools/make_models.py (rim radius'
        f" {RIM_RADIUS_M} m, height {HEIGHT_M} m): scale it in the scene. -->\n"
        '<robot name="bowl">\n  <link name="base">\n'
        '    <inertial>\n      <origin xyz="0 0 0.015"/>\n      <mass value="0.3"/>\n'
        '      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0015"/>\n    </inertial>\n'
        '    <visual>\n      <geometry><mesh filename="bowl.obj" scale="1 1 1"/></geometry>\n'
        '      <material name="bowl"><color rgba="0.9 0.9 0.9 1"/></material>\n    </visual>\n'
        + "".join(parts)
        + "  </link>\n</robot>\n"
    )


# -- the cabinet with a drawer --------------------------------------------------------------------
# The cabinet's front faces -x (towards the robot when it stands in front of it); the drawer slides out
# along -x on the prismatic joint "drawer_slide" (0 closed, TRAVEL_M open); its handle is the link "handle".
DEPTH_M, WIDTH_M, HEIGHT_M_CAB = 0.25, 0.30, 0.155
SLAB_M = 0.015
DRAWER_DEPTH_M, DRAWER_WIDTH_M, DRAWER_HEIGHT_M = 0.22, 0.26, 0.095
DRAWER_WALL_M = 0.01
DRAWER_LIFT_M = 0.017
"""The drawer's bottom above the cabinet's [m] (it rides on the bottom slab)."""
TRAVEL_M = 0.18
HANDLE_M = (0.07, 0.02, 0.03)
"""The handle: a bar standing out 7 cm from the drawer's front, 2 cm wide (the fingers close across it near its end,
the hand clear of the cabinet's front)."""


def _link_box(xyz: tuple[float, float, float], size: tuple[float, float, float], rgba: str) -> str:
    x, y, z = (f"{v:.4f}" for v in xyz)
    sx, sy, sz = (f"{v:.4f}" for v in size)
    geometry = f'<geometry><box size="{sx} {sy} {sz}"/></geometry>'
    return (
        f'    <visual>\n      <origin xyz="{x} {y} {z}"/>\n      {geometry}\n'
        f'      <material name="{"c" + rgba.replace(" ", "_")}"><color rgba="{rgba}"/></material>\n    </visual>\n'
        f'    <collision>\n      <origin xyz="{x} {y} {z}"/>\n      {geometry}\n    </collision>\n'
    )


def _inertial(mass: float, xyz: tuple[float, float, float]) -> str:
    x, y, z = (f"{v:.4f}" for v in xyz)
    return (
        f'    <inertial>\n      <origin xyz="{x} {y} {z}"/>\n      <mass value="{mass}"/>\n'
        '      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>\n    </inertial>\n'
    )


def cabinet_urdf() -> str:
    """A cabinet (carcass open at the front) with a drawer on a prismatic joint and a block for a handle."""
    d, w, h, t = DEPTH_M, WIDTH_M, HEIGHT_M_CAB, SLAB_M
    wood = "0.62 0.45 0.30 1"
    carcass = "".join(
        _link_box(xyz, size, wood)
        for xyz, size in (
            ((0.0, 0.0, t / 2), (d, w, t)),  # bottom
            ((0.0, 0.0, h - t / 2), (d, w, t)),  # top
            ((0.0, w / 2 - t / 2, h / 2), (d, t, h)),  # left side (+y)
            ((0.0, -w / 2 + t / 2, h / 2), (d, t, h)),  # right side
            ((d / 2 - t / 2, 0.0, h / 2), (t, w, h)),  # back (+x)
        )
    )
    dd, dw, dh, dt = DRAWER_DEPTH_M, DRAWER_WIDTH_M, DRAWER_HEIGHT_M, DRAWER_WALL_M
    front_x = -d / 2 + dt / 2  # the drawer's front panel, flush with the carcass front when closed
    cx = front_x + dd / 2 - dt / 2  # the drawer's middle along x
    panel = "0.85 0.80 0.70 1"
    drawer = "".join(
        _link_box(xyz, size, panel)
        for xyz, size in (
            ((cx, 0.0, dt / 2), (dd, dw, dt)),  # floor
            ((front_x, 0.0, dh / 2), (dt, dw, dh)),  # front panel
            ((front_x + dd - dt, 0.0, dh / 2), (dt, dw, dh)),  # back
            ((cx, dw / 2 - dt / 2, dh / 2), (dd, dt, dh)),  # sides
            ((cx, -dw / 2 + dt / 2, dh / 2), (dd, dt, dh)),
        )
    )
    hx, hy, hz = HANDLE_M
    handle = _link_box((-hx / 2, 0.0, 0.0), (hx, hy, hz), "0.25 0.25 0.28 1")
    return (
        '<?xml version="1.0"?>\n<!-- A cabinet with a sliding drawer, made by tools/make_models.py: the front faces -x;'
        f" the drawer slides out along -x on 'drawer_slide' (0 to {TRAVEL_M} m); its handle is the link 'handle'. -->\n"
        '<robot name="cabinet">\n'
        '  <link name="carcass">\n' + _inertial(5.0, (0.0, 0.0, h / 2)) + carcass + "  </link>\n"
        '  <link name="drawer">\n' + _inertial(0.5, (cx, 0.0, dh / 2)) + drawer + "  </link>\n"
        '  <link name="handle">\n' + _inertial(0.05, (-hx / 2, 0.0, 0.0)) + handle + "  </link>\n"
        '  <joint name="drawer_slide" type="prismatic">\n    <parent link="carcass"/>\n    <child link="drawer"/>\n'
        f'    <origin xyz="0 0 {t + DRAWER_LIFT_M - t:.4f}"/>\n    <axis xyz="-1 0 0"/>\n'
        f'    <limit lower="0" upper="{TRAVEL_M}" effort="100" velocity="0.5"/>\n'
        '    <dynamics damping="2.0" friction="0.5"/>\n  </joint>\n'
        '  <joint name="handle_mount" type="fixed">\n    <parent link="drawer"/>\n    <child link="handle"/>\n'
        f'    <origin xyz="{front_x - dt / 2:.4f} 0 {dh * 0.6:.4f}"/>\n  </joint>\n'
        "</robot>\n"
    )


def main() -> int:
    MODELS.mkdir(parents=True, exist_ok=True)
    for name, text in (("bowl.obj", bowl_obj()), ("bowl.urdf", bowl_urdf()), ("cabinet.urdf", cabinet_urdf())):
        (MODELS / name).write_text(text, encoding="utf-8")
        print(f"wrote {MODELS / name} ({len(text)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
