//! glTF 2.0 (.gltf and .glb) to a [`Scene`]: the default scene's node hierarchy in f64,
//! every triangle primitive, Lambert + emission materials, the first perspective camera.
//! Every accessor is range-checked before it is read, so a broken file is an error that
//! names the file, never a panic.

use super::{Camera, Material, Scene, SceneError, SceneTriangle, Unmodelled};
use glam::{DMat3, DMat4, DVec3, Vec3};
use std::collections::{BTreeSet, HashSet};
use std::path::{Path, PathBuf};

/// Extensions pathregen models fully.
const MODELLED_EXTENSIONS: &[&str] = &["KHR_materials_emissive_strength", "KHR_materials_specular"];
/// Required extensions that change how geometry is stored: cannot be ignored.
const GEOMETRY_EXTENSIONS: &[&str] = &[
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_mesh_quantization",
];

struct Loader<'a> {
    path: &'a Path,
    buffers: Vec<gltf::buffer::Data>,
    triangles: Vec<SceneTriangle>,
    world_positions: Vec<[DVec3; 3]>,
    camera: Option<(DVec3, DVec3, DVec3, f32)>,
    default_material: Option<u32>,
    materials: Vec<Material>,
}

/// Loads a .gltf or .glb file.
pub fn load_gltf(path: &Path) -> Result<Scene, SceneError> {
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    load_gltf_bytes(path, &bytes)
}

/// Loads glTF/GLB from memory; `path` names the file in errors and anchors relative URIs.
pub fn load_gltf_bytes(path: &Path, bytes: &[u8]) -> Result<Scene, SceneError> {
    let invalid = |message: String| SceneError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes));
    let gltf = match parsed {
        Ok(Ok(g)) => g,
        Ok(Err(e)) => {
            return Err(SceneError::Parse {
                path: path.to_path_buf(),
                message: e.to_string(),
            })
        }
        Err(_) => {
            return Err(SceneError::Parse {
                path: path.to_path_buf(),
                message: "the glTF parser failed on this input".into(),
            })
        }
    };
    let doc = &gltf.document;
    for ext in doc.extensions_required() {
        if GEOMETRY_EXTENSIONS.contains(&ext) {
            return Err(invalid(format!(
                "requires extension {ext}, which pathregen does not support"
            )));
        }
    }
    let base = path.parent().unwrap_or(Path::new("."));
    for buffer in doc.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            if !uri.starts_with("data:") {
                let file = base.join(percent_decode(uri));
                if !file.is_file() {
                    return Err(invalid(format!(
                        "buffer {} refers to {}, which does not exist",
                        buffer.index(),
                        file.display()
                    )));
                }
            }
        }
    }
    let blob = gltf.blob.clone();
    let buffers = match std::panic::catch_unwind(|| gltf::import_buffers(doc, Some(base), blob)) {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => return Err(invalid(format!("cannot load buffers: {e}"))),
        Err(_) => return Err(invalid("cannot load buffers".into())),
    };
    for buffer in doc.buffers() {
        let have = buffers.get(buffer.index()).map_or(0, |d| d.len());
        if have < buffer.length() {
            return Err(invalid(format!(
                "buffer {} holds {have} bytes but declares {} (truncated file?)",
                buffer.index(),
                buffer.length()
            )));
        }
    }

    let mut unmodelled = BTreeSet::new();
    let mut warnings = Vec::new();
    for ext in doc.extensions_used() {
        if !MODELLED_EXTENSIONS.contains(&ext) {
            unmodelled.insert(ext.to_string());
        }
    }
    check_images(doc, base, path, &buffers, &mut warnings)?;
    let materials: Vec<Material> = doc
        .materials()
        .map(|m| convert_material(&m, &mut unmodelled))
        .collect();

    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| invalid("contains no scene".into()))?;
    let mut loader = Loader {
        path,
        buffers,
        triangles: Vec::new(),
        world_positions: Vec::new(),
        camera: None,
        default_material: None,
        materials,
    };
    let mut visited = HashSet::new();
    for node in scene.nodes() {
        loader.visit(&node, DMat4::IDENTITY, &mut visited, &mut unmodelled)?;
    }
    if loader.triangles.is_empty() {
        warnings.push("the scene has no triangles".into());
    }

    // Rebase far-away scenes on their centre (in f64) so f32 keeps full precision.
    let (lo, hi) = loader.world_positions.iter().flatten().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let mut offset = DVec3::ZERO;
    if lo.x <= hi.x {
        let centre = (lo + hi) * 0.5;
        if centre.length() > (hi - lo).max_element() {
            offset = centre;
        }
    }
    for (t, w) in loader.triangles.iter_mut().zip(&loader.world_positions) {
        for (p, w) in t.positions.iter_mut().zip(w) {
            *p = (*w - offset).as_vec3();
        }
        if t.positions.iter().any(|p| !p.is_finite()) {
            return Err(invalid(
                "a vertex position overflows single precision after its node transform".into(),
            ));
        }
    }
    let camera = loader.camera.map(|(pos, forward, up, yfov)| {
        let position = (pos - offset).as_vec3();
        let dist = (hi - lo).length().max(1e-9) * 0.5 + (pos - (lo + hi) * 0.5).length();
        Camera {
            position,
            target: position + forward.as_vec3() * dist as f32,
            up: up.as_vec3(),
            yfov,
            aperture_radius: 0.0,
            focus_distance: dist as f32,
        }
    });
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    let mut out = Scene::new(&name, loader.triangles, loader.materials, camera);
    out.world_offset = offset;
    out.unmodelled = Unmodelled(unmodelled);
    if out.lights.is_empty() {
        warnings.push(format!(
            "{}: the scene has no emissive triangles, so the image will be black (pathregen models emissive \
             surfaces only)",
            path.display()
        ));
    }
    out.warnings = warnings;
    Ok(out)
}

