#!/usr/bin/env python3
"""Writes the study scenes (cove, bright-room, ceiling-lamp, caustic) as glTF 2.0 files
next to this script. Deterministic: same output bytes on every run.

Licence: CC0 1.0 (public domain dedication); own work, written for pathregen.

Conventions (both pathregen and the Mitsuba converter treat these as exact Lambert):
  * every material: metallicFactor 0, roughnessFactor 1, KHR_materials_specular
    specularFactor 0, doubleSided false (the back of every surface is black);
  * emitters are one-sided quads (emissiveFactor, times KHR_materials_emissive_strength
    when the radiance exceeds 1), emitting on the side of their normal;
  * every face is a flat quad (two triangles, counter-clockwise seen from the front),
    with per-vertex NORMALs equal to the geometric normal; rooms face inwards, boxes
    outwards; units are metres, +Y up;
  * one perspective camera, aspectRatio 1, looking down its local -Z.

usage: python3 make_scenes.py        (needs only numpy)
"""
import base64
import json
import math
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


# ----------------------------------------------------------------------------
# geometry helpers: a "face" is (origin, u, v): the quad origin, origin+u, origin+u+v,
# origin+v, front side = direction of cross(u, v).
# ----------------------------------------------------------------------------
def face(o, u, v):
    return (np.asarray(o, float), np.asarray(u, float), np.asarray(v, float))


