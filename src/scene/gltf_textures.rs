//! glTF images and textures (spec §3.8) to [`Texture`]s: PNG and JPEG decoded with the
//! `image` crate; an image that is missing, undecodable or KTX2 (KHR_texture_basisu) is
//! a warning and the slots using it keep their factor. Also the tangent frames normal
//! maps need when a mesh has no TANGENT (per-triangle UV derivatives accumulated per
//! vertex, as MikkTSpace does, without its welding and angle weights).

use super::emitters::{Sampler, Texture, Wrap};
use super::gltf_loader::warn_once;
use super::{SceneError, TextureRef, TextureTransform};
use base64::Engine as _;
use glam::{Vec2, Vec3, Vec4};
use std::collections::HashMap;
use std::path::Path;

/// An image of the file decoded to RGBA8, or why it could not be.
type Decoded = Result<image::RgbaImage, String>;

/// The file's images, decoded on first use, and the textures made of them: one
/// [`Texture`] per (image, sampler, sRGB) the materials use.
pub(super) struct TextureTable<'a> {
    doc: &'a gltf::Document,
    path: &'a Path,
    buffers: &'a [gltf::buffer::Data],
    /// Where each image's URI resolved (None: a data URI or a buffer view).
    files: Vec<Option<std::path::PathBuf>>,
    decoded: HashMap<usize, Decoded>,
    index: HashMap<(usize, Option<usize>, bool), u32>,
    pub textures: Vec<Texture>,
    pub warnings: Vec<String>,
}

impl<'a> TextureTable<'a> {
    /// Resolves every image URI (one outside the scene's folder is an error, as for
    /// buffers); decodes nothing yet.
    pub fn new(
        doc: &'a gltf::Document,
        path: &'a Path,
        buffers: &'a [gltf::buffer::Data],
        resolve: impl Fn(&str) -> Result<std::path::PathBuf, String>,
    ) -> Result<Self, SceneError> {
        let mut files = Vec::new();
        for image in doc.images() {
            let file = match image.source() {
                gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                    let Some(decoded) = super::gltf_loader::percent_decode(uri) else {
                        return Err(SceneError::Invalid {
                            path: path.to_path_buf(),
                            message: format!(
                                "image {} has a URI that is not percent-encoded UTF-8",
                                image.index()
                            ),
                        });
                    };
                    Some(resolve(&decoded).map_err(|e| SceneError::Invalid {
                        path: path.to_path_buf(),
                        message: format!("image {}: {e}", image.index()),
                    })?)
                }
                _ => None,
            };
            files.push(file);
        }
        Ok(Self {
            doc,
            path,
            buffers,
            files,
            decoded: HashMap::new(),
            index: HashMap::new(),
            textures: Vec::new(),
            warnings: Vec::new(),
        })
    }

    /// Decodes every image once, warning about those that fail, even if no material
    /// uses them (what the file holds is reported either way).
    pub fn decode_all(&mut self) {
        for i in 0..self.files.len() {
            self.image(i);
        }
    }

    /// Image `i`, decoded (cached), or None after a warning.
    fn image(&mut self, i: usize) -> Option<&image::RgbaImage> {
        if !self.decoded.contains_key(&i) {
            let (label, result) = self.decode(i);
            if let Err(e) = &result {
                let w = format!(
                    "{}: image {i} ({label}) {e}; the material factor is used instead",
                    self.path.display()
                );
                warn_once(&mut self.warnings, w);
            }
            self.decoded.insert(i, result);
        }
        self.decoded.get(&i).and_then(|r| r.as_ref().ok())
    }

    fn decode(&self, i: usize) -> (String, Decoded) {
        let Some(image) = self.doc.images().nth(i) else {
            return (format!("{i}"), Err("does not exist".into()));
        };
        let (label, mime, bytes): (String, Option<String>, Result<Vec<u8>, String>) =
            match image.source() {
                gltf::image::Source::Uri { uri, mime_type } => {
                    if let Some(rest) = uri.strip_prefix("data:") {
                        let (header, data) = rest.split_once(',').unwrap_or((rest, ""));
                        let mime = header.split(';').next().map(str::to_string);
                        let bytes = if header.ends_with(";base64") {
                            base64::engine::general_purpose::STANDARD
                                .decode(data.trim())
                                .map_err(|e| format!("has a data URI that is not base64 ({e})"))
                        } else {
                            Err("has a data URI that is not base64".into())
                        };
                        (
                            "data URI".to_string(),
                            mime.or(mime_type.map(str::to_string)),
                            bytes,
                        )
                    } else {
                        let bytes = match &self.files[i] {
                            Some(f) => std::fs::read(f)
                                .map_err(|e| format!("cannot be read from {} ({e})", f.display())),
                            None => Err("has no file".into()),
                        };
                        (uri.to_string(), mime_type.map(str::to_string), bytes)
                    }
                }
                gltf::image::Source::View { view, mime_type } => {
                    let data = self
                        .buffers
                        .get(view.buffer().index())
                        .map(|d| &d.0[..])
                        .unwrap_or(&[]);
                    let end = view.offset().saturating_add(view.length());
                    let bytes = if end <= data.len() {
                        Ok(data[view.offset()..end].to_vec())
                    } else {
                        Err("lies outside its buffer".to_string())
                    };
                    (
                        format!("embedded {mime_type}"),
                        Some(mime_type.to_string()),
                        bytes,
                    )
                }
            };
        let bytes = match bytes {
            Ok(b) => b,
            Err(e) => return (label, Err(e)),
        };
        let ktx2 = mime.as_deref() == Some("image/ktx2")
            || label.to_ascii_lowercase().ends_with(".ktx2")
            || bytes.starts_with(b"\xABKTX 20\xBB");
        if ktx2 {
            return (
                label,
                Err("is KTX2 (KHR_texture_basisu), which pathregen does not decode".into()),
            );
        }
        let decoded = image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| e.to_string())
            .and_then(|r| r.decode().map_err(|e| e.to_string()))
            .map(|img| img.to_rgba8())
            .map_err(|e| format!("cannot be decoded ({e})"));
        (label, decoded)
    }

    /// The texture of a material slot: glTF texture `texture` read through TEXCOORD
    /// `texcoord` (KHR_texture_transform's texCoord overrides it) as sRGB colour or
    /// linear data. None (a warning said why) when its image is unusable.
    pub fn texture_ref(
        &mut self,
        texture: &gltf::Texture,
        texcoord: u32,
        transform: Option<TextureTransform>,
        transform_texcoord: Option<u32>,
        srgb: bool,
        slot: &str,
    ) -> Option<TextureRef> {
        let texcoord = transform_texcoord.unwrap_or(texcoord);
        if texcoord > 1 {
            let w = format!(
                "{}: {slot} reads TEXCOORD_{texcoord}; pathregen reads TEXCOORD_0 and _1 only, \
                 so the material factor is used instead",
                self.path.display()
            );
            warn_once(&mut self.warnings, w);
            return None;
        }
        let image_index = texture.source().index();
        let sampler_index = texture.sampler().index();
        let key = (image_index, sampler_index, srgb);
        let transform = transform.unwrap_or_default();
        if let Some(&t) = self.index.get(&key) {
            return Some(TextureRef {
                texture: t,
                texcoord,
                transform,
            });
        }
        let sampler = convert_sampler(&texture.sampler());
        let name = texture
            .name()
            .or(texture.source().name())
            .map(str::to_string)
            .unwrap_or_else(|| format!("image {image_index}"));
        let image = self.image(image_index)?;
        let (width, height) = image.dimensions();
        let rgba8: Vec<[u8; 4]> = image.pixels().map(|p| p.0).collect();
        self.textures.push(Texture {
            name,
            width,
            height,
            rgba8,
            sampler,
            srgb,
        });
        let t = self.textures.len() as u32 - 1;
        self.index.insert(key, t);
        Some(TextureRef {
            texture: t,
            texcoord,
            transform,
        })
    }
}