impl Loader<'_> {
    fn invalid(&self, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_path_buf(),
            message,
        }
    }

    fn visit(
        &mut self,
        node: &gltf::Node,
        parent: DMat4,
        visited: &mut HashSet<usize>,
        unmodelled: &mut BTreeSet<String>,
    ) -> Result<(), SceneError> {
        if !visited.insert(node.index()) {
            return Err(self.invalid(format!(
                "node {} is reached twice (the node hierarchy is not a tree)",
                node.index()
            )));
        }
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        if !world.is_finite() {
            return Err(self.invalid(format!("node {} has a non-finite transform", node.index())));
        }
        if let Some(mesh) = node.mesh() {
            self.add_mesh(&mesh, &world, unmodelled)?;
        }
        if self.camera.is_none() {
            if let Some(cam) = node.camera() {
                if let gltf::camera::Projection::Perspective(p) = cam.projection() {
                    let pos = world.transform_point3(DVec3::ZERO);
                    let forward = world.transform_vector3(-DVec3::Z).normalize_or_zero();
                    let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
                    if forward != DVec3::ZERO
                        && up != DVec3::ZERO
                        && p.yfov() > 0.0
                        && p.yfov() < std::f32::consts::PI
                    {
                        self.camera = Some((pos, forward, up, p.yfov()));
                    }
                }
            }
        }
        for child in node.children() {
            self.visit(&child, world, visited, unmodelled)?;
        }
        Ok(())
    }

    fn material_index(
        &mut self,
        material: &gltf::Material,
        unmodelled: &mut BTreeSet<String>,
    ) -> u32 {
        if let Some(i) = material.index() {
            return i as u32;
        }
        if let Some(i) = self.default_material {
            return i;
        }
        // glTF's default material: white, metallic 1 (rendered as white Lambert).
        let m = convert_material(material, unmodelled);
        self.materials.push(m);
        let i = self.materials.len() as u32 - 1;
        self.default_material = Some(i);
        i
    }

    fn add_mesh(
        &mut self,
        mesh: &gltf::Mesh,
        world: &DMat4,
        unmodelled: &mut BTreeSet<String>,
    ) -> Result<(), SceneError> {
        let mesh_name = mesh
            .name()
            .map(|n| format!("mesh '{n}'"))
            .unwrap_or_else(|| format!("mesh {}", mesh.index()));
        let normal_matrix = DMat3::from_mat4(*world).inverse().transpose();
        let flip = DMat3::from_mat4(*world).determinant() < 0.0;
        for prim in mesh.primitives() {
            let what = format!("{mesh_name} primitive {}", prim.index());
            if prim.mode() != gltf::mesh::Mode::Triangles {
                return Err(self.invalid(format!(
                    "{what} uses mode {:?}; only TRIANGLES is supported",
                    prim.mode()
                )));
            }
            let pos_acc = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| self.invalid(format!("{what} has no POSITION attribute")))?;
            self.check_accessor(
                &pos_acc,
                &what,
                "POSITION",
                gltf::accessor::Dimensions::Vec3,
            )?;
            let normal_acc = prim.get(&gltf::Semantic::Normals);
            if let Some(a) = &normal_acc {
                self.check_accessor(a, &what, "NORMAL", gltf::accessor::Dimensions::Vec3)?;
                if a.count() != pos_acc.count() {
                    return Err(self.invalid(format!(
                        "{what}: NORMAL has {} entries for {} positions",
                        a.count(),
                        pos_acc.count()
                    )));
                }
            }
            if let Some(a) = prim.indices() {
                self.check_accessor(&a, &what, "indices", gltf::accessor::Dimensions::Scalar)?;
            }
            let buffers = &self.buffers;
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let positions: Vec<[f32; 3]> = match reader.read_positions() {
                Some(p) => p.collect(),
                None => return Err(self.invalid(format!("{what}: POSITION cannot be read"))),
            };
            if let Some(v) = positions
                .iter()
                .position(|p| p.iter().any(|c| !c.is_finite()))
            {
                return Err(self.invalid(format!(
                    "{what}: vertex {v} has a non-finite (NaN or Inf) position"
                )));
            }
            let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(|n| n.collect());
            let indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if !indices.len().is_multiple_of(3) {
                return Err(self.invalid(format!(
                    "{what}: {} indices is not a whole number of triangles",
                    indices.len()
                )));
            }
            if let Some(&bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(self.invalid(format!(
                    "{what}: index {bad} is past the vertex count {}",
                    positions.len()
                )));
            }
            let material = self.material_index(&prim.material(), unmodelled);
            let world_pos: Vec<DVec3> = positions
                .iter()
                .map(|p| world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)))
                .collect();
            for tri in indices.chunks_exact(3) {
                let mut ids = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
                if flip {
                    ids.swap(1, 2);
                }
                let w = ids.map(|i| world_pos[i]);
                let geometric = (w[1] - w[0])
                    .cross(w[2] - w[0])
                    .normalize_or_zero()
                    .as_vec3();
                let n = ids.map(|i| {
                    let n = normals
                        .as_ref()
                        .map(|ns| {
                            let v = ns[i];
                            (normal_matrix * DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
                                .normalize_or_zero()
                                .as_vec3()
                        })
                        .unwrap_or(Vec3::ZERO);
                    if n.is_finite() && n != Vec3::ZERO {
                        n
                    } else {
                        geometric
                    }
                });
                self.world_positions.push(w);
                self.triangles.push(SceneTriangle {
                    positions: [Vec3::ZERO; 3],
                    normals: n,
                    material,
                });
            }
        }
        Ok(())
    }

    /// Checks that an accessor's bytes lie inside its buffer view and buffer.
    fn check_accessor(
        &self,
        acc: &gltf::Accessor,
        what: &str,
        attribute: &str,
        dims: gltf::accessor::Dimensions,
    ) -> Result<(), SceneError> {
        let name = format!("{what}: {attribute} (accessor {})", acc.index());
        if acc.sparse().is_some() {
            return Err(self.invalid(format!(
                "{name} is sparse, which pathregen does not support"
            )));
        }
        if acc.dimensions() != dims {
            return Err(self.invalid(format!(
                "{name} has type {:?}, expected {dims:?}",
                acc.dimensions()
            )));
        }
        let float = acc.data_type() == gltf::accessor::DataType::F32;
        let integer = matches!(
            acc.data_type(),
            gltf::accessor::DataType::U8
                | gltf::accessor::DataType::U16
                | gltf::accessor::DataType::U32
        );
        if (dims == gltf::accessor::Dimensions::Vec3 && !float)
            || (dims == gltf::accessor::Dimensions::Scalar && !integer)
        {
            return Err(self.invalid(format!("{name} has component type {:?}", acc.data_type())));
        }
        let Some(view) = acc.view() else {
            return Err(self.invalid(format!("{name} has no buffer view")));
        };
        let elem = acc.size();
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(self.invalid(format!(
                "{name}: byte stride {stride} is smaller than an element ({elem})"
            )));
        }
        let count = acc.count();
        if count > 0 {
            let end = stride
                .checked_mul(count - 1)
                .and_then(|x| x.checked_add(elem))
                .and_then(|x| x.checked_add(acc.offset()));
            if end.is_none_or(|e| e > view.length()) {
                return Err(self.invalid(format!(
                    "{name} reads past the end of buffer view {} ({} bytes)",
                    view.index(),
                    view.length()
                )));
            }
        }
        let buffer_len = self
            .buffers
            .get(view.buffer().index())
            .map_or(0, |d| d.len());
        if view
            .offset()
            .checked_add(view.length())
            .is_none_or(|e| e > buffer_len)
        {
            return Err(self.invalid(format!(
                "buffer view {} reaches past the end of buffer {} ({} bytes)",
                view.index(),
                view.buffer().index(),
                buffer_len
            )));
        }
        Ok(())
    }
}

