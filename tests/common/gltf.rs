//! A small glTF writer for tests: accessors into one embedded buffer, meshes, nodes,
//! materials and cameras as JSON.

use base64::Engine as _;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

pub struct Gltf {
    pub json: Value,
    bin: Vec<u8>,
}

impl Default for Gltf {
    fn default() -> Self {
        Self::new()
    }
}

impl Gltf {
    pub fn new() -> Self {
        Self {
            json: json!({
                "asset": {"version": "2.0"},
                "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_materials_specular"],
                "scene": 0,
                "scenes": [{"nodes": []}],
                "nodes": [], "meshes": [], "materials": [], "accessors": [],
                "bufferViews": [], "buffers": [],
            }),
            bin: Vec::new(),
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        let a = self.json[key].as_array_mut().unwrap();
        a.push(v);
        a.len() - 1
    }

    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.push(
            "bufferViews",
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}),
        )
    }

    /// A VEC3 float accessor (with min/max, as POSITION needs).
    pub fn vec3(&mut self, data: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let view = self.view(&bytes);
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for v in data {
            for c in 0..3 {
                lo[c] = lo[c].min(v[c]);
                hi[c] = hi[c].max(v[c]);
            }
        }
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": 5126, "count": data.len(),
                   "type": "VEC3", "min": lo, "max": hi}),
        )
    }

    /// A float accessor of `N`-component elements of GLSL-like type `kind` ("VEC2"...).
    fn floats<const N: usize>(&mut self, data: &[[f32; N]], kind: &str) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let view = self.view(&bytes);
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": kind}),
        )
    }

    /// A VEC4 float accessor (e.g. COLOR_0 with alpha).
    pub fn vec4(&mut self, data: &[[f32; 4]]) -> usize {
        self.floats(data, "VEC4")
    }

    /// A VEC2 float accessor (TEXCOORD_n).
    pub fn vec2(&mut self, data: &[[f32; 2]]) -> usize {
        self.floats(data, "VEC2")
    }

    /// A texture of an image embedded as a data URI (`mime`, `bytes`) with `sampler`
    /// (a glTF sampler object, or null for none); returns the texture index.
    pub fn texture(&mut self, mime: &str, bytes: &[u8], sampler: Value) -> usize {
        let uri = format!(
            "data:{mime};base64,{}",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        );
        self.texture_uri(&uri, sampler)
    }

    /// A texture of the image at `uri` with `sampler` (or null).
    pub fn texture_uri(&mut self, uri: &str, sampler: Value) -> usize {
        let root = self.json.as_object_mut().unwrap();
        for key in ["images", "textures", "samplers"] {
            root.entry(key).or_insert_with(|| json!([]));
        }
        let image = self.push("images", json!({ "uri": uri }));
        let mut t = json!({ "source": image });
        if !sampler.is_null() {
            t["sampler"] = json!(self.push("samplers", sampler));
        }
        self.push("textures", t)
    }

    /// A normalized unsigned-byte VEC3 accessor (e.g. COLOR_0).
    pub fn vec3_u8(&mut self, data: &[[u8; 3]]) -> usize {
        // Each element padded to 4 bytes, as glTF requires of vertex attributes.
        let bytes: Vec<u8> = data.iter().flat_map(|v| [v[0], v[1], v[2], 0]).collect();
        let view = self.view(&bytes);
        self.json["bufferViews"][view]["byteStride"] = json!(4);
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": 5121, "normalized": true,
                   "count": data.len(), "type": "VEC3"}),
        )
    }

    /// An unsigned-short index accessor.
    pub fn indices(&mut self, idx: &[u16]) -> usize {
        let bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": 5123, "count": idx.len(), "type": "SCALAR"}),
        )
    }

    pub fn material(&mut self, m: Value) -> usize {
        self.push("materials", m)
    }

    /// [`Self::material`] without glTF's default dielectric specular layer
    /// (KHR_materials_specular specularFactor 0): exactly Lambert, for tests whose
    /// expected values assume a diffuse surface.
    #[allow(dead_code)]
    pub fn lambert_material(&mut self, mut m: Value) -> usize {
        let ext = m
            .as_object_mut()
            .expect("a material is a JSON object")
            .entry("extensions")
            .or_insert_with(|| json!({}));
        ext["KHR_materials_specular"] = json!({"specularFactor": 0.0});
        self.push("materials", m)
    }

    /// A mesh of `primitives` (JSON objects) instanced by a new root node.
    pub fn mesh(&mut self, primitives: Vec<Value>) -> usize {
        let mesh = self.push("meshes", json!({ "primitives": primitives }));
        self.node(json!({ "mesh": mesh }));
        mesh
    }

    /// A root node.
    pub fn node(&mut self, n: Value) -> usize {
        let i = self.push("nodes", n);
        self.json["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(i));
        i
    }

    /// A camera and a root node holding it at `translation`, looking down its -z
    /// (rotated by the quaternion `rotation`).
    pub fn camera(
        &mut self,
        name: &str,
        camera: Value,
        translation: [f32; 3],
        rotation: [f32; 4],
    ) -> usize {
        let cams = self.json.as_object_mut().unwrap();
        cams.entry("cameras").or_insert_with(|| json!([]));
        let c = self.push("cameras", camera);
        self.node(
            json!({"name": name, "camera": c, "translation": translation, "rotation": rotation}),
        )
    }

    pub fn write(mut self, dir: &Path, name: &str) -> PathBuf {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.bin)
        );
        self.json["buffers"] = json!([{"byteLength": self.bin.len(), "uri": uri}]);
        for key in ["materials", "meshes"] {
            if self.json[key].as_array().is_some_and(|a| a.is_empty()) {
                self.json.as_object_mut().unwrap().remove(key);
            }
        }
        let p = dir.join(name);
        std::fs::write(&p, serde_json::to_string_pretty(&self.json).unwrap()).unwrap();
        p
    }
}

/// One-sided emitter of radiance `le`, black with no specular layer (paths end at it):
/// a pixel that sees its front is exactly `le`, one that sees its back is 0.
pub fn emitter(le: f32) -> Value {
    json!({
        "emissiveFactor": [1.0, 1.0, 1.0],
        "extensions": {
            "KHR_materials_emissive_strength": {"emissiveStrength": le},
            "KHR_materials_specular": {"specularFactor": 0.0}
        },
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}
    })
}

/// A perspective camera of 90 degrees vertical field of view.
pub fn perspective_90() -> Value {
    json!({"type": "perspective", "perspective": {"yfov": std::f32::consts::FRAC_PI_2, "znear": 0.01}})
}

/// The identity rotation.
pub const NO_ROTATION: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// PNG bytes of a `w` x `h` RGBA8 image (row 0 at the top).
pub fn png(w: u32, h: u32, rgba: &[[u8; 4]]) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(rgba[(y * w + x) as usize]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// A quad of two triangles (counter-clockwise seen along -normal): corners `p` in
/// order, with TEXCOORD_0 `uv` (and TEXCOORD_1 `uv1` if given); a primitive JSON.
pub fn quad(
    g: &mut Gltf,
    p: [[f32; 3]; 4],
    uv: [[f32; 2]; 4],
    uv1: Option<[[f32; 2]; 4]>,
    material: usize,
) -> Value {
    let pos = g.vec3(&p);
    let t0 = g.vec2(&uv);
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    let mut attributes = json!({"POSITION": pos, "TEXCOORD_0": t0});
    if let Some(uv1) = uv1 {
        attributes["TEXCOORD_1"] = json!(g.vec2(&uv1));
    }
    json!({"attributes": attributes, "indices": idx, "material": material})
}
