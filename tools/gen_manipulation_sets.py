"""Generate the manipulation sets under models/manipulation/ from object geometry.

Deterministic: the same scene gives byte-identical files. Run from the
checkout: ``python tools/gen_manipulation_sets.py`` (``--check`` exits 1 if
the files on disk differ from what would be generated).

Grasps of a box: top-down grasps with the fingers closing across each pair of
opposite vertical faces (four hand yaws), then side grasps from each vertical
face. Places: a grid of object poses on each supporting surface (the tray's
floor inside its walls, the table top), centre first, two yaws each.

The impact_nut scene (models/scenes/impact_nut.xml), all from its MJCF:

- impact/power_grasp.json: the barrel, clear of the handle and the nose, from
  eight directions around its axis (pads closing across it, the trigger
  finger retracted): T_impact_site.
- impact/tool_use_grasp.json: the handle from its back, the grasp site on the
  handle's centre line at the trigger's height, so that the trigger lies
  under the trigger finger; the hand upright or turned over. Its
  ``trigger_finger`` gives the finger's travel [m] at which its pad touches
  the trigger, presses it to the motor's switch point, and presses it fully
  (with 2 mm to spare for the finger servo's force), and 5 mm short of it.
- impact/place.json: the driver standing upright (its resting-pose class
  ``upright``, from the scene's declaration) on the table: T_table_impact.
- impact/remove_nut.json: T_nut_socket, the socket's seat site against the
  nut's outer face (socket z against the nut's axis), twelve rolls about the
  axis (the hex repeats every 60 degrees; ``symmetry`` says so), handle down
  first; ``approach`` is the pre-pose distance along the axis and ``press``
  how far past the face to command the seat so that the float engages.
- nut/pinch_grasp.json: the nut lying on a face (approach along its axis,
  closing across flats) and lying on a flat (approach onto the opposite
  flat, closing along its axis), the fingertips 6 mm clear of the support;
  each candidate's ``grip`` is the grip servo target [m] that squeezes it
  gently (closed fully, the pads tip the nut out).
- nut/place.json: the nut lying on either face, in the tray.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "models" / "scenes" / "tabletop.xml"
IMPACT_SCENE = ROOT / "models" / "scenes" / "impact_nut.xml"
PAD_REACH = 0.02  # [m] the finger pads end this far past the grasp site along the approach
PAD_FACE_RETRACTED = 0.054  # [m] the trigger finger's pad face, retracted, is this far short of the site
TIP_CLEARANCE = 0.006  # [m] fingertips above the support in a pinch
SOCKET_APPROACH = 0.04  # [m]
SOCKET_PRESS = 0.004  # [m]
SQUEEZE = 0.003  # [m] a pinch's grip target inside the faces it closes on
OUT = ROOT / "models" / "manipulation"
PREGRASP = 0.10  # [m]
TOP_GRASP_HEIGHT = 0.01  # [m] tool site above the box centre in a top grasp
LIFT = 0.15  # [m]
PLACE_CLEARANCE = 0.004  # [m] object released this high above the surface
PLACE_APPROACH = 0.10  # [m]
RETREAT = 0.10  # [m]


def site_frame(approach: np.ndarray, closing: np.ndarray) -> np.ndarray:
    """Rotation whose z is the approach direction and y the closing direction."""
    z = approach / np.linalg.norm(approach)
    y = closing - z * (closing @ z)
    y /= np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def T(rot: np.ndarray, pos) -> list[list[float]]:
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = rot, pos
    return np.round(M, 9).tolist()


def box_grasps(half: np.ndarray) -> list[dict]:
    out = []
    down = np.array([0.0, 0.0, -1.0])
    for k in range(4):
        yaw = k * np.pi / 2
        closing = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        # 1 cm above the centre: the fingertips stay 15 mm clear of the support under estimation noise
        out.append({"id": f"top_{k * 90}", "rank": len(out), "T": T(site_frame(down, closing), [0, 0, TOP_GRASP_HEIGHT]),
                    "approach": PREGRASP, "lift": LIFT})
    for k in range(4):
        yaw = k * np.pi / 2
        approach = -np.array([np.cos(yaw), np.sin(yaw), 0.0])
        out.append({"id": f"side_{k * 90}", "rank": len(out), "T": T(site_frame(approach, np.cross([0, 0, 1.0], approach)), [0, 0, 0.004]),
                    "approach": PREGRASP, "lift": LIFT})
    return out


HANDOVER_POINTS = [(x, 0.0, z) for x in (0.48, 0.56) for z in (0.95, 1.05)]  # [m] in front of the torso, between the hands
HANDOVER_APPROACH = 0.08  # [m] the receiving hand's pre-pose back along its approach
HANDOVER_RETREAT = 0.10  # [m] each hand's retreat once the object changed hands


def handover_set(half: np.ndarray) -> list[dict]:
    """Two-hand set: where the object is handed over (T_world_object, upright, four yaws) and how the
    receiving hand takes it there (``receiver``: T_object_site, one of the box grasps). Which pairs
    suit the giving hand's grasp is decided when it is known (Gr)."""
    out = []
    for x, y, z in HANDOVER_POINTS:
        for k in range(4):
            yaw = k * np.pi / 2
            c, s = np.cos(yaw), np.sin(yaw)
            rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
            for g in box_grasps(half):
                out.append({"id": f"at_{x:.2f}_{y:.2f}_{z:.2f}_yaw{k * 90}/{g['id']}", "rank": len(out),
                            "T": T(rot, [x, y, z]), "receiver": g["T"],
                            "approach": HANDOVER_APPROACH, "lift": HANDOVER_RETREAT})
    return out


