//! glTF 2.0 (.gltf and .glb) to a [`Scene`]: the default scene's node hierarchy in f64,
//! every triangle primitive (lists, strips and fans; points and lines are skipped with
//! one warning), Lambert + emission materials, KHR_lights_punctual lights, the cameras.
//! Skins and morph targets are read in the rest pose, with one warning each.
//! Every accessor is range-checked before it is read, so a broken file is an error that
//! names the file, never a panic.

use super::gltf_textures::{
    generate_tangents, sanitize_transform, transform_from_json, TextureTable,
};
use super::{
    AlphaMode, Camera, Material, Projection, PunctualKind, PunctualLight, Scene, SceneCamera,
    SceneError, SceneTriangle, TextureTransform, TriangleUv, Unmodelled,
};
use glam::{DMat3, DMat4, DVec3, Vec2, Vec3, Vec4};
use std::collections::{BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// Extensions pathregen models fully.
const MODELLED_EXTENSIONS: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_texture_transform",
    "KHR_lights_punctual",
];
/// Required extensions that change how geometry is stored: cannot be ignored.
const GEOMETRY_EXTENSIONS: &[&str] = &[
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_mesh_quantization",
];

/// Most triangles a scene may flatten to, node instancing included: 2^26 triangles are
/// 2.4 GB of GPU positions alone (and about 10 GB while loading), so more is almost
/// certainly a hostile file (a few kilobytes of nodes can instance one mesh millions of
/// times). Fuzz builds use a smaller limit to stay inside the fuzzer's memory cap.
#[allow(unexpected_cfgs)]
const MAX_TRIANGLES: u64 = if cfg!(fuzzing) { 1 << 20 } else { 1 << 26 };
/// Deepest node hierarchy accepted (the walk is iterative; this bounds hostile chains).
const MAX_NODE_DEPTH: usize = 1024;
/// Largest |coordinate| of a rebased vertex or camera position: the watertight
/// ray-triangle test multiplies three coordinates, which must stay inside f32 range.
pub const MAX_COORDINATE: f32 = 1e10;
/// Smallest extent of a scene (its bounding box's longest side): triangles of edge e
/// have areas and normals from squared lengths of about e^4, which single precision
/// keeps above 1e-38, so down to edges of 1e-9; a scene a thousand times larger than
/// that keeps its fine detail.
const MIN_EXTENT: f64 = 1e-6;

struct Loader<'a> {
    path: &'a Path,
    buffers: Vec<gltf::buffer::Data>,
    triangles: Vec<SceneTriangle>,
    world_positions: Vec<[DVec3; 3]>,
    /// Every usable camera node in node order, in world space.
    cameras: Vec<WorldCamera>,
    /// Camera nodes that cannot be used, with why.
    camera_warnings: Vec<String>,
    /// KHR_lights_punctual lights in node order, positions in world space (f64, before
    /// rebasing).
    punctual_lights: Vec<(PunctualLight, DVec3)>,
    default_material: Option<u32>,
    materials: Vec<Material>,
    /// Per triangle (as `triangles`) when a material samples textures, maps normals
    /// or uses alpha; else left empty.
    triangle_uvs: Option<Vec<TriangleUv>>,
    /// Primitives of mode POINTS or LINES* (distinct mesh primitives): skipped.
    skipped_primitives: usize,
    /// Distinct meshes with morph targets: rendered in their base shape.
    morphed_meshes: usize,
    /// Nodes with a skin: rendered in the rest pose.
    skinned_nodes: usize,
}

/// A camera node in world space (f64, before rebasing).
struct WorldCamera {
    name: String,
    position: DVec3,
    forward: DVec3,
    up: DVec3,
    yfov: f32,
    projection: Projection,
}

/// What an accessor is read as.
#[derive(Clone, Copy)]
enum AccessorKind {
    /// POSITION, NORMAL: float VEC3.
    Vec3,
    /// Indices: unsigned integer SCALAR.
    Index,
    /// COLOR_0: VEC3 or VEC4, float or normalized unsigned byte/short.
    Color,
    /// TEXCOORD_n: VEC2, float or normalized unsigned byte/short.
    TexCoord,
    /// TANGENT: float VEC4.
    Tangent,
}

/// What [`Loader::validate_mesh`] found in one mesh.
struct MeshCheck {
    triangles: u64,
    skipped_primitives: usize,
    has_morph_targets: bool,
}

/// Whether a primitive mode is drawn as triangles (lists, strips and fans).
fn is_triangles(mode: gltf::mesh::Mode) -> bool {
    use gltf::mesh::Mode;
    matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    )
}

/// Triangles of `mode` from an index list, counter-clockwise as the glTF spec
/// (§3.7.2.1) defines them: strips p_i = {v_i, v_(i+1+i%2), v_(i+2-i%2)} (every other
/// triangle swapped so all keep one winding), fans p_i = {v_(i+1), v_(i+2), v_0}.
fn triangle_list(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    use gltf::mesh::Mode;
    let n = idx.len();
    match mode {
        Mode::Triangles => idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [idx[i], idx[i + 1], idx[i + 2]]
                } else {
                    [idx[i], idx[i + 2], idx[i + 1]]
                }
            })
            .collect(),
        Mode::TriangleFan => (0..n.saturating_sub(2))
            .map(|i| [idx[i + 1], idx[i + 2], idx[0]])
            .collect(),
        _ => Vec::new(),
    }
}

/// Adds `w` unless the same text is already there (each warning is shown once).
pub(super) fn warn_once(warnings: &mut Vec<String>, w: String) {
    if !warnings.contains(&w) {
        warnings.push(w);
    }
}

/// How a glTF file may reach other files.
#[derive(Clone, Copy, Debug, Default)]
pub struct LoadOptions {
    /// Let buffer and image URIs name files outside the scene's folder (absolute paths,
    /// `..`, or links leading out). Off by default: a scene from elsewhere must not read
    /// arbitrary files.
    pub allow_external_files: bool,
}