fn convert_material(m: &gltf::Material, unmodelled: &mut BTreeSet<String>) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, _] = pbr.base_color_factor();
    let strength = m.emissive_strength().unwrap_or(1.0);
    let e = m.emissive_factor();
    let sanitize = |v: Vec3| {
        if v.is_finite() {
            v.max(Vec3::ZERO)
        } else {
            Vec3::ZERO
        }
    };
    let mut note = |s: &str| {
        unmodelled.insert(s.to_string());
    };
    if pbr.base_color_texture().is_some() {
        note("baseColorTexture (the factor is used)");
    }
    if pbr.metallic_factor() > 0.0 {
        note("metallic (rendered as Lambert)");
    }
    if pbr.metallic_roughness_texture().is_some() {
        note("metallicRoughnessTexture");
    }
    let specular_off = m.specular().is_some_and(|s| s.specular_factor() == 0.0);
    if !specular_off && pbr.metallic_factor() < 1.0 {
        note("dielectric specular reflection (KHR_materials_specular specularFactor 0 makes a material Lambert)");
    }
    if m.normal_texture().is_some() {
        note("normalTexture");
    }
    if m.occlusion_texture().is_some() {
        note("occlusionTexture");
    }
    if m.emissive_texture().is_some() {
        note("emissiveTexture (the factor is used)");
    }
    if m.alpha_mode() != gltf::material::AlphaMode::Opaque {
        note("alphaMode (rendered opaque)");
    }
    if m.transmission().is_some() {
        note("KHR_materials_transmission");
    }
    if m.volume().is_some() {
        note("KHR_materials_volume");
    }
    if m.unlit() {
        note("KHR_materials_unlit");
    }
    if m.pbr_specular_glossiness().is_some() {
        note("KHR_materials_pbrSpecularGlossiness");
    }
    Material {
        name: m.name().unwrap_or("(unnamed)").to_string(),
        base_color: sanitize(Vec3::new(r, g, b)).min(Vec3::ONE),
        emission: sanitize(Vec3::from(e) * strength),
        double_sided: m.double_sided(),
    }
}