/// glTF sampler to [`Sampler`] (no sampler: repeat and linear, spec §3.8.4).
fn convert_sampler(s: &gltf::texture::Sampler) -> Sampler {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let min = s.min_filter();
    Sampler {
        wrap_s: wrap(s.wrap_s()),
        wrap_t: wrap(s.wrap_t()),
        mag_linear: s.mag_filter() != Some(MagFilter::Nearest),
        min_linear: !matches!(
            min,
            Some(
                MinFilter::Nearest
                    | MinFilter::NearestMipmapNearest
                    | MinFilter::NearestMipmapLinear
            )
        ),
        mipmaps: !matches!(min, Some(MinFilter::Nearest | MinFilter::Linear)),
    }
}

/// KHR_texture_transform of a textureInfo JSON extension value (normalTexture's, which
/// the gltf crate leaves unparsed), and its texCoord override.
pub(super) fn transform_from_json(v: &serde_json::Value) -> (TextureTransform, Option<u32>) {
    let pair = |key: &str, default: [f32; 2]| {
        v.get(key)
            .and_then(|a| a.as_array())
            .filter(|a| a.len() == 2)
            .and_then(|a| Some([a[0].as_f64()? as f32, a[1].as_f64()? as f32]))
            .unwrap_or(default)
    };
    let t = TextureTransform {
        offset: pair("offset", [0.0, 0.0]),
        rotation: v.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0) as f32,
        scale: pair("scale", [1.0, 1.0]),
    };
    let texcoord = v
        .get("texCoord")
        .and_then(|c| c.as_u64())
        .map(|c| c.min(u32::MAX as u64) as u32);
    (sanitize_transform(t), texcoord)
}