/// Loads a .gltf or .glb file; its URIs must stay inside its folder.
pub fn load_gltf(path: &Path) -> Result<Scene, SceneError> {
    load_gltf_with(path, &LoadOptions::default())
}

/// [`load_gltf`] with options.
pub fn load_gltf_with(path: &Path, options: &LoadOptions) -> Result<Scene, SceneError> {
    let io = |source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    };
    // A folder or a device (a link to /dev/zero reads for ever) is no scene file.
    if !std::fs::metadata(path).map_err(io)?.is_file() {
        return Err(SceneError::Invalid {
            path: path.to_path_buf(),
            message: "is not a regular file".into(),
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    load_gltf_bytes_with(path, &bytes, options)
}

/// Loads glTF/GLB from memory; `path` names the file in errors and anchors relative URIs.
pub fn load_gltf_bytes(path: &Path, bytes: &[u8]) -> Result<Scene, SceneError> {
    load_gltf_bytes_with(path, bytes, &LoadOptions::default())
}

/// Whether a `data:` URI holds base64 after its `;base64,` marker, as glTF requires.
fn is_base64_data_uri(uri: &str) -> bool {
    uri.split_once(";base64,").is_some_and(|(_, b64)| {
        b64.bytes()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, b'+' | b'/' | b'='))
    })
}

/// The file a relative URI names inside `base`, or why it may not be read: outside the
/// folder (absolute, `..` leading out, or a link whose target is outside) unless allowed.
fn resolve_uri(base: &Path, uri: &str, options: &LoadOptions) -> Result<PathBuf, String> {
    let rel = Path::new(uri);
    let file = base.join(rel);
    if options.allow_external_files {
        return Ok(file);
    }
    let refuse = || {
        format!(
            "'{uri}' lies outside the scene's folder {}; external files are refused unless allowed",
            base.display()
        )
    };
    if rel.is_absolute() || rel.has_root() || uri.contains(':') {
        return Err(refuse());
    }
    // Lexically: `..` may not climb above the folder.
    let mut depth = 0i32;
    for c in rel.components() {
        match c {
            std::path::Component::ParentDir => depth -= 1,
            std::path::Component::Normal(_) => depth += 1,
            std::path::Component::CurDir => {}
            _ => return Err(refuse()),
        }
        if depth < 0 {
            return Err(refuse());
        }
    }
    // Through links: the file's real path must stay under the folder's.
    if let (Ok(real), Ok(real_base)) = (file.canonicalize(), base.canonicalize()) {
        if !real.starts_with(&real_base) {
            return Err(refuse());
        }
    }
    Ok(file)
}