def box_faces(lo, hi, inward=False, skip=()):
    """The six faces of an axis-aligned box; outward normals (inward=True: a room).
    skip: names among -x +x -y +y -z +z to leave out."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
    X, Y, Z = np.array([dx, 0, 0]), np.array([0, dy, 0]), np.array([0, 0, dz])
    # outward-facing: cross(u, v) points out of the box
    faces = {
        "-x": face((x0, y0, z0), Z, Y),
        "+x": face((x1, y0, z0), Y, Z),
        "-y": face((x0, y0, z0), X, Z),
        "+y": face((x0, y1, z0), Z, X),
        "-z": face((x0, y0, z0), Y, X),
        "+z": face((x0, y0, z1), X, Y),
    }
    out = {}
    for k, (o, u, v) in faces.items():
        if k in skip:
            continue
        out[k] = (o, v, u) if inward else (o, u, v)   # swapping u, v flips the normal
    return out


def rotated_box_faces(center_xz, size, height, angle_deg, y0=0.0):
    """A box standing on y=y0, rotated about +Y by angle_deg, outward normals."""
    sx, sz = size
    f = box_faces((-sx / 2, y0, -sz / 2), (sx / 2, y0 + height, sz / 2))
    a = math.radians(angle_deg)
    R = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    c = np.array([center_xz[0], 0.0, center_xz[1]])
    return {k: (R @ o + c, R @ u, R @ v) for k, (o, u, v) in f.items()}


def clean(a):
    a = np.asarray(a, float)
    a = np.where(np.abs(a) < 1e-12, 0.0, a)
    return a


def mesh_arrays(faces):
    pos, nrm, idx = [], [], []
    for o, u, v in faces:
        n = np.cross(u, v)
        n /= np.linalg.norm(n)
        b = len(pos)
        pos += [o, o + u, o + u + v, o + v]
        nrm += [n] * 4
        idx += [b, b + 1, b + 2, b + 2, b + 3, b]
    return clean(pos), clean(nrm), np.array(idx, np.uint32)


# ----------------------------------------------------------------------------
# camera
# ----------------------------------------------------------------------------
def look_at_quaternion(eye, target, up=(0.0, 1.0, 0.0)):
    f = np.asarray(target, float) - np.asarray(eye, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    R = np.stack([r, u, -f], axis=1)   # columns: camera +X, +Y, +Z in world space
    t = np.trace(R)
    if t > 0:
        s = 0.5 / math.sqrt(t + 1.0)
        w = 0.25 / s
        x = (R[2, 1] - R[1, 2]) * s
        y = (R[0, 2] - R[2, 0]) * s
        z = (R[1, 0] - R[0, 1]) * s
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        w = (R[k, j] - R[j, k]) / s
        x, y, z = q
    q = np.array([x, y, z, w])
    q /= np.linalg.norm(q)
    return [round(float(c), 9) for c in q]


# ----------------------------------------------------------------------------
# glTF writer
# ----------------------------------------------------------------------------
def write_gltf(path, objects, materials, camera):
    """objects: [(name, material_name, [faces] or ("mesh", positions, normals, indices))];
    materials: {name: (albedo_rgb, emission_rgb|None) or a glTF material dict};
    camera: dict(eye, target, yfov_deg)."""
    blob = bytearray()
    views, accessors, meshes, nodes, mats = [], [], [], [], []
    mat_index = {}

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        blob.extend(data)
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(data), "target": target})
        return len(views) - 1

    def material(name):
        if name in mat_index:
            return mat_index[name]
        if isinstance(materials[name], dict):
            mats.append(dict(name=name, **materials[name]))
            mat_index[name] = len(mats) - 1
            return mat_index[name]
        albedo, emit = materials[name]
        m = {"name": name,
             "pbrMetallicRoughness": {"baseColorFactor": [float(c) for c in albedo] + [1.0],
                                      "metallicFactor": 0.0, "roughnessFactor": 1.0},
             "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}
        if emit is not None:
            s = max(emit)
            if s > 1.0:
                m["emissiveFactor"] = [float(c) / s for c in emit]
                m["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": float(s)}
            else:
                m["emissiveFactor"] = [float(c) for c in emit]
        mats.append(m)
        mat_index[name] = len(mats) - 1
        return mat_index[name]

    ntri = 0
    for name, mat, faces in objects:
        p, n, f = faces[1:] if isinstance(faces, tuple) else mesh_arrays(faces)
        ntri += len(f) // 3
        pv = add_view(p.astype("<f4").tobytes(), 34962)
        accessors.append({"bufferView": pv, "componentType": 5126, "count": len(p), "type": "VEC3",
                          "min": p.min(0).astype(np.float32).tolist(),
                          "max": p.max(0).astype(np.float32).tolist()})
        nv = add_view(n.astype("<f4").tobytes(), 34962)
        accessors.append({"bufferView": nv, "componentType": 5126, "count": len(n), "type": "VEC3"})
        iv = add_view(f.astype("<u4").tobytes(), 34963)
        accessors.append({"bufferView": iv, "componentType": 5125, "count": int(f.size), "type": "SCALAR"})
        meshes.append({"name": name, "primitives": [{
            "attributes": {"POSITION": len(accessors) - 3, "NORMAL": len(accessors) - 2},
            "indices": len(accessors) - 1, "material": material(mat)}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})
    nodes.append({"name": "camera", "camera": 0,
                  "translation": [float(c) for c in camera["eye"]],
                  "rotation": look_at_quaternion(camera["eye"], camera["target"])})
    ext_used = sorted({e for m in mats for e in m.get("extensions", {})})
    doc = {
        "asset": {"version": "2.0", "generator": "pathregen scenes/study/make_scenes.py",
                  "copyright": "CC0 1.0 (public domain), pathregen contributors"},
        "extensionsUsed": ext_used,
        "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes, "meshes": meshes, "materials": mats,
        "cameras": [{"type": "perspective", "perspective": {
            "yfov": round(math.radians(camera["yfov_deg"]), 9), "aspectRatio": 1.0,
            "znear": 0.01, "zfar": 100.0}}],
        "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }
    with open(path, "w", newline="\n") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    return ntri


# ----------------------------------------------------------------------------
# scene 1: cove -- a 6 x 3 x 6 m room; along the back wall (z = -3) an L-shaped cove
# (a shelf 0.6 m deep at 2.0 m with a lip rising 0.25 m at its front edge) hides a
# 1.5 x 0.2 m light strip lying on the shelf, facing up. The camera (1.4 m high, below the
# shelf) never sees the light; only the ceiling within ~1.5 m of the cove, the wall above
# the shelf and the cove's inner faces are lit directly; the rest of the room (floor,
# side and front walls, most of the ceiling, the block) only indirectly.
# ----------------------------------------------------------------------------
def cove(shelf=2.0, lip=0.25, depth=0.6, light_len=1.5, light_w=0.2, light_z=None, radiance=None):
    W, H, D = 3.0, 3.0, 3.0          # half-width x, height y, half-depth z
    ys, yb, yl = shelf, shelf - 0.05, shelf + lip   # shelf top, shelf bottom, lip top
    zf = -D + depth                  # lip front face
    zl = zf - 0.05                   # lip inner face (the lip is 5 cm thick)
    room = box_faces((-W, 0, -D), (W, H, D), inward=True)
    X = np.array([2 * W, 0, 0])
    # L profile extruded along x (end caps and the face against the back wall omitted:
    # they lie in the side/back walls)
    cove_faces = [
        face((-W, yb, -D), X, [0, 0, zf + D]),          # shelf underside, normal -y
        face((-W, yb, zf), X, [0, yl - yb, 0]),         # lip front, normal +z
        face((-W, yl, zl), [0, 0, zf - zl], X),         # lip top, normal +y
        face((-W, ys, zl), [0, yl - ys, 0], X),         # lip inner, normal -z
        face((-W, ys, -D), [0, 0, zl + D], X),          # shelf top, normal +y
    ]
    lc = (-D + zl) / 2 if light_z is None else light_z   # centre of the channel by default
    lx, lz0, lz1 = light_len / 2, lc - light_w / 2, lc + light_w / 2
    light = [face((-lx, ys + 0.002, lz0), [0, 0, lz1 - lz0], [2 * lx, 0, 0])]   # normal +y
    block = rotated_box_faces((1.2, 0.3), (1.0, 1.0), 0.8, 25.0)
    objects = [
        ("floor", "floor", [room["-y"]]),
        ("ceiling", "ceiling", [room["+y"]]),
        ("walls", "wall", [room["-x"], room["+x"], room["-z"], room["+z"]]),
        ("cove", "cove", cove_faces),
        ("block", "block", list(block.values())),
        ("cove-light", "light", light),
    ]
    L = COVE_RADIANCE if radiance is None else radiance
    materials = {
        "floor": ((0.55, 0.45, 0.35), None),
        "ceiling": ((0.8, 0.8, 0.8), None),
        "wall": ((0.75, 0.72, 0.68), None),
        "cove": ((0.75, 0.75, 0.75), None),
        "block": ((0.35, 0.5, 0.7), None),
        "light": ((0.8, 0.8, 0.8), (L, L * 0.9, L * 0.75)),
    }
    camera = dict(eye=(-0.4, 1.4, 2.8), target=(0.2, 1.75, -3.0), yfov_deg=65.0)
    return objects, materials, camera


COVE_RADIANCE = 60.0


# ----------------------------------------------------------------------------
# scene 2: bright-room -- a 4 x 2.8 x 5 m room, every albedo in [0.9, 0.95], one
# 0.4 x 0.4 m light set flush into the ceiling (the ceiling is tiled around it), a
# bright box on the floor. Long paths: ~1/(1 - 0.93) bounces on average.
# ----------------------------------------------------------------------------
def bright_room():
    W, H, D = 2.0, 2.8, 2.5
    room = box_faces((-W, 0, -D), (W, H, D), inward=True, skip=("+y",))
    a0, a1 = 0.2, 0.6          # light x range
    b0, b1 = -0.6, -0.2        # light z range

    def ceil(x0, x1, z0, z1):   # downward-facing ceiling tile at y = H
        return face((x0, H, z0), [x1 - x0, 0, 0], [0, 0, z1 - z0])

    ceiling = [ceil(-W, a0, -D, D), ceil(a1, W, -D, D), ceil(a0, a1, -D, b0), ceil(a0, a1, b1, D)]
    light = [ceil(a0, a1, b0, b1)]
    block = rotated_box_faces((-0.7, -0.9), (0.8, 0.8), 0.9, -20.0)
    objects = [
        ("floor", "floor", [room["-y"]]),
        ("ceiling", "ceiling", ceiling),
        ("walls", "wall", [room["+x"], room["-z"], room["+z"]]),
        ("tinted-wall", "tinted-wall", [room["-x"]]),
        ("block", "block", list(block.values())),
        ("ceiling-light", "light", light),
    ]
    materials = {
        "floor": ((0.91, 0.90, 0.90), None),
        "ceiling": ((0.92, 0.92, 0.92), None),
        "wall": ((0.92, 0.91, 0.90), None),
        "tinted-wall": ((0.90, 0.92, 0.94), None),
        "block": ((0.94, 0.91, 0.90), None),
        "light": ((0.92, 0.92, 0.92), (BRIGHT_RADIANCE, BRIGHT_RADIANCE, BRIGHT_RADIANCE * 0.9)),
    }
    camera = dict(eye=(1.6, 1.5, 2.2), target=(-0.6, 1.1, -1.5), yfov_deg=65.0)
    return objects, materials, camera


BRIGHT_RADIANCE = 20.0


# ----------------------------------------------------------------------------
# scene 3: ceiling-lamp -- a 5 x 3 x 5 m room, a 0.4 x 0.4 m one-sided lamp hanging
# 0.3 m under the ceiling facing down (its back, towards the ceiling, is black, so the
# ceiling above is lit only indirectly), moderate albedos, two boxes on the floor.
# The camera sees the lamp from below.
# ----------------------------------------------------------------------------
def ceiling_lamp():
    W, H, D = 2.5, 3.0, 2.5
    room = box_faces((-W, 0, -D), (W, H, D), inward=True)
    hl, yl = 0.2, H - 0.3
    lamp = [face((-hl, yl, -hl - 0.3), [2 * hl, 0, 0], [0, 0, 2 * hl])]   # normal -y
    box1 = rotated_box_faces((-0.9, -0.8), (0.9, 0.9), 0.9, 20.0)
    box2 = rotated_box_faces((0.9, -0.3), (0.6, 0.6), 1.5, -15.0)
    objects = [
        ("floor", "floor", [room["-y"]]),
        ("ceiling", "ceiling", [room["+y"]]),
        ("walls", "wall", [room["-z"], room["+z"]]),
        ("left-wall", "left-wall", [room["-x"]]),
        ("right-wall", "right-wall", [room["+x"]]),
        ("box-low", "box-low", list(box1.values())),
        ("box-tall", "box-tall", list(box2.values())),
        ("lamp", "lamp", lamp),
    ]
    materials = {
        "floor": ((0.6, 0.55, 0.5), None),
        "ceiling": ((0.8, 0.8, 0.8), None),
        "wall": ((0.7, 0.7, 0.7), None),
        "left-wall": ((0.75, 0.55, 0.5), None),
        "right-wall": ((0.5, 0.7, 0.55), None),
        "box-low": ((0.7, 0.7, 0.6), None),
        "box-tall": ((0.6, 0.65, 0.75), None),
        "lamp": ((0.8, 0.8, 0.8), (LAMP_RADIANCE, LAMP_RADIANCE * 0.92, LAMP_RADIANCE * 0.8)),
    }
    camera = dict(eye=(0.3, 1.4, 2.3), target=(-0.1, 1.5, -2.5), yfov_deg=70.0)
    return objects, materials, camera


LAMP_RADIANCE = 40.0

# ----------------------------------------------------------------------------
# scene 4: caustic -- a 4 x 3 x 4 m room lit by a 0.3 x 0.3 m light under the ceiling,
# facing down; a smooth solid glass sphere (r 0.35 m, ior 1.5, KHR_materials_volume)
# floats with its centre 0.7 m above the floor, where it focuses the light into a bright
# spot about 9 cm wide (a ball lens: f = n r / (2 (n - 1)) from its centre). The light
# reaches that spot only through two refractions: light sampling cannot find it, and
# path tracing finds it only when a BSDF sample from the floor happens to refract to the
# light (an LSSDE path).
# ----------------------------------------------------------------------------
def uv_sphere(centre, radius, rings=32, segments=64):
    """Outward-wound UV sphere with smooth per-vertex normals."""
    pos, nrm = [], []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segments + 1):
            ph = 2 * math.pi * j / segments
            n = np.array([math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)])
            pos.append(np.asarray(centre, float) + radius * n)
            nrm.append(n)
    idx = []
    for i in range(rings):
        for j in range(segments):
            a = i * (segments + 1) + j
            b = a + segments + 1
            # counter-clockwise seen from outside
            if i > 0:
                idx += [a, a + 1, b]
            if i < rings - 1:
                idx += [a + 1, b + 1, b]
    return ("mesh", clean(pos), clean(nrm), np.array(idx, np.uint32))


def caustic():
    W, H, D = 2.0, 3.0, 2.0
    room = box_faces((-W, 0, -D), (W, H, D), inward=True)
    s = 0.15
    light = [face((-s, 2.95, -s), [2 * s, 0, 0], [0, 0, 2 * s])]   # normal -y
    objects = [
        ("floor", "floor", [room["-y"]]),
        ("ceiling", "ceiling", [room["+y"]]),
        ("walls", "wall", [room["-x"], room["+x"], room["-z"], room["+z"]]),
        ("glass-sphere", "glass", uv_sphere((0.0, 0.7, 0.0), 0.35)),
        ("light", "light", light),
    ]
    glass = {
        "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                                 "metallicFactor": 0.0, "roughnessFactor": 0.0},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                       "KHR_materials_volume": {"thicknessFactor": 0.7},
                       "KHR_materials_ior": {"ior": 1.5}},
    }
    materials = {
        "floor": ((0.7, 0.68, 0.65), None),
        "ceiling": ((0.75, 0.75, 0.75), None),
        "wall": ((0.6, 0.62, 0.65), None),
        "glass": glass,
        "light": ((0.8, 0.8, 0.8), (40.0, 38.0, 34.0)),
    }
    camera = dict(eye=(1.3, 1.4, 1.9), target=(0.0, 0.3, 0.0), yfov_deg=55.0)
    return objects, materials, camera


SCENES = {"cove": cove, "bright-room": bright_room, "ceiling-lamp": ceiling_lamp,
          "caustic": caustic}


def main():
    for name, fn in SCENES.items():
        objects, materials, camera = fn()
        path = os.path.join(HERE, f"{name}.gltf")
        ntri = write_gltf(path, objects, materials, camera)
        print(f"wrote {path}: {ntri} triangles, {os.path.getsize(path)} bytes")


if __name__ == "__main__":
    main()