/// A transform with non-finite entries replaced by the identity's.
pub(super) fn sanitize_transform(t: TextureTransform) -> TextureTransform {
    let f = |x: f32, d: f32| if x.is_finite() { x } else { d };
    TextureTransform {
        offset: [f(t.offset[0], 0.0), f(t.offset[1], 0.0)],
        rotation: f(t.rotation, 0.0),
        scale: [f(t.scale[0], 1.0), f(t.scale[1], 1.0)],
    }
}

/// Per-vertex tangents (xyz unit, w the bitangent sign) of an indexed triangle list
/// from its UV derivatives: each triangle's dP/du and dP/dv (Lengyel 2001) summed at its
/// vertices, dP/du orthonormalized against the vertex normal (or the summed face
/// normal), w = +1 where N x T points along -dP/dv (glTF's v runs down the image while
/// normal maps' +Y is up), else -1. Zero where the UVs are degenerate.
pub(super) fn generate_tangents(
    positions: &[[f32; 3]],
    normals: Option<&[[f32; 3]]>,
    uvs: &[[f32; 2]],
    triangles: &[[u32; 3]],
) -> Vec<[f32; 4]> {
    let n = positions.len();
    let mut tan = vec![Vec3::ZERO; n];
    let mut bit = vec![Vec3::ZERO; n];
    let mut face_n = vec![Vec3::ZERO; n];
    for tri in triangles {
        let [i0, i1, i2] = tri.map(|i| i as usize);
        if i0 >= n || i1 >= n || i2 >= n || i0 >= uvs.len() || i1 >= uvs.len() || i2 >= uvs.len() {
            continue;
        }
        let p = [i0, i1, i2].map(|i| Vec3::from(positions[i]));
        let t = [i0, i1, i2].map(|i| Vec2::from(uvs[i]));
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let (d1, d2) = (t[1] - t[0], t[2] - t[0]);
        let r = d1.x * d2.y - d2.x * d1.y;
        let fnrm = e1.cross(e2);
        for i in [i0, i1, i2] {
            face_n[i] += fnrm;
        }
        if r.abs() < 1e-20 || !r.is_finite() {
            continue;
        }
        let dpdu = (e1 * d2.y - e2 * d1.y) / r;
        let dpdv = (e2 * d1.x - e1 * d2.x) / r;
        if !dpdu.is_finite() || !dpdv.is_finite() {
            continue;
        }
        for i in [i0, i1, i2] {
            tan[i] += dpdu;
            bit[i] += dpdv;
        }
    }
    (0..n)
        .map(|i| {
            let nrm = normals
                .and_then(|ns| ns.get(i))
                .map(|v| Vec3::from(*v))
                .filter(|v| v.length_squared() > 0.0 && v.is_finite())
                .unwrap_or(face_n[i])
                .normalize_or_zero();
            let t = (tan[i] - nrm * nrm.dot(tan[i])).normalize_or_zero();
            if t == Vec3::ZERO {
                return [0.0; 4];
            }
            let w = if nrm.cross(t).dot(-bit[i]) < 0.0 {
                -1.0
            } else {
                1.0
            };
            Vec4::from((t, w)).to_array()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_tangents_follow_u_with_the_bitangent_up_the_image() {
        // A quad in z = 0 facing +z, u along +x and glTF v down the image along -y.
        let positions = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        let normals = [[0.0, 0.0, 1.0]; 4];
        let t = generate_tangents(&positions, Some(&normals), &uvs, &[[0, 1, 2], [0, 2, 3]]);
        for v in &t {
            assert!(
                (Vec3::new(v[0], v[1], v[2]) - Vec3::X).length() < 1e-6,
                "{v:?}"
            );
            assert_eq!(v[3], 1.0); // N x T = +y, up the image
        }
        // Mirrored in u: the tangent follows -x and the sign flips.
        let mirrored = [[1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [1.0, 0.0]];
        let t = generate_tangents(
            &positions,
            Some(&normals),
            &mirrored,
            &[[0, 1, 2], [0, 2, 3]],
        );
        for v in &t {
            assert!(
                (Vec3::new(v[0], v[1], v[2]) + Vec3::X).length() < 1e-6,
                "{v:?}"
            );
            assert_eq!(v[3], -1.0);
        }
    }

    #[test]
    fn the_transform_example_of_the_extension_selects_the_lower_left_quadrant() {
        let t = TextureTransform {
            offset: [0.0, 1.0],
            rotation: std::f32::consts::FRAC_PI_2,
            scale: [0.5, 0.5],
        };
        for (uv, want) in [
            ([0.0, 0.0], [0.0, 1.0]),
            ([1.0, 0.0], [0.0, 0.5]),
            ([0.0, 1.0], [0.5, 1.0]),
            ([1.0, 1.0], [0.5, 0.5]),
        ] {
            let got = t.apply(Vec2::from(uv));
            assert!((got - Vec2::from(want)).length() < 1e-6, "{uv:?} -> {got}");
        }
    }
}