/// [`load_gltf_bytes`] with options.
pub fn load_gltf_bytes_with(
    path: &Path,
    bytes: &[u8],
    options: &LoadOptions,
) -> Result<Scene, SceneError> {
    let invalid = |message: String| SceneError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let parse_error = |message: String| SceneError::Parse {
        path: path.to_path_buf(),
        message,
    };
    check_glb_header(bytes).map_err(parse_error)?;
    // glTF forbids a byte order mark before its JSON, but editors write one; JSON parsers
    // may ignore it (RFC 8259 §8.1), and so does this one.
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    // Parse, check what gltf-json's validation would index unchecked, then validate. The
    // unwind guard is a last resort for panics in the gltf crate that no check foresaw.
    let parsed = std::panic::catch_unwind(|| -> Result<gltf::Gltf, String> {
        let g = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| e.to_string())?;
        check_attribute_indices(g.document.as_json())?;
        validate_json(g.document.as_json())?;
        check_optional_fields(g.document.as_json())?;
        Ok(g)
    });
    let gltf = match parsed {
        Ok(Ok(g)) => g,
        Ok(Err(message)) => return Err(parse_error(message)),
        Err(_) => return Err(parse_error("the glTF parser failed on this input".into())),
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
                let decoded = percent_decode(uri).ok_or_else(|| {
                    invalid(format!(
                        "buffer {} has a URI that is not percent-encoded UTF-8",
                        buffer.index()
                    ))
                })?;
                let file = resolve_uri(base, &decoded, options)
                    .map_err(|e| invalid(format!("buffer {}: {e}", buffer.index())))?;
                if !file.is_file() {
                    let what = match file.exists() {
                        true => "which is not a regular file",
                        false => "which does not exist",
                    };
                    return Err(invalid(format!(
                        "buffer {} refers to {}, {what}",
                        buffer.index(),
                        file.display()
                    )));
                }
            } else if !is_base64_data_uri(uri) {
                return Err(invalid(format!(
                    "buffer {}: its data: URI is not ';base64,' followed by base64 text",
                    buffer.index()
                )));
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
    if doc.animations().next().is_some() {
        unmodelled.insert("animations (the static node transforms are rendered)".into());
    }
    let mut table = TextureTable::new(doc, path, &buffers, |uri| resolve_uri(base, uri, options))?;
    table.decode_all();
    let materials: Vec<Material> = doc
        .materials()
        .map(|m| convert_material(&m, &mut unmodelled, &mut table))
        .collect();
    let TextureTable {
        textures,
        warnings: mut texture_warnings,
        ..
    } = table;
    warnings.append(&mut texture_warnings);
    let needs_uvs = materials.iter().any(|m| {
        m.base_color_texture.is_some()
            || m.metallic_roughness_texture.is_some()
            || m.normal_texture.is_some()
            || m.emissive_texture.is_some()
            || m.alpha_mode != AlphaMode::Opaque
    });
    let features = features_used(doc);
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| invalid("contains no scene".into()))?;
    let mut loader = Loader {
        path,
        buffers,
        triangles: Vec::new(),
        world_positions: Vec::new(),
        cameras: Vec::new(),
        camera_warnings: Vec::new(),
        punctual_lights: Vec::new(),
        default_material: None,
        materials,
        triangle_uvs: needs_uvs.then(Vec::new),
        skipped_primitives: 0,
        morphed_meshes: 0,
        skinned_nodes: 0,
    };
    let instances = loader.flatten(&scene)?;
    // Validate every mesh once and count the triangles of all its instances before
    // reading any geometry, so instancing cannot make a small file allocate gigabytes.
    let mut mesh_triangles: HashMap<usize, u64> = HashMap::new();
    let mut total: u64 = 0;
    for (node, _) in &instances {
        if let Some(mesh) = node.mesh() {
            let n = match mesh_triangles.get(&mesh.index()) {
                Some(&n) => n,
                None => {
                    let check = loader.validate_mesh(&mesh)?;
                    loader.skipped_primitives += check.skipped_primitives;
                    loader.morphed_meshes += usize::from(check.has_morph_targets);
                    mesh_triangles.insert(mesh.index(), check.triangles);
                    check.triangles
                }
            };
            total = total.saturating_add(n);
        }
    }
    if total > MAX_TRIANGLES {
        return Err(invalid(format!(
            "the scene instances {total} triangles, more than the {MAX_TRIANGLES} pathregen supports"
        )));
    }
    for (node, world) in &instances {
        loader.visit(node, world, &mut unmodelled)?;
    }
    if loader.triangles.is_empty() {
        warnings.push(format!("{}: the scene has no triangles", path.display()));
    }
    if loader.skipped_primitives > 0 {
        warnings.push(format!(
            "{}: skipped {} point or line primitive{} (pathregen renders triangles only)",
            path.display(),
            loader.skipped_primitives,
            plural(loader.skipped_primitives)
        ));
    }
    if loader.skinned_nodes > 0 {
        warnings.push(format!(
            "{}: {} skinned mesh{} rendered in the rest pose (skins are not applied)",
            path.display(),
            loader.skinned_nodes,
            if loader.skinned_nodes == 1 {
                " is"
            } else {
                "es are"
            }
        ));
    }
    if loader.morphed_meshes > 0 {
        warnings.push(format!(
            "{}: {} mesh{} with morph targets rendered in the base shape (morph weights are \
             not applied)",
            path.display(),
            loader.morphed_meshes,
            if loader.morphed_meshes == 1 { "" } else { "es" }
        ));
    }

    // Rebase far-away scenes on their centre (in f64) so f32 keeps full precision.
    let (lo, hi) = loader.world_positions.iter().flatten().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let mut offset = DVec3::ZERO;
    let extent = (hi - lo).max_element();
    // (A scene collapsed to one point has no surface at all: its triangles are
    // degenerate, which the loader already handles.)
    if lo.x <= hi.x && extent > 0.0 && extent < MIN_EXTENT {
        return Err(invalid(format!(
            "the scene spans {extent:.2e} units after its node transforms: below {MIN_EXTENT:e}, \
             single precision loses its surfaces' areas and normals (squared edges \
             underflow); scale it up, e.g. with a root node's scale"
        )));
    }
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
        // Infinities here are f32 overflows of finite f64 world positions.
        if let Some(p) = t
            .positions
            .iter()
            .find(|p| !p.is_finite() || p.abs().max_element() > MAX_COORDINATE)
        {
            return Err(invalid(format!(
                "a vertex lies at {p} after its node transform (relative to the scene centre), \
                 beyond the +-{MAX_COORDINATE:e} pathregen can trace in single precision"
            )));
        }
    }
    warnings.append(&mut loader.camera_warnings);
    let mut cameras = Vec::new();
    for c in &loader.cameras {
        let position = (c.position - offset).as_vec3();
        if position.abs().max_element() > MAX_COORDINATE {
            warnings.push(format!(
                "{}: camera '{}' lies at {position} from the scene centre, beyond the \
                 +-{MAX_COORDINATE:e} pathregen can trace; it is left out",
                path.display(),
                c.name
            ));
            continue;
        }
        // Focus on the scene: its half diagonal plus the distance to its centre.
        let dist = if lo.x <= hi.x {
            (hi - lo).length().max(1e-9) * 0.5 + (c.position - (lo + hi) * 0.5).length()
        } else {
            1.0
        };
        cameras.push(SceneCamera {
            name: c.name.clone(),
            camera: Camera {
                position,
                target: position + c.forward.as_vec3() * dist as f32,
                up: c.up.as_vec3(),
                yfov: c.yfov,
                aperture_radius: 0.0,
                focus_distance: dist as f32,
                projection: c.projection,
            },
        });
    }
    let camera = cameras.first().map(|c| c.camera);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    let triangle_uvs = loader.triangle_uvs.take().unwrap_or_default();
    let mut out = Scene::new(&name, loader.triangles, loader.materials, camera);
    out.textures = textures;
    out.triangle_uvs = triangle_uvs;
    out.refresh_lights();
    out.world_offset = offset;
    out.cameras = cameras;
    out.unmodelled = Unmodelled(unmodelled);
    out.features = features;
    for (mut light, world) in loader.punctual_lights {
        light.position = (world - offset).as_vec3();
        if light.position.abs().max_element() > MAX_COORDINATE {
            warnings.push(format!(
                "{}: light '{}' lies at {} from the scene centre, beyond the \
                 +-{MAX_COORDINATE:e} pathregen can trace; it is left out",
                path.display(),
                light.name,
                light.position
            ));
            continue;
        }
        out.punctual_lights.push(light);
    }
    if out.lights.is_empty() && out.punctual_lights.is_empty() {
        warnings.push(format!("{}: {}", path.display(), super::UNLIT_WARNING));
    }
    out.warnings = warnings;
    Ok(out)
}