/// Textures are not modelled yet, but a missing image file is a broken scene (error),
/// and one that cannot be decoded (e.g. KTX2) is a warning: its factor is used.
fn check_images(
    doc: &gltf::Document,
    base: &Path,
    path: &Path,
    buffers: &[gltf::buffer::Data],
    warnings: &mut Vec<String>,
) -> Result<(), SceneError> {
    for image in doc.images() {
        let (label, result): (String, Result<(), String>) = match image.source() {
            gltf::image::Source::Uri { uri, .. } => {
                if uri.starts_with("data:") {
                    continue;
                }
                let file: PathBuf = base.join(percent_decode(uri));
                if !file.is_file() {
                    return Err(SceneError::Invalid {
                        path: path.to_path_buf(),
                        message: format!(
                            "image {} refers to {}, which does not exist",
                            image.index(),
                            file.display()
                        ),
                    });
                }
                let r = image::ImageReader::open(&file)
                    .map_err(|e| e.to_string())
                    .and_then(|r| r.with_guessed_format().map_err(|e| e.to_string()))
                    .and_then(|r| r.into_dimensions().map(|_| ()).map_err(|e| e.to_string()));
                (uri.to_string(), r)
            }
            gltf::image::Source::View { view, mime_type } => {
                let data = buffers
                    .get(view.buffer().index())
                    .map(|d| &d.0[..])
                    .unwrap_or(&[]);
                let end = view.offset().saturating_add(view.length());
                let r = if end <= data.len() {
                    image::ImageReader::new(std::io::Cursor::new(&data[view.offset()..end]))
                        .with_guessed_format()
                        .map_err(|e| e.to_string())
                        .and_then(|r| r.into_dimensions().map(|_| ()).map_err(|e| e.to_string()))
                } else {
                    Err("buffer view out of range".to_string())
                };
                (format!("embedded {mime_type}"), r)
            }
        };
        if let Err(e) = result {
            warnings.push(format!(
                "{}: image {} ({label}) cannot be decoded ({e}); textures are not modelled yet, so the \
                 material factor is used",
                path.display(),
                image.index()
            ));
        }
    }
    Ok(())
}

/// Decodes %XX escapes of a relative URI.
fn percent_decode(uri: &str) -> String {
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push(h * 16 + l);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}