def surface_grid(half_extent: np.ndarray, object_half_height: float, step: float) -> list[dict]:
    nx = int(half_extent[0] // step)
    ny = int(half_extent[1] // step)
    cells = [(i * step, j * step) for i in range(-nx, nx + 1) for j in range(-ny, ny + 1)]
    cells.sort(key=lambda c: (round(c[0] ** 2 + c[1] ** 2, 9), c))
    out = []
    for x, y in cells:
        for yaw in (0.0, np.pi / 2):
            c, s = np.cos(yaw), np.sin(yaw)
            rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
            out.append({"id": f"at_{x:+.3f}_{y:+.3f}_yaw{int(round(np.degrees(yaw)))}", "rank": len(out),
                        "T": T(rot, [x, y, object_half_height + PLACE_CLEARANCE]),
                        "approach": PLACE_APPROACH, "lift": RETREAT})
    return out


def generate() -> dict[Path, str]:
    m = mujoco.MjModel.from_xml_path(str(SCENE))
    block = m.geom("block")
    assert block.type[0] == mujoco.mjtGeom.mjGEOM_BOX
    half = block.size.copy()
    files: dict[Path, dict] = {}
    files[OUT / "block" / "power_grasp.json"] = {
        "object": "block", "behaviour": "power_grasp", "generator": "tools/gen_manipulation_sets.py",
        "candidates": box_grasps(half),
    }
    files[OUT / "block" / "handover.json"] = {
        "object": "block", "behaviour": "handover", "generator": "tools/gen_manipulation_sets.py",
        "candidates": handover_set(half),
    }
    floor, wall = m.geom("tray_floor"), m.geom("tray_wall_px")
    inner = floor.size[:2] - 2 * wall.size[0] - half[:2] - 0.01  # room for the block's centre
    table = m.geom("table")
    files[OUT / "block" / "place.json"] = {
        "object": "block", "behaviour": "place", "generator": "tools/gen_manipulation_sets.py",
        "surfaces": {
            # frames: the tray's floor top (site tray_surface), the table's top centre
            "tray": surface_grid(np.maximum(inner, 0.0), half[2], 0.03),
            "table": surface_grid(table.size[:2] - 0.15, half[2], 0.1),
        },
    }
    files.update(impact_sets())
    return {p: json.dumps(d, indent=1, sort_keys=True) + "\n" for p, d in files.items()}


def _geom_T(m: mujoco.MjModel, d: mujoco.MjData, body: str, name: str, kind: str = "geom") -> np.ndarray:
    """Pose of a geom or site in the frame of ``body`` (all joints at qpos0)."""
    b = m.body(body).id
    T_b = np.eye(4)
    T_b[:3, :3], T_b[:3, 3] = d.xmat[b].reshape(3, 3), d.xpos[b]
    i = (m.geom if kind == "geom" else m.site)(name).id
    xmat, xpos = (d.geom_xmat, d.geom_xpos) if kind == "geom" else (d.site_xmat, d.site_xpos)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = xmat[i].reshape(3, 3), xpos[i]
    return np.linalg.inv(T_b) @ T


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])}[axis]


def _header(obj: str, behaviour: str) -> dict:
    return {"object": obj, "behaviour": behaviour, "generator": "tools/gen_manipulation_sets.py"}