impl Loader<'_> {
    /// A KHR_lights_punctual light at its node: position from the translation, the
    /// direction it points along from -Z (the spec: scale and, for point lights,
    /// rotation only matter through the transform). Unusable values are left out with a
    /// warning.
    fn add_punctual_light(
        &mut self,
        node: &gltf::Node,
        light: &gltf::khr_lights_punctual::Light,
        world: &DMat4,
    ) {
        use gltf::khr_lights_punctual::Kind;
        let name = light
            .name()
            .or(node.name())
            .map(str::to_string)
            .unwrap_or_else(|| format!("light {}", light.index()));
        let mut leave_out = |why: &str| {
            self.camera_warnings.push(format!(
                "{}: light '{name}' (node {}) {why}; it is left out",
                self.path.display(),
                node.index()
            ));
        };
        let color = Vec3::from(light.color());
        let intensity = light.intensity();
        if !color.is_finite()
            || color.min_element() < 0.0
            || intensity.is_nan()
            || intensity < 0.0
            || !intensity.is_finite()
        {
            leave_out("has a negative or non-finite colour or intensity");
            return;
        }
        let kind = match light.kind() {
            Kind::Point => PunctualKind::Point,
            Kind::Directional => PunctualKind::Directional,
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let outer = outer_cone_angle;
                if !(outer > 0.0 && outer <= std::f32::consts::FRAC_PI_2 + 1e-6) {
                    leave_out("is a spot light whose outerConeAngle is not in (0, pi/2]");
                    return;
                }
                let inner = if inner_cone_angle.is_finite() {
                    inner_cone_angle.clamp(0.0, outer)
                } else {
                    0.0
                };
                PunctualKind::Spot {
                    inner_cone: inner,
                    outer_cone: outer.min(std::f32::consts::FRAC_PI_2),
                }
            }
        };
        let position = world.transform_point3(DVec3::ZERO);
        let direction = world.transform_vector3(-DVec3::Z).normalize_or_zero();
        if !position.is_finite() || (kind != PunctualKind::Point && direction == DVec3::ZERO) {
            leave_out("has a collapsed or non-finite transform");
            return;
        }
        // The spec: range > 0, point and spot lights only; anything else is infinite.
        let range = light
            .range()
            .filter(|r| *r > 0.0 && r.is_finite() && kind != PunctualKind::Directional);
        self.punctual_lights.push((
            PunctualLight {
                name,
                kind,
                position: Vec3::ZERO,
                direction: direction.as_vec3(),
                color,
                intensity,
                range,
            },
            position,
        ));
    }

    fn invalid(&self, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_path_buf(),
            message,
        }
    }

    /// The scene's nodes depth-first in document order with their world transforms,
    /// without recursion: rejects cycles, shared nodes, over-deep chains and non-finite
    /// transforms.
    fn flatten<'d>(
        &self,
        scene: &gltf::Scene<'d>,
    ) -> Result<Vec<(gltf::Node<'d>, DMat4)>, SceneError> {
        let mut out = Vec::new();
        let mut visited = HashSet::new();
        let roots: Vec<gltf::Node<'d>> = scene.nodes().collect();
        let mut stack: Vec<(gltf::Node<'d>, DMat4, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY, 1))
            .collect();
        while let Some((node, parent, depth)) = stack.pop() {
            if !visited.insert(node.index()) {
                return Err(self.invalid(format!(
                    "node {} is reached twice (the node hierarchy is not a tree)",
                    node.index()
                )));
            }
            if depth > MAX_NODE_DEPTH {
                return Err(self.invalid(format!(
                    "node {} is nested {depth} levels deep, more than the {MAX_NODE_DEPTH} \
                     pathregen supports",
                    node.index()
                )));
            }
            let local =
                DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
            let world = parent * local;
            if !world.is_finite() {
                return Err(
                    self.invalid(format!("node {} has a non-finite transform", node.index()))
                );
            }
            let children: Vec<gltf::Node<'d>> = node.children().collect();
            for child in children.into_iter().rev() {
                stack.push((child, world, depth + 1));
            }
            out.push((node, world));
        }
        Ok(out)
    }

    /// One node of [`Self::flatten`]'s list: its mesh's triangles and the first camera.
    fn visit(
        &mut self,
        node: &gltf::Node,
        world: &DMat4,
        unmodelled: &mut BTreeSet<String>,
    ) -> Result<(), SceneError> {
        if let Some(mesh) = node.mesh() {
            self.add_mesh(&mesh, world, unmodelled)?;
            self.skinned_nodes += usize::from(node.skin().is_some());
        }
        if let Some(light) = node.light() {
            self.add_punctual_light(node, &light, world);
        }
        if let Some(cam) = node.camera() {
            let name = node
                .name()
                .or(cam.name())
                .map(str::to_string)
                .unwrap_or_else(|| format!("camera {}", self.cameras.len()));
            let position = world.transform_point3(DVec3::ZERO);
            let forward = world.transform_vector3(-DVec3::Z).normalize_or_zero();
            let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
            let (projection, yfov, usable) = match cam.projection() {
                gltf::camera::Projection::Perspective(p) => (
                    Projection::Perspective,
                    p.yfov(),
                    p.yfov() > 0.0 && p.yfov() < std::f32::consts::PI,
                ),
                gltf::camera::Projection::Orthographic(o) => {
                    let ok = |m: f32| m > 0.0 && m.is_finite();
                    (
                        Projection::Orthographic {
                            xmag: o.xmag(),
                            ymag: o.ymag(),
                        },
                        45f32.to_radians(),
                        ok(o.xmag()) && ok(o.ymag()),
                    )
                }
            };
            if usable
                && forward != DVec3::ZERO
                && up != DVec3::ZERO
                && forward.cross(up) != DVec3::ZERO
            {
                self.cameras.push(WorldCamera {
                    name,
                    position,
                    forward,
                    up,
                    yfov,
                    projection,
                });
            } else {
                self.camera_warnings.push(format!(
                    "{}: camera '{name}' (node {}) is degenerate (a field of view outside \
                     (0, 180) degrees, an orthographic extent that is not positive, or a \
                     collapsed transform); it is left out",
                    self.path.display(),
                    node.index()
                ));
            }
        }
        Ok(())
    }

    /// Checks a mesh's triangle primitives (accessors in range, whole triangles) and
    /// counts their triangles, and the point and line primitives it skips; reads no
    /// vertex data.
    fn validate_mesh(&self, mesh: &gltf::Mesh) -> Result<MeshCheck, SceneError> {
        let mesh_name = mesh_name(mesh);
        let mut check = MeshCheck {
            triangles: 0,
            skipped_primitives: 0,
            has_morph_targets: false,
        };
        for prim in mesh.primitives() {
            let what = format!("{mesh_name} primitive {}", prim.index());
            if !is_triangles(prim.mode()) {
                check.skipped_primitives += 1;
                continue;
            }
            check.has_morph_targets |= prim.morph_targets().next().is_some();
            let pos_acc = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| self.invalid(format!("{what} has no POSITION attribute")))?;
            self.check_accessor(&pos_acc, &what, "POSITION", AccessorKind::Vec3)?;
            if let Some(a) = prim.get(&gltf::Semantic::Normals) {
                self.check_accessor(&a, &what, "NORMAL", AccessorKind::Vec3)?;
                if a.count() != pos_acc.count() {
                    return Err(self.invalid(format!(
                        "{what}: NORMAL has {} entries for {} positions",
                        a.count(),
                        pos_acc.count()
                    )));
                }
            }
            if let Some(a) = prim.get(&gltf::Semantic::Colors(0)) {
                self.check_accessor(&a, &what, "COLOR_0", AccessorKind::Color)?;
                if a.count() != pos_acc.count() {
                    return Err(self.invalid(format!(
                        "{what}: COLOR_0 has {} entries for {} positions",
                        a.count(),
                        pos_acc.count()
                    )));
                }
            }
            for (semantic, name, kind) in [
                (
                    gltf::Semantic::TexCoords(0),
                    "TEXCOORD_0",
                    AccessorKind::TexCoord,
                ),
                (
                    gltf::Semantic::TexCoords(1),
                    "TEXCOORD_1",
                    AccessorKind::TexCoord,
                ),
                (gltf::Semantic::Tangents, "TANGENT", AccessorKind::Tangent),
            ] {
                if let Some(a) = prim.get(&semantic) {
                    self.check_accessor(&a, &what, name, kind)?;
                    if a.count() != pos_acc.count() {
                        return Err(self.invalid(format!(
                            "{what}: {name} has {} entries for {} positions",
                            a.count(),
                            pos_acc.count()
                        )));
                    }
                }
            }
            let count = match prim.indices() {
                Some(a) => {
                    self.check_accessor(&a, &what, "indices", AccessorKind::Index)?;
                    a.count()
                }
                None => pos_acc.count(),
            };
            let triangles = if prim.mode() == gltf::mesh::Mode::Triangles {
                if !count.is_multiple_of(3) {
                    return Err(self.invalid(format!(
                        "{what}: {count} indices is not a whole number of triangles"
                    )));
                }
                count / 3
            } else {
                count.saturating_sub(2) // strips and fans
            };
            check.triangles = check.triangles.saturating_add(triangles as u64);
        }
        Ok(check)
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
        let m = convert_material_factors(material, unmodelled);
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
        let mesh_name = mesh_name(mesh);
        let normal_matrix = DMat3::from_mat4(*world).inverse().transpose();
        let flip = DMat3::from_mat4(*world).determinant() < 0.0;
        for prim in mesh.primitives() {
            if !is_triangles(prim.mode()) {
                continue; // counted and warned about by validate_mesh
            }
            let what = format!("{mesh_name} primitive {}", prim.index());
            let material = self.material_index(&prim.material(), unmodelled);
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
            // COLOR_0 multiplies the base colour; its alpha the material's alpha.
            let colors_rgba: Option<Vec<Vec4>> = reader
                .read_colors(0)
                .map(|c| c.into_rgba_f32().map(Vec4::from).collect());
            let colors: Option<Vec<Vec3>> = colors_rgba
                .as_ref()
                .map(|c| c.iter().map(|c| c.truncate()).collect());
            if let Some(v) = colors_rgba
                .as_ref()
                .and_then(|c| c.iter().position(|c| !c.is_finite()))
            {
                return Err(self.invalid(format!(
                    "{what}: vertex {v} has a non-finite (NaN or Inf) COLOR_0"
                )));
            }
            let indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if let Some(&bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(self.invalid(format!(
                    "{what}: index {bad} is past the vertex count {}",
                    positions.len()
                )));
            }
            let vertex_uvs = if self.triangle_uvs.is_some() {
                let m = &self.materials[material as usize];
                Some(self.read_vertex_uvs(
                    &reader,
                    m,
                    &positions,
                    normals.as_deref(),
                    &prim,
                    &indices,
                    world,
                ))
            } else {
                None
            };
            let world_pos: Vec<DVec3> = positions
                .iter()
                .map(|p| world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)))
                .collect();
            for tri in triangle_list(prim.mode(), &indices) {
                let mut ids = tri.map(|i| i as usize);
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
                let c = ids.map(|i| {
                    colors
                        .as_ref()
                        .map_or(Vec3::ONE, |c| c[i].clamp(Vec3::ZERO, Vec3::ONE))
                });
                if let (Some(out), Some(v)) = (self.triangle_uvs.as_mut(), vertex_uvs.as_ref()) {
                    out.push(TriangleUv {
                        uv: [ids.map(|i| v.uv[0][i]), ids.map(|i| v.uv[1][i])],
                        tangents: ids.map(|i| v.tangents.get(i).copied().unwrap_or(Vec4::ZERO)),
                        alpha: ids
                            .map(|i| colors_rgba.as_ref().map_or(1.0, |c| c[i].w.clamp(0.0, 1.0))),
                    });
                }
                self.world_positions.push(w);
                self.triangles.push(SceneTriangle {
                    positions: [Vec3::ZERO; 3],
                    normals: n,
                    colors: c,
                    material,
                });
            }
        }
        Ok(())
    }

    /// A primitive's TEXCOORD_0/1 (0 where absent) and world-space tangents: TANGENT
    /// from the file, generated from the normal map's UV set when the material maps
    /// normals and the file has none, else zero.
    #[allow(clippy::too_many_arguments)]
    fn read_vertex_uvs<'s, F>(
        &self,
        reader: &gltf::mesh::Reader<'s, 's, F>,
        material: &Material,
        positions: &[[f32; 3]],
        normals: Option<&[[f32; 3]]>,
        prim: &gltf::Primitive,
        indices: &[u32],
        world: &DMat4,
    ) -> VertexUvs
    where
        F: Clone + Fn(gltf::Buffer<'s>) -> Option<&'s [u8]>,
    {
        let n = positions.len();
        let sanitize = |v: [f32; 2]| {
            let v = Vec2::from(v);
            if v.is_finite() {
                v
            } else {
                Vec2::ZERO
            }
        };
        let uv: [Vec<Vec2>; 2] = [0, 1].map(|set| {
            reader
                .read_tex_coords(set)
                .map(|t| t.into_f32().map(sanitize).collect::<Vec<_>>())
                .filter(|t| t.len() == n)
                .unwrap_or_else(|| vec![Vec2::ZERO; n])
        });
        let local: Option<Vec<[f32; 4]>> = match reader.read_tangents() {
            Some(t) => Some(t.collect()),
            None => material.normal_texture.map(|r| {
                let set: Vec<[f32; 2]> = uv[r.texcoord.min(1) as usize]
                    .iter()
                    .map(|v| v.to_array())
                    .collect();
                generate_tangents(
                    positions,
                    normals,
                    &set,
                    &triangle_list(prim.mode(), indices),
                )
            }),
        };
        let m = DMat3::from_mat4(*world);
        let sign = if m.determinant() < 0.0 { -1.0 } else { 1.0 };
        let tangents = local
            .map(|ts| {
                ts.iter()
                    .map(|t| {
                        let v = (m * DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64))
                            .normalize_or_zero()
                            .as_vec3();
                        let w = if t[3] < 0.0 { -sign } else { sign } as f32;
                        if v.is_finite() {
                            Vec4::from((v, w))
                        } else {
                            Vec4::ZERO
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        VertexUvs { uv, tangents }
    }

    /// Checks an accessor's type for its use, and that its bytes lie inside its buffer
    /// view and buffer.
    fn check_accessor(
        &self,
        acc: &gltf::Accessor,
        what: &str,
        attribute: &str,
        kind: AccessorKind,
    ) -> Result<(), SceneError> {
        use gltf::accessor::{DataType, Dimensions};
        let name = format!("{what}: {attribute} (accessor {})", acc.index());
        if acc.sparse().is_some() {
            return Err(self.invalid(format!(
                "{name} is sparse, which pathregen does not support"
            )));
        }
        let (dims_ok, expected) = match kind {
            AccessorKind::Vec3 => (acc.dimensions() == Dimensions::Vec3, "Vec3"),
            AccessorKind::Index => (acc.dimensions() == Dimensions::Scalar, "Scalar"),
            AccessorKind::Color => (
                matches!(acc.dimensions(), Dimensions::Vec3 | Dimensions::Vec4),
                "Vec3 or Vec4",
            ),
            AccessorKind::TexCoord => (acc.dimensions() == Dimensions::Vec2, "Vec2"),
            AccessorKind::Tangent => (acc.dimensions() == Dimensions::Vec4, "Vec4"),
        };
        if !dims_ok {
            return Err(self.invalid(format!(
                "{name} has type {:?}, expected {expected}",
                acc.dimensions()
            )));
        }
        let float = acc.data_type() == DataType::F32;
        let type_ok = match kind {
            AccessorKind::Vec3 | AccessorKind::Tangent => float,
            AccessorKind::Index => matches!(
                acc.data_type(),
                DataType::U8 | DataType::U16 | DataType::U32
            ),
            // glTF: float, or unsigned byte/short normalized.
            AccessorKind::Color | AccessorKind::TexCoord => {
                float
                    || (acc.normalized() && matches!(acc.data_type(), DataType::U8 | DataType::U16))
            }
        };
        if !type_ok {
            return Err(self.invalid(format!(
                "{name} has component type {:?}{}",
                acc.data_type(),
                if acc.normalized() {
                    " (normalized)"
                } else {
                    ""
                }
            )));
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
        if count == 0 {
            // glTF requires count >= 1; the gltf crate's reader computes `count - 1`.
            return Err(self.invalid(format!("{name} has count 0")));
        }
        {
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

/// TEXCOORD_0/1 and world tangents of one primitive's vertices.
struct VertexUvs {
    uv: [Vec<Vec2>; 2],
    /// Empty when the primitive needs none.
    tangents: Vec<Vec4>,
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

fn mesh_name(mesh: &gltf::Mesh) -> String {
    mesh.name()
        .map(|n| format!("mesh '{n}'"))
        .unwrap_or_else(|| format!("mesh {}", mesh.index()))
}

/// The glTF features a file uses, by name (what `pathregen info` lists).
fn features_used(doc: &gltf::Document) -> BTreeSet<String> {
    use gltf::mesh::Mode;
    let mut f = BTreeSet::new();
    let mut add = |s: &str| {
        f.insert(s.to_string());
    };
    for ext in doc.extensions_used() {
        add(&format!("extension {ext}"));
    }
    for mesh in doc.meshes() {
        for prim in mesh.primitives() {
            add(match prim.mode() {
                Mode::Triangles => "triangle lists",
                Mode::TriangleStrip => "triangle strips",
                Mode::TriangleFan => "triangle fans",
                Mode::Points => "points",
                Mode::Lines | Mode::LineLoop | Mode::LineStrip => "lines",
            });
            if prim.indices().is_some() {
                add("indexed geometry");
            }
            for (semantic, _) in prim.attributes() {
                match semantic {
                    gltf::Semantic::Normals => add("vertex normals (NORMAL)"),
                    gltf::Semantic::Tangents => add("tangents (TANGENT)"),
                    gltf::Semantic::Colors(0) => add("vertex colours (COLOR_0)"),
                    gltf::Semantic::TexCoords(_) => add("texture coordinates (TEXCOORD_n)"),
                    gltf::Semantic::Joints(_) | gltf::Semantic::Weights(_) => {
                        add("skinning attributes (JOINTS_n, WEIGHTS_n)")
                    }
                    _ => {}
                }
            }
            if prim.morph_targets().next().is_some() {
                add("morph targets");
            }
        }
    }
    if doc.skins().next().is_some() {
        add("skins");
    }
    if doc.animations().next().is_some() {
        add("animations");
    }
    if doc.textures().next().is_some() {
        add("textures");
    }
    for cam in doc.cameras() {
        add(match cam.projection() {
            gltf::camera::Projection::Perspective(_) => "perspective cameras",
            gltf::camera::Projection::Orthographic(_) => "orthographic cameras",
        });
    }
    for m in doc.materials() {
        if m.double_sided() {
            add("double-sided materials");
        }
        if m.emissive_factor().iter().any(|&c| c > 0.0) {
            add("emissive materials");
        }
        if m.alpha_mode() != gltf::material::AlphaMode::Opaque {
            add("alpha blending or masking");
        }
    }
    let mut uses = HashMap::new();
    for node in doc.nodes() {
        if let Some(mesh) = node.mesh() {
            *uses.entry(mesh.index()).or_insert(0usize) += 1;
        }
        if node.children().next().is_some() {
            add("node hierarchy");
        }
    }
    if uses.values().any(|&n| n > 1) {
        add("instancing (a mesh on several nodes)");
    }
    f
}

/// A glTF material with its textures (those whose image is unusable keep the factor).
fn convert_material(
    m: &gltf::Material,
    unmodelled: &mut BTreeSet<String>,
    table: &mut TextureTable,
) -> Material {
    let mut out = convert_material_factors(m, unmodelled);
    let pbr = m.pbr_metallic_roughness();
    let name = out.name.clone();
    let mut info = |i: Option<gltf::texture::Info>, srgb: bool, slot: &str| {
        let i = i?;
        let tt = i.texture_transform();
        let transform = tt.as_ref().map(|t| {
            sanitize_transform(TextureTransform {
                offset: t.offset(),
                rotation: t.rotation(),
                scale: t.scale(),
            })
        });
        let slot = format!("material '{name}' {slot}");
        table.texture_ref(
            &i.texture(),
            i.tex_coord(),
            transform,
            tt.and_then(|t| t.tex_coord()),
            srgb,
            &slot,
        )
    };
    out.base_color_texture = info(pbr.base_color_texture(), true, "baseColorTexture");
    out.metallic_roughness_texture = info(
        pbr.metallic_roughness_texture(),
        false,
        "metallicRoughnessTexture",
    );
    out.emissive_texture = info(m.emissive_texture(), true, "emissiveTexture");
    if let Some(n) = m.normal_texture() {
        let (transform, texcoord) = n
            .extension_value("KHR_texture_transform")
            .map(transform_from_json)
            .map_or((None, None), |(t, c)| (Some(t), c));
        let slot = format!("material '{name}' normalTexture");
        out.normal_texture = table.texture_ref(
            &n.texture(),
            n.tex_coord(),
            transform,
            texcoord,
            false,
            &slot,
        );
        out.normal_scale = if n.scale().is_finite() {
            n.scale()
        } else {
            1.0
        };
    }
    out
}

/// A glTF material's factors alone (textures none).
fn convert_material_factors(m: &gltf::Material, unmodelled: &mut BTreeSet<String>) -> Material {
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
    if m.occlusion_texture().is_some() {
        // Path tracing computes occlusion; baked AO would darken it twice (README).
        note("occlusionTexture (ignored: the path tracer computes occlusion itself)");
    }
    if m.volume().is_some_and(|v| v.thickness_texture().is_some()) {
        // The path tracer measures the distance inside; thickness is only a hint.
        note("KHR_materials_volume thicknessTexture (ignored: distances are traced)");
    }
    if m.unlit() {
        note("KHR_materials_unlit");
    }
    if m.pbr_specular_glossiness().is_some() {
        note("KHR_materials_pbrSpecularGlossiness");
    }
    let unit = |x: f32, default: f32| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            default
        }
    };
    let (specular, specular_color) = match m.specular() {
        Some(s) => (
            unit(s.specular_factor(), 1.0),
            sanitize(Vec3::from(s.specular_color_factor())),
        ),
        None => (1.0, Vec3::ONE),
    };
    let ior = m
        .ior()
        .filter(|i| i.is_finite() && *i >= 1.0)
        .unwrap_or(1.5);
    Material {
        name: m.name().unwrap_or("(unnamed)").to_string(),
        base_color: sanitize(Vec3::new(r, g, b)).min(Vec3::ONE),
        alpha: unit(pbr.base_color_factor()[3], 1.0),
        alpha_mode: match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                cutoff: m.alpha_cutoff().unwrap_or(0.5),
            },
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        },
        metallic: unit(pbr.metallic_factor(), 1.0),
        roughness: unit(pbr.roughness_factor(), 1.0),
        ior,
        specular,
        specular_color,
        transmission: m
            .transmission()
            .map_or(0.0, |t| unit(t.transmission_factor(), 0.0)),
        emission: sanitize(Vec3::from(e) * strength),
        double_sided: m.double_sided(),
        ..volume(m)
    }
}

/// KHR_materials_volume: thicknessFactor 0 (or no extension) is thin-walled; otherwise
/// the mesh is a closed solid, wound outward, with attenuationColor (clamped to [0, 1])
/// over attenuationDistance (positive; infinity without: no absorption).
fn volume(m: &gltf::Material) -> Material {
    let Some(v) = m.volume() else {
        return Material::default();
    };
    let thickness = v.thickness_factor();
    let thickness = if thickness.is_finite() {
        thickness.max(0.0)
    } else {
        0.0
    };
    let c = Vec3::from(v.attenuation_color());
    let distance = v.attenuation_distance();
    Material {
        thin_walled: thickness == 0.0,
        thickness,
        attenuation_color: if c.is_finite() {
            c.clamp(Vec3::ZERO, Vec3::ONE)
        } else {
            Vec3::ONE
        },
        attenuation_distance: if distance > 0.0 {
            distance
        } else {
            f32::INFINITY
        },
        ..Material::default()
    }
}

/// gltf-json's validation reads each primitive's POSITION accessor by index before it
/// checks that the index exists (a panic); check every attribute index first.
fn check_attribute_indices(root: &gltf::json::Root) -> Result<(), String> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    let semantic = match semantic {
                        gltf::json::validation::Checked::Valid(s) => s.to_string(),
                        gltf::json::validation::Checked::Invalid => "(unknown)".into(),
                    };
                    return Err(format!(
                        "mesh {m} primitive {p}: attribute {semantic} refers to accessor {}, but \
                         there are {} accessors",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Fields that gltf-json's validation lets be absent but the gltf crate's accessors
/// unwrap (`Camera::projection`, `Image::source`).
fn check_optional_fields(root: &gltf::json::Root) -> Result<(), String> {
    use gltf::json::camera::Type;
    use gltf::json::validation::Checked;
    for (i, cam) in root.cameras.iter().enumerate() {
        let present = match cam.type_ {
            Checked::Valid(Type::Perspective) => cam.perspective.is_some(),
            Checked::Valid(Type::Orthographic) => cam.orthographic.is_some(),
            Checked::Invalid => false,
        };
        if !present {
            return Err(format!(
                "camera {i} lacks the projection object its \"type\" names"
            ));
        }
    }
    for (i, image) in root.images.iter().enumerate() {
        if image.buffer_view.is_some() {
            if image.mime_type.is_none() {
                return Err(format!(
                    "image {i} is stored in a buffer view but has no mimeType"
                ));
            }
        } else if image.uri.is_none() {
            return Err(format!("image {i} has neither a uri nor a bufferView"));
        }
    }
    Ok(())
}

/// The gltf crate's own validation (index ranges, required fields), as `Gltf::from_slice`
/// runs it.
fn validate_json(root: &gltf::json::Root) -> Result<(), String> {
    use gltf::json::validation::Validate;
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        errors.push((path(), error))
    });
    if errors.is_empty() {
        Ok(())
    } else {
        Err(gltf::Error::Validation(errors).to_string())
    }
}

/// Checks a GLB container's header and chunk lengths against the bytes there are, so a
/// truncated or lying file is an error that says so (and the gltf crate, whose header
/// arithmetic can underflow, only ever sees consistent lengths). Not GLB: no check.
fn check_glb_header(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let u32_at = |i: usize| -> Option<usize> {
        let b = bytes.get(i..i + 4)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let (Some(version), Some(length), Some(json_len)) = (u32_at(4), u32_at(8), u32_at(12)) else {
        return Err(format!(
            "GLB file of {} bytes is shorter than its 20-byte header (truncated file?)",
            bytes.len()
        ));
    };
    if version != 2 {
        return Err(format!(
            "GLB version {version}; only version 2 is supported"
        ));
    }
    if length < 20 || length > bytes.len() {
        return Err(format!(
            "GLB header declares {length} bytes but the file has {} (truncated file?)",
            bytes.len()
        ));
    }
    if bytes.get(16..20) != Some(b"JSON".as_slice()) {
        return Err("the first GLB chunk is not JSON".into());
    }
    // Chunks are bounded by the bytes there are (as the gltf crate reads them), so a
    // file whose header undercounts its length still loads.
    let json_end = 20usize.saturating_add(json_len);
    if json_end > bytes.len() {
        return Err(format!(
            "GLB JSON chunk declares {json_len} bytes but only {} follow (truncated file?)",
            bytes.len() - 20
        ));
    }
    let rest = bytes.len() - json_end;
    if rest == 0 {
        return Ok(());
    }
    let bin_len = match u32_at(json_end) {
        Some(n) if rest >= 8 => n,
        _ => return Err("the GLB file ends inside a chunk header (truncated file?)".into()),
    };
    if bytes.get(json_end + 4..json_end + 8) != Some(b"BIN\0".as_slice()) {
        return Err("the second GLB chunk is not BIN".into());
    }
    if bin_len > rest - 8 {
        return Err(format!(
            "GLB BIN chunk declares {bin_len} bytes but only {} follow (truncated file?)",
            rest - 8
        ));
    }
    Ok(())
}

/// Decodes %XX escapes of a relative URI; `None` if the result is not UTF-8 (which the
/// gltf crate's importer would panic on).
pub(super) fn percent_decode(uri: &str) -> Option<String> {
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
    String::from_utf8(out).ok()
}
