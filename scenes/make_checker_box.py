#!/usr/bin/env python3
"""Writes checker-box.gltf next to this script: the built-in Cornell box (the geometry of
src/scene/builtin.rs, Mitsuba's cornell_box()) with its floor and back wall cut into an
8 x 8 checkerboard of a light and a dark grey. All materials pure Lambert
(metallicFactor 0, KHR_materials_specular specularFactor 0), one-sided; the light emits
downwards. The checkers are "texture detail" on flat surfaces: albedo edges that no
normal or depth edge goes with, where the filter's demodulation matters
(docs/results/lavapipe/filter.md). Deterministic; needs only the standard library.

Licence: CC0 1.0 (public domain dedication); own work, written for pathregen.
"""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

WHITE = (0.885809, 0.698859, 0.666422)
MATERIALS = [
    # name, albedo, emission (radiance) or None
    ("light", WHITE, (18.387, 18.387 * 0.7607168, 18.387 * 0.36730136)),
    ("white", WHITE, None),
    ("green", (0.105421, 0.37798, 0.076425), None),
    ("red", (0.570068, 0.0430135, 0.0443706), None),
    ("checker-light", (0.8, 0.8, 0.8), None),
    ("checker-dark", (0.15, 0.15, 0.15), None),
]
LIGHT = [(-0.23, 0.99, -0.18), (0.23, 0.99, -0.18), (0.23, 0.99, 0.2), (-0.23, 0.99, 0.2)]
FLOOR = [(-1.0, -1.0, 1.0), (1.0, -1.0, 1.0), (1.0, -1.0, -1.0), (-1.0, -1.0, -1.0)]
CEILING = [(-1.0, 1.0, -1.0), (1.0, 1.0, -1.0), (1.0, 1.0, 1.0), (-1.0, 1.0, 1.0)]
BACK = [(-1.0, -1.0, -1.0), (1.0, -1.0, -1.0), (1.0, 1.0, -1.0), (-1.0, 1.0, -1.0)]
GREEN_WALL = [(1.0, -1.0, -1.0), (1.0, -1.0, 1.0), (1.0, 1.0, 1.0), (1.0, 1.0, -1.0)]
RED_WALL = [(-1.0, -1.0, 1.0), (-1.0, -1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, 1.0, 1.0)]
SMALL_BOX = ([(-0.039602939, 0.57917994), (0.13582009, 0.0053970618),
              (0.70960295, 0.18082008), (0.53417993, 0.7546029)], (-1.0, -0.4))
LARGE_BOX = ([(-0.52096057, 0.098858878), (-0.7088589, -0.4709606),
              (-0.1390394, -0.6588589), (0.048858881, -0.089039408)], (-1.01, 0.21))
CELLS = 8


def box_quads(shape):
    (a, b, c, d), (y0, y1) = shape
    lo = lambda p: (p[0], y0, p[1])
    hi = lambda p: (p[0], y1, p[1])
    return [[lo(a), hi(a), hi(b), lo(b)], [lo(c), hi(c), hi(d), lo(d)],
            [lo(c), lo(d), lo(a), lo(b)], [hi(b), hi(a), hi(d), hi(c)],
            [hi(b), hi(c), lo(c), lo(b)], [lo(a), lo(d), hi(d), hi(a)]]


def lerp(p, q, t):
    return tuple(p[k] + (q[k] - p[k]) * t for k in range(3))


def checker(quad):
    """Cuts quad (p0 p1 p2 p3, counter-clockwise) into CELLS x CELLS quads of the same
    orientation, alternating the two checker materials."""
    p0, p1, p2, p3 = quad
    out = []
    for i in range(CELLS):
        for j in range(CELLS):
            def at(u, v):
                return lerp(lerp(p0, p1, u), lerp(p3, p2, u), v)
            u0, u1, v0, v1 = i / CELLS, (i + 1) / CELLS, j / CELLS, (j + 1) / CELLS
            cell = [at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)]
            out.append((cell, "checker-light" if (i + j) % 2 == 0 else "checker-dark"))
    return out


def normal(q):
    a, b, c = q[0], q[1], q[2]
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    s = sum(x * x for x in n) ** 0.5
    return [x / s for x in n]


def main():
    quads = [(LIGHT, "light"), (CEILING, "white"), (GREEN_WALL, "green"), (RED_WALL, "red")]
    quads += checker(FLOOR) + checker(BACK)
    quads += [(q, "white") for q in box_quads(SMALL_BOX) + box_quads(LARGE_BOX)]
    names = [m[0] for m in MATERIALS]
    blob = bytearray()
    views, accessors, primitives = [], [], []

    def view(data, target):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data),
                      "target": target})
        blob.extend(data)
        return len(views) - 1

    for mat in names:
        pos, nrm, idx = [], [], []
        for q, m in quads:
            if m != mat:
                continue
            n = normal(q)
            base = len(pos)
            pos += q
            nrm += [n] * 4
            idx += [base, base + 1, base + 2, base + 2, base + 3, base]
        if not pos:
            continue
        pv = view(b"".join(struct.pack("<3f", *p) for p in pos), 34962)
        accessors.append({"bufferView": pv, "componentType": 5126, "count": len(pos),
                          "type": "VEC3",
                          "min": [min(p[k] for p in pos) for k in range(3)],
                          "max": [max(p[k] for p in pos) for k in range(3)]})
        nv = view(b"".join(struct.pack("<3f", *n) for n in nrm), 34962)
        accessors.append({"bufferView": nv, "componentType": 5126, "count": len(nrm),
                          "type": "VEC3"})
        iv = view(struct.pack("<%dI" % len(idx), *idx), 34963)
        accessors.append({"bufferView": iv, "componentType": 5125, "count": len(idx),
                          "type": "SCALAR"})
        primitives.append({"attributes": {"POSITION": len(accessors) - 3,
                                          "NORMAL": len(accessors) - 2},
                           "indices": len(accessors) - 1, "material": names.index(mat)})
    materials = []
    for name, albedo, emission in MATERIALS:
        m = {"name": name,
             "pbrMetallicRoughness": {"baseColorFactor": list(albedo) + [1.0],
                                      "metallicFactor": 0.0, "roughnessFactor": 1.0},
             "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}
        if emission:
            s = max(emission)
            m["emissiveFactor"] = [c / s for c in emission]
            m["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": s}
        materials.append(m)
    doc = {
        "asset": {"version": "2.0", "generator": "pathregen scenes/make_checker_box.py",
                  "copyright": "CC0 1.0 (public domain), pathregen contributors"},
        "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_materials_specular"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "checker-box", "mesh": 0},
                  {"name": "camera", "camera": 0, "translation": [0.0, 0.0, 3.9]}],
        "meshes": [{"name": "checker-box", "primitives": primitives}],
        "materials": materials,
        "cameras": [{"type": "perspective",
                     "perspective": {"yfov": 0.6860488, "aspectRatio": 1.0,
                                     "znear": 0.01, "zfar": 100.0}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                     + base64.b64encode(bytes(blob)).decode()}],
    }
    with open(os.path.join(HERE, "checker-box.gltf"), "w", newline="\n") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
