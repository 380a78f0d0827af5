#!/usr/bin/env bash
# Builds the seed corpus of the gltf_load fuzz target in fuzz/corpus/gltf_load (not in git):
# the small shared Cornell boxes re-encoded (minified .gltf with data: URIs, and .glb),
# plus hand-made minimal scenes. Usage: fuzz/make-seeds.sh [SHARED_SCENES_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scenes="${1:-$here/../../shared/scenes}"
out="$here/corpus/gltf_load"
mkdir -p "$out"
python3 - "$scenes" "$out" <<'PY'
import base64, json, os, struct, sys

scenes, out = sys.argv[1], sys.argv[2]

def glb(doc, bin_bytes):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    chunks = struct.pack("<I4s", len(js), b"JSON") + js
    if bin_bytes is not None:
        bin_bytes = bin_bytes + b"\0" * (-len(bin_bytes) % 4)
        chunks += struct.pack("<I4s", len(bin_bytes), b"BIN\0") + bin_bytes
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks

def write(name, data):
    if isinstance(data, dict):
        data = json.dumps(data, separators=(",", ":")).encode()
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)

def buffer_bytes(base, b):
    uri = b.get("uri", "")
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    with open(os.path.join(base, uri), "rb") as f:
        return f.read()

def from_gltf(rel, name):
    path = os.path.join(scenes, rel)
    if not os.path.exists(path):
        print("skipping missing", path); return
    doc = json.load(open(path))
    base = os.path.dirname(path)
    data = [buffer_bytes(base, b) for b in doc.get("buffers", [])]
    embedded = json.loads(json.dumps(doc))
    for b, d in zip(embedded.get("buffers", []), data):
        b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(d).decode()
    write(name + ".gltf", embedded)
    if len(data) == 1:
        binary = json.loads(json.dumps(doc))
        binary["buffers"][0].pop("uri", None)
        write(name + ".glb", glb(binary, data[0]))

from_gltf("cornell-box/cornell-box.gltf", "cornell-box")
from_gltf("cornell-box-mcguire/CornellBox-Empty-CO.gltf", "mcguire-empty-co")
from_gltf("cornell-box-mcguire/CornellBox-Empty-RG.gltf", "mcguire-empty-rg")
from_gltf("cornell-box-mcguire/CornellBox-Mirror.gltf", "mcguire-mirror")
bevy = os.path.join(scenes, "cornell-box-bevy/CornellBox.glb")
if os.path.exists(bevy):
    write("bevy-cornell.glb", open(bevy, "rb").read())

# Hand-made: one emissive triangle with indices, normals, a camera and a node hierarchy.
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
nrm = struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1)
idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
blob = pos + nrm + idx
def tri_doc(uri=None):
    buf = {"byteLength": len(blob)}
    if uri:
        buf["uri"] = uri
    return {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"children": [1, 2], "translation": [0, 0, -1], "rotation": [0, 0, 0, 1], "scale": [1, 1, 1]},
            {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]},
            {"camera": 0, "translation": [0, 0, 3]},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0},
                       "emissiveFactor": [1, 1, 1],
                       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 36},
            {"buffer": 0, "byteOffset": 72, "byteLength": 6},
        ],
        "buffers": [buf],
    }
write("triangle.glb", glb(tri_doc(), blob))
write("triangle.gltf", tri_doc("data:application/octet-stream;base64," + base64.b64encode(blob).decode()))
# Interleaved, non-indexed, unsigned-byte indices variant.
inter = b"".join(struct.pack("<3f", *pos_) + struct.pack("<3f", 0, 0, 1)
                 for pos_ in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]) + bytes([0, 1, 2, 0])
d = tri_doc()
d["accessors"] = [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"},
    {"bufferView": 1, "componentType": 5121, "count": 3, "type": "SCALAR"},
]
d["bufferViews"] = [{"buffer": 0, "byteLength": 72, "byteStride": 24}, {"buffer": 0, "byteOffset": 72, "byteLength": 3}]
d["buffers"][0]["byteLength"] = len(inter)
write("interleaved.glb", glb(d, inter))
# Orthographic camera, and a 1x1 PNG stored in a buffer view used as a base colour texture.
d = tri_doc()
d["cameras"].append({"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "zfar": 10, "znear": 0.1}})
d["nodes"].append({"camera": 1})
d["nodes"][0]["children"].append(3)
import zlib
def png_chunk(t, b):
    return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
png = (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0))
       + png_chunk(b"IDAT", zlib.compress(b"\0\xff\x80\x00")) + png_chunk(b"IEND", b""))
img_blob = blob + png + b"\0" * (-len(png) % 4)
d["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(png)})
d["images"] = [{"bufferView": 3, "mimeType": "image/png"}]
d["textures"] = [{"source": 0}]
d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
d["buffers"][0]["byteLength"] = len(img_blob)
write("camera-texture.glb", glb(d, img_blob))
write("minimal.gltf", {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{}]})
write("empty-glb.glb", glb({"asset": {"version": "2.0"}}, None))
print("seeds in", out, ":", len(os.listdir(out)))
PY
ls -l "$out"