def impact_sets() -> dict[Path, dict]:
    m = mujoco.MjModel.from_xml_path(str(IMPACT_SCENE))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    files: dict[Path, dict] = {}
    # power grasps of the barrel: axis along the body's x
    barrel, handle, nose = m.geom("impact/barrel"), m.geom("impact/handle"), m.geom("impact/nose")
    radius = float(barrel.size[0])
    handle_front = float(handle.pos[0] + handle.size[0])
    nose_back = float(_geom_T(m, d, "impact", "impact/nose")[0, 3] - nose.size[1])
    pad_half_width = float(m.geom("left/pad_a").size[0])
    xs = [x for x in np.arange(0.0, 0.1, 0.03) if x - pad_half_width > handle_front + 0.01 and x + pad_half_width < nose_back - 0.005]
    grasps = []
    for phi_deg in (0, 45, 315, 90, 270, 135, 225, 180):  # from above (handle down) first
        phi = np.radians(phi_deg)
        approach = -np.array([0.0, -np.sin(phi), np.cos(phi)])  # towards the axis from direction phi about x
        closing = np.cross([1.0, 0.0, 0.0], approach)
        for x in sorted(xs, key=lambda v: (abs(v - 0.03), v)):
            pos = np.array([x, 0.0, 0.0]) - 0.01 * approach  # the site 1 cm short of the axis
            grasps.append({"id": f"barrel_x{int(round(x * 1000)):03d}_a{phi_deg:03d}", "rank": len(grasps),
                           "T": T(site_frame(approach, closing), pos), "approach": PREGRASP, "lift": LIFT})
    files[OUT / "impact" / "power_grasp.json"] = {**_header("impact", "power_grasp"), "barrel_radius": radius, "candidates": grasps}
    # tool-use grasps: the handle from its back, the site at the trigger's height on the handle's centre line
    T_handle = _geom_T(m, d, "impact", "impact/handle")
    T_trigger = _geom_T(m, d, "impact", "impact/trigger", kind="site")  # on the trigger's back face, z into the handle
    approach = T_trigger[:3, 2]
    closing = np.array([0.0, 1.0, 0.0])
    centre = T_handle[:3, 3].copy()
    centre[2] = T_trigger[2, 3]
    tool_use = []
    for name, flip in (("handle_back", 1.0), ("handle_back_turned", -1.0)):
        tool_use.append({"id": name, "rank": len(tool_use), "T": T(site_frame(approach, flip * closing), centre),
                         "approach": 0.08, "lift": LIFT})
    trigger_gap = float((centre - T_trigger[:3, 3]) @ approach)  # trigger face short of the site
    touch = PAD_FACE_RETRACTED - trigger_gap
    jt = m.joint("impact/trigger")
    travel, on = float(jt.range[1]), float(m.numeric("arms_bt:trigger:impact").data[0])
    spring_full = float(jt.stiffness[0] * (travel - m.qpos_spring[jt.qposadr[0]]))  # [N] the spring at full travel
    finger_kp = float(m.actuator("left/trigger").gainprm[0])  # the finger servo lags by force / kp
    files[OUT / "impact" / "tool_use_grasp.json"] = {
        **_header("impact", "tool_use_grasp"),
        "trigger_finger": {"clear_5mm": round(touch - 0.005, 6), "touch": round(touch, 6), "on": round(touch + on, 6),
                           "press": round(touch + travel + spring_full / finger_kp + 0.002, 6)},
        "candidates": tool_use,
    }
    # places: upright on the table
    decl = load_pose_classes()
    qw, qx, qy, qz, z_world = decl["upright"]
    R0 = np.empty(9)
    mujoco.mju_quat2Mat(R0, np.array([qw, qx, qy, qz]))
    table_top = float(d.site_xpos[m.site("table_surface").id][2])
    places = []
    # where the right hand reaches both the tool-use grasp and, holding it so, the nut (a sweep of W_model
    # over table positions and yaws): in front of the right shoulder, short of the fixture's catch
    cells = [(x, y) for x in (-0.11, -0.05) for y in (-0.42, -0.36, -0.3)]
    cells.sort(key=lambda c: (round((c[0] + 0.07) ** 2 + (c[1] + 0.36) ** 2, 9), c))
    for x, y in cells:
        for yaw in (0.3, 0.5, 0.7, -0.9):
            rot = _rot("z", yaw) @ R0.reshape(3, 3)
            places.append({"id": f"upright_at_{x:+.3f}_{y:+.3f}_yaw{int(round(np.degrees(yaw))):+d}", "rank": len(places),
                           "T": T(rot, [x, y, z_world - table_top + PLACE_CLEARANCE]), "approach": PLACE_APPROACH, "lift": RETREAT})
    files[OUT / "impact" / "place.json"] = {**_header("impact", "place"), "surfaces": {"table": places}}
    # socket onto the nut: T_nut_socket (the seat site), the socket's z against the nut's
    T_face = _geom_T(m, d, "nut", "nut", kind="site")
    flip = np.diag([1.0, -1.0, -1.0])
    sockets = []
    for roll_deg in sorted(range(0, 360, 30), key=lambda r: (abs(r - 180), r)):
        rot = T_face[:3, :3] @ flip @ _rot("z", np.radians(roll_deg))
        sockets.append({"id": f"roll{roll_deg:03d}", "rank": len(sockets), "T": T(rot, T_face[:3, 3]),
                        "approach": SOCKET_APPROACH, "lift": SOCKET_APPROACH})
    files[OUT / "impact" / "remove_nut.json"] = {
        **_header("impact", "remove_nut"), "secondary": "nut", "frame": "T_nut_socket (site impact/socket on the nut)",
        "symmetry": {"axis": "z", "order": 6}, "press": SOCKET_PRESS, "candidates": sockets,
    }
    # the nut: pinch grasps and places
    walls = [m.geom(f"nut_{k}") for k in range(6)]
    apothem = float(np.hypot(*walls[0].pos[:2]) + walls[0].size[0])
    half_thick = float(walls[0].size[2])
    pinches = []
    for face, sign in (("face_up", 1.0), ("face_down", -1.0)):  # lying on a face: approach along -+z
        approach = np.array([0.0, 0.0, -sign])
        depth = half_thick - TIP_CLEARANCE - PAD_REACH  # site along the approach from the centre (negative: short of it)
        for k in range(0, 12, 2):  # across each pair of flats, the hand either way round (the wrist's other solution)
            closing = np.array([np.cos(k * np.pi / 6), np.sin(k * np.pi / 6), 0.0])
            pinches.append({"id": f"{face}_flats{k * 30:03d}", "rank": len(pinches), "grip": round(apothem - SQUEEZE, 6),
                            "T": T(site_frame(approach, closing), depth * approach), "approach": PREGRASP, "lift": LIFT})
    for k in range(6):  # lying on a flat: approach onto the opposite flat, closing along the axis
        n = np.array([np.cos(k * np.pi / 3), np.sin(k * np.pi / 3), 0.0])
        approach = -n
        depth = apothem - TIP_CLEARANCE - PAD_REACH
        pinches.append({"id": f"on_flat_{k * 60:03d}", "rank": len(pinches), "grip": round(half_thick - SQUEEZE, 6),
                        "T": T(site_frame(approach, np.array([0.0, 0.0, 1.0])), depth * approach), "approach": PREGRASP, "lift": LIFT})
    # each pinch's "grip": a gentle squeeze, the grip servo's target SQUEEZE inside the faces it closes on
    # (about 12 N with kp 4000); closed fully (60 N) the pads, reaching only the nut's upper half, tip it out
    files[OUT / "nut" / "pinch_grasp.json"] = {**_header("nut", "pinch_grasp"), "apothem": apothem, "half_thickness": half_thick,
                                               "candidates": pinches}
    floor, wall = m.geom("tray_floor"), m.geom("tray_wall_px")
    inner = floor.size[:2] - 2 * wall.size[0] - apothem / np.cos(np.pi / 6) - 0.01
    # lying on either face: the freed nut comes to rest face down or face up, and a pinch from above keeps it so
    up = surface_grid(np.maximum(inner, 0.0), half_thick, 0.03)
    flip = np.diag([1.0, -1.0, -1.0])
    down = [{**c, "id": c["id"] + "_face_down", "rank": len(up) + i, "T": T(np.array(c["T"])[:3, :3] @ flip, np.array(c["T"])[:3, 3])}
            for i, c in enumerate(up)]
    places = sorted(up + down, key=lambda c: (c["T"][0][3] ** 2 + c["T"][1][3] ** 2, c["rank"]))
    places = [{**c, "rank": i} for i, c in enumerate(places)]
    files[OUT / "nut" / "place.json"] = {**_header("nut", "place"), "surfaces": {"tray": places}}
    return files


def load_pose_classes() -> dict[str, list[float]]:
    sys.path.insert(0, str(ROOT))
    from arms_bt.scene.declaration import load_declaration

    return {c.name: [*c.quat, c.z] for c in load_declaration(IMPACT_SCENE).pose_classes["impact"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the files on disk are stale")
    args = ap.parse_args()
    stale = 0
    for path, text in generate().items():
        if args.check:
            if not path.is_file() or path.read_text() != text:
                print(f"stale: {path.relative_to(ROOT)}")
                stale += 1
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"wrote {path.relative_to(ROOT)}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
