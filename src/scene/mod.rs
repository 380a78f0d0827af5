//! Scenes as flat triangle arrays with materials, area lights and a camera; glTF
//! loading, the built-in Cornell box and the BVH. Nothing here knows Vulkan.

mod builtin;
pub mod bvh;
mod camera;
mod emitters;
mod features;
mod framing;
mod generated;
mod gltf_loader;
mod gltf_textures;

pub use builtin::cornell_box;
pub use bvh::{BvhBuild, BvhPreset, BvhStats, SceneBvh, MAX_LEAF_TRIANGLES};
pub use camera::{Camera, Projection, SceneCamera};
pub use emitters::{
    direction_to_uv, luminance, srgb_to_linear, uv_to_direction, Environment,
    EnvironmentDistribution, EnvironmentMap, PunctualKind, PunctualLight, Sampler, Texture, Wrap,
    MAX_ENVIRONMENT_TEXELS,
};
pub use features::ShadingFeatures;
pub use framing::Framing;
pub use generated::{sphere_lattice, Lcg};
pub use gltf_loader::{
    load_gltf, load_gltf_bytes, load_gltf_bytes_with, load_gltf_with, LoadOptions, MAX_COORDINATE,
};

use glam::{DVec3, Vec2, Vec3, Vec4};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// Errors of scene loading: each names the file and the problem.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a valid glTF/GLB file: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("{scene}: no camera '{key}' ({available})")]
    NoSuchCamera {
        scene: String,
        key: String,
        available: String,
    },
}

/// How a material's alpha (base colour alpha times its texture's) is used (glTF alphaMode).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AlphaMode {
    #[default]
    Opaque,
    /// Cut out where alpha < cutoff (tested during traversal).
    Mask { cutoff: f32 },
    /// Stochastic transparency: a ray passes with probability 1 - alpha.
    Blend,
}

/// KHR_texture_transform: uv' = translate(offset) rotate(rotation) scale(scale) uv.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    pub offset: [f32; 2],
    pub rotation: f32,
    pub scale: [f32; 2],
}

impl Default for TextureTransform {
    fn default() -> Self {
        Self {
            offset: [0.0, 0.0],
            rotation: 0.0,
            scale: [1.0, 1.0],
        }
    }
}

impl TextureTransform {
    /// The affine map as uv' = uv.x * m0 + uv.y * m1 + offset: scale, then rotate by
    /// `rotation` counter-clockwise as seen on the image (v points down), then offset.
    /// The rotation's columns are (cos, -sin) and (sin, cos), as the extension's
    /// example (offset [0, 1], rotation pi/2, scale 0.5 selects the lower left
    /// quadrant) and the Khronos sample viewer have it.
    pub fn matrix(&self) -> (Vec2, Vec2, Vec2) {
        let (s, c) = self.rotation.sin_cos();
        (
            Vec2::new(c, -s) * self.scale[0],
            Vec2::new(s, c) * self.scale[1],
            Vec2::from(self.offset),
        )
    }

    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let (m0, m1, offset) = self.matrix();
        uv.x * m0 + uv.y * m1 + offset
    }
}

/// A material's use of a texture: which of [`Scene::textures`], which TEXCOORD_n, and
/// its transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    pub texture: u32,
    pub texcoord: u32,
    pub transform: TextureTransform,
}

/// The glTF 2.0 metallic-roughness material (spec Appendix B) with the extensions
/// pathregen renders: KHR_materials_emissive_strength, _specular, _ior, _transmission.
/// Factors are linear; textures multiply them. With metallic 0 and specular 0 it is
/// exactly Lambert (base colour / pi).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// baseColorFactor RGB (linear), clamped to [0, 1].
    pub base_color: Vec3,
    /// baseColorFactor alpha.
    pub alpha: f32,
    pub alpha_mode: AlphaMode,
    pub metallic: f32,
    /// Perceptual roughness (alpha_GGX = roughness²).
    pub roughness: f32,
    /// Index of refraction of the dielectric (KHR_materials_ior; 1.5 without).
    pub ior: f32,
    /// KHR_materials_specular: specularFactor and specularColorFactor (1 and white
    /// without). 0 turns the dielectric's specular layer off.
    pub specular: f32,
    pub specular_color: Vec3,
    /// KHR_materials_transmission: transmissionFactor (0 without).
    pub transmission: f32,
    /// KHR_materials_volume absent or thicknessFactor 0: a transmissive surface is an
    /// infinitely thin wall (the extension's thin-walled BTDF). Otherwise the mesh
    /// bounds a solid dielectric (closed, wound outward): light refracts at its
    /// surface and is absorbed inside (Beer-Lambert).
    pub thin_walled: bool,
    /// KHR_materials_volume thicknessFactor (0 without; kept for reference: the path
    /// tracer measures the distance travelled inside instead).
    pub thickness: f32,
    /// KHR_materials_volume attenuationColor and attenuationDistance: white light
    /// travelling `attenuation_distance` inside keeps `attenuation_color` (white and
    /// infinity without: no absorption).
    pub attenuation_color: Vec3,
    pub attenuation_distance: f32,
    /// Emitted radiance: emissiveFactor x KHR_materials_emissive_strength.
    pub emission: Vec3,
    pub double_sided: bool,
    pub base_color_texture: Option<TextureRef>,
    /// Roughness in G, metalness in B (glTF).
    pub metallic_roughness_texture: Option<TextureRef>,
    pub normal_texture: Option<TextureRef>,
    pub normal_scale: f32,
    pub emissive_texture: Option<TextureRef>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: String::new(),
            base_color: Vec3::ONE,
            alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
            metallic: 0.0,
            roughness: 1.0,
            ior: 1.5,
            specular: 0.0,
            specular_color: Vec3::ONE,
            transmission: 0.0,
            thin_walled: true,
            thickness: 0.0,
            attenuation_color: Vec3::ONE,
            attenuation_distance: f32::INFINITY,
            emission: Vec3::ZERO,
            double_sided: false,
            base_color_texture: None,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emissive_texture: None,
        }
    }
}

impl Material {
    /// A Lambertian material (metallic 0, no specular layer).
    pub fn diffuse(name: &str, base_color: Vec3) -> Self {
        Self {
            name: name.to_string(),
            base_color,
            ..Self::default()
        }
    }

    /// Hemispherical albedo (per channel) of the glTF BSDF (glsl/bsdf.glsl) with the
    /// base colour tinted by `tint` (vertex colours): the light it reflects or passes
    /// on, averaged over cosine-weighted incidence. An approximation: Schlick's Fresnel
    /// is averaged exactly, F̄ = f0 + (1 - f0) / 21; the GGX lobes are taken as
    /// lossless (their single-scattering loss, up to 70% for roughness 1 at normal
    /// incidence, is not subtracted) and the diffuse base is weighted by
    /// 1 - specular max(F̄). Transmitted light counts (the path goes on). Lambert
    /// (metallic 0, specular 0) gives the base colour exactly.
    pub fn albedo(&self, tint: Vec3) -> Vec3 {
        let c = (self.base_color * tint).clamp(Vec3::ZERO, Vec3::ONE);
        if self.metallic == 0.0 && self.specular == 0.0 {
            return c;
        }
        let r = (self.ior - 1.0) / (self.ior + 1.0);
        let f0 = (r * r * self.specular_color).min(Vec3::ONE);
        let dielectric = f0 + (Vec3::ONE - f0) / 21.0;
        let metal = c + (Vec3::ONE - c) / 21.0;
        let m = self.metallic;
        let base = (1.0 - m) * (1.0 - self.specular * dielectric.max_element());
        (1.0 - m) * self.specular * dielectric + m * metal + base * c
    }

    /// The largest channel of [`Self::albedo`] (untinted), in [0, 1].
    pub fn reflectance(&self) -> f32 {
        clamp_reflectance(self.albedo(Vec3::ONE).max_element())
    }

    /// Whether the material is a solid dielectric volume: transmissive and not
    /// thin-walled (KHR_materials_volume with thicknessFactor > 0).
    pub fn is_volume(&self) -> bool {
        self.transmission > 0.0 && !self.thin_walled
    }

    /// The absorption coefficient inside the volume per unit length,
    /// sigma_a = -ln(attenuationColor) / attenuationDistance (KHR_materials_volume:
    /// transmittance attenuationColor^(d / attenuationDistance) = exp(-sigma_a d)); 0
    /// for no absorption. A black attenuation colour is taken as 1e-6 so that
    /// sigma_a stays finite.
    pub fn absorption(&self) -> Vec3 {
        if !self.is_volume() || !(self.attenuation_distance.is_finite()) {
            return Vec3::ZERO;
        }
        let c = self.attenuation_color.clamp(Vec3::splat(1e-6), Vec3::ONE);
        Vec3::new(-c.x.ln(), -c.y.ln(), -c.z.ln()) / self.attenuation_distance
    }

    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0
    }

    /// Whether its factors make a GGX lobe a perfect mirror or pass-through (alpha =
    /// roughness² below glsl/bsdf.glsl's BSDF_DELTA_ALPHA, the same 1e-3).
    pub fn has_delta_lobe(&self) -> bool {
        const BSDF_DELTA_ALPHA: f32 = 1e-3;
        let glossy = self.metallic > 0.0 || self.specular > 0.0 || self.transmission > 0.0;
        glossy && self.roughness * self.roughness < BSDF_DELTA_ALPHA
    }
}

fn clamp_reflectance(r: f32) -> f32 {
    if r.is_finite() {
        r.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// A triangle in scene order: positions (counter-clockwise seen from its front),
/// vertex normals, vertex colours and a material index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneTriangle {
    pub positions: [Vec3; 3],
    pub normals: [Vec3; 3],
    /// Linear RGB in [0, 1] that multiplies the material's base colour, interpolated
    /// over the triangle (glTF COLOR_0); white where the mesh has none.
    pub colors: [Vec3; 3],
    pub material: u32,
}

/// What textures need of a triangle: texture coordinates, tangents and COLOR_0 alpha
/// at its three vertices ([`Scene::triangle_uvs`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleUv {
    /// TEXCOORD_0 and TEXCOORD_1 (0 where the mesh has none).
    pub uv: [[Vec2; 3]; 2],
    /// World-space tangent (xyz, unit) and bitangent sign (w: B = w N x T); zero where
    /// the mesh needs none.
    pub tangents: [Vec4; 3],
    /// COLOR_0 alpha (1 without).
    pub alpha: [f32; 3],
}

impl Default for TriangleUv {
    fn default() -> Self {
        Self {
            uv: [[Vec2::ZERO; 3]; 2],
            tangents: [Vec4::ZERO; 3],
            alpha: [1.0; 3],
        }
    }
}

impl TriangleUv {
    /// TEXCOORD_`set` at barycentrics (b1, b2).
    pub fn uv_at(&self, set: u32, b1: f32, b2: f32) -> Vec2 {
        let t = &self.uv[set.min(1) as usize];
        t[0] * (1.0 - b1 - b2) + t[1] * b1 + t[2] * b2
    }
}

impl SceneTriangle {
    /// The triangle's reflectance under `material`: the largest channel of the
    /// material's albedo with the triangle's mean vertex colour ([`Material::albedo`]),
    /// in [0, 1] (the mean reflectance of §3.3 weights this by area).
    pub fn reflectance(&self, material: &Material) -> f32 {
        let mean_color = (self.colors[0] + self.colors[1] + self.colors[2]) / 3.0;
        clamp_reflectance(material.albedo(mean_color).max_element())
    }

    pub fn area(&self) -> f32 {
        let [a, b, c] = self.positions;
        0.5 * (b - a).cross(c - a).length()
    }
    pub fn geometric_normal(&self) -> Vec3 {
        let [a, b, c] = self.positions;
        (b - a).cross(c - a).normalize_or_zero()
    }
}

/// An emissive triangle, for next-event estimation chosen by power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    pub triangle: u32,
    pub area: f32,
    /// Emitted power (W, mean over RGB): L * area * pi, twice that if double-sided (in
    /// double precision: the brightest radiance single precision holds overflows it).
    pub power: f64,
}

/// Material features a scene uses that pathregen does not model yet, one per name.
#[derive(Clone, Debug, Default)]
pub struct Unmodelled(pub BTreeSet<String>);

/// A scene ready for the BVH builder and the renderer.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub triangles: Vec<SceneTriangle>,
    pub materials: Vec<Material>,
    pub lights: Vec<AreaLight>,
    /// KHR_lights_punctual lights, sampled by next-event estimation.
    pub punctual_lights: Vec<PunctualLight>,
    /// Light from rays that leave the scene (none: black).
    pub environment: Option<Environment>,
    /// Decoded textures the materials' [`TextureRef`]s index.
    pub textures: Vec<Texture>,
    /// Per triangle (scene order), its texture coordinates, tangents and vertex alpha;
    /// empty when no material needs them (then the defaults).
    pub triangle_uvs: Vec<TriangleUv>,
    /// The camera that renders: the file's first, one chosen by [`Self::select_camera`],
    /// or framing when the file has none.
    pub camera: Camera,
    /// Whether the camera came from the file (or the built-in scene) rather than framing.
    pub camera_from_scene: bool,
    /// Every camera of the file in node order (the built-in scene's one).
    pub cameras: Vec<SceneCamera>,
    /// How the camera was placed when the scene has none (`None`: its own camera).
    pub framing: Option<Framing>,
    /// World position of the local origin: positions were rebased by this (in f64) so a
    /// scene far from the world origin keeps full float precision.
    pub world_offset: DVec3,
    pub unmodelled: Unmodelled,
    /// glTF features the file uses (primitive modes, attributes, cameras, extensions).
    pub features: BTreeSet<String>,
    /// What is rendered approximately (modelled, but not exactly as glTF defines it).
    pub approximations: BTreeSet<String>,
    pub warnings: Vec<String>,
}

impl Scene {
    /// Builds a scene from triangles and materials: computes the area lights and frames
    /// an automatic camera when `camera` is `None` (from inside if the scene encloses
    /// its middle, see [`Framing`]).
    pub fn new(
        name: &str,
        triangles: Vec<SceneTriangle>,
        materials: Vec<Material>,
        camera: Option<Camera>,
    ) -> Self {
        let lights = find_lights(&triangles, &materials, &[], &[]);
        let camera_from_scene = camera.is_some();
        let mut scene = Self {
            name: name.to_string(),
            triangles,
            materials,
            lights,
            punctual_lights: Vec::new(),
            environment: None,
            textures: Vec::new(),
            triangle_uvs: Vec::new(),
            camera: Camera::default(),
            camera_from_scene,
            cameras: camera
                .iter()
                .map(|c| SceneCamera {
                    name: "camera 0".into(),
                    camera: *c,
                })
                .collect(),
            framing: None,
            world_offset: DVec3::ZERO,
            unmodelled: Unmodelled::default(),
            features: BTreeSet::new(),
            approximations: BTreeSet::new(),
            warnings: Vec::new(),
        };
        match camera {
            Some(c) => scene.camera = c,
            None => {
                let (c, f) = framing::frame(&scene.triangles, scene.bounds());
                scene.camera = c;
                scene.framing = Some(f);
            }
        }
        scene
    }

    /// Renders with the camera named `key`, else the one at index `key` of
    /// [`Self::cameras`]; an error lists the cameras there are.
    pub fn select_camera(&mut self, key: &str) -> Result<&SceneCamera, SceneError> {
        let found = self.cameras.iter().position(|c| c.name == key).or_else(|| {
            key.parse::<usize>()
                .ok()
                .filter(|&i| i < self.cameras.len())
        });
        let Some(i) = found else {
            return Err(SceneError::NoSuchCamera {
                scene: self.name.clone(),
                key: key.to_string(),
                available: self.camera_list(),
            });
        };
        self.camera = self.cameras[i].camera;
        self.camera_from_scene = true;
        Ok(&self.cameras[i])
    }

    /// "its cameras are 0 'a' (perspective), 1 'b' (orthographic)", or that it has none.
    pub fn camera_list(&self) -> String {
        if self.cameras.is_empty() {
            return "the scene has no cameras".into();
        }
        let list: Vec<String> = self
            .cameras
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{i} '{}' ({})", c.name, c.camera.projection.name()))
            .collect();
        format!("its cameras are {}", list.join(", "))
    }

    /// Recomputes [`Self::lights`] after textures or materials changed (emissive
    /// textures weigh each triangle's power).
    pub fn refresh_lights(&mut self) {
        self.lights = find_lights(
            &self.triangles,
            &self.materials,
            &self.textures,
            &self.triangle_uvs,
        );
    }

    /// Axis-aligned bounds (min, max); zero for an empty scene.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for t in &self.triangles {
            for p in t.positions {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if lo.x > hi.x {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            (lo, hi)
        }
    }

    /// Radius of the bounding sphere of the bounds (half their diagonal; 1 for an empty
    /// scene): where directional lights and the environment deliver their power.
    pub fn bounding_radius(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let r = 0.5 * (hi - lo).length();
        if r > 0.0 && r.is_finite() {
            r
        } else {
            1.0
        }
    }

    /// Whether anything emits: emissive triangles, punctual lights or an environment.
    pub fn has_emitters(&self) -> bool {
        !self.lights.is_empty() || !self.punctual_lights.is_empty() || self.environment.is_some()
    }

    /// Lights the scene with `environment`; the warning that nothing emits goes, as the
    /// environment now does.
    pub fn set_environment(&mut self, environment: Option<Environment>) {
        self.environment = environment;
        if self.environment.is_some() {
            self.warnings.retain(|w| !w.ends_with(UNLIT_WARNING));
        }
    }

    /// Largest extent of the bounds (1 for an empty or flat-point scene).
    pub fn extent(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let e = (hi - lo).max_element();
        if e > 0.0 && e.is_finite() {
            e
        } else {
            1.0
        }
    }

    /// ρS = (1/S) Σ ρ_i S_i, the area-weighted mean reflectance (§3.3), ρ_i of each
    /// triangle with its vertex colours ([`SceneTriangle::reflectance`]) and its
    /// material's mean base colour texture.
    pub fn mean_reflectance(&self) -> f64 {
        // A base colour texture enters as its mean over the whole image (an
        // approximation: the part a triangle maps is not weighed).
        let textured: Vec<Option<Material>> = self
            .materials
            .iter()
            .map(|m| {
                let tex = self.textures.get(m.base_color_texture?.texture as usize)?;
                Some(Material {
                    base_color: m.base_color * tex.mean().truncate(),
                    ..m.clone()
                })
            })
            .collect();
        let mut area = 0.0f64;
        let mut weighted = 0.0f64;
        for t in &self.triangles {
            let a = t.area() as f64;
            if a.is_nan() || a <= 0.0 || !a.is_finite() {
                continue;
            }
            area += a;
            let i = t.material as usize;
            let m = textured[i].as_ref().unwrap_or(&self.materials[i]);
            weighted += a * t.reflectance(m) as f64;
        }
        if area > 0.0 {
            weighted / area
        } else {
            0.0
        }
    }

    /// Multiplies every albedo by `factor`, clamped to at most `max_albedo` per channel
    /// (the darker and brighter variants of Table 1).
    pub fn scale_reflectance(&mut self, factor: f32, max_albedo: f32) {
        for m in &mut self.materials {
            m.base_color = (m.base_color * factor).min(Vec3::splat(max_albedo));
        }
    }

    /// One line of facts for the console (the warnings and features not modelled are
    /// in [`Self::warnings`] and [`Self::unmodelled`], shown once by the caller).
    pub fn summary(&self) -> String {
        let emissive = self.materials.iter().filter(|m| m.is_emissive()).count();
        format!(
            "scene '{}': {} triangles, {} materials ({} emissive), {} area lights, rho_S {:.4}; shading: {}",
            self.name,
            self.triangles.len(),
            self.materials.len(),
            emissive,
            self.lights.len(),
            self.mean_reflectance(),
            ShadingFeatures::of(self)
        )
    }
}

/// The end of the warning of a scene that nothing lights ([`Scene::set_environment`]
/// removes it).
pub(crate) const UNLIT_WARNING: &str = "the scene has no emissive triangles nor punctual \
     lights, so the image will be black unless an environment lights it";

/// Samples per side of the stratified grid that estimates a triangle's mean emissive
/// texture (K² barycentric points).
const EMISSION_STRATA: u32 = 4;

/// Emissive triangles with their power: mean radiance x area x pi (x 2 if
/// double-sided). With an emissive texture the radiance is the factor times the
/// texture's mean over the triangle's UV footprint, estimated from a K x K stratified
/// grid of points uniform in area (only the pick probabilities depend on it, so an
/// estimate costs variance, not bias; a triangle whose estimate is 0 is found by BSDF
/// sampling alone, weighted 1 since its light pdf is 0).
fn find_lights(
    triangles: &[SceneTriangle],
    materials: &[Material],
    textures: &[Texture],
    uvs: &[TriangleUv],
) -> Vec<AreaLight> {
    triangles
        .iter()
        .enumerate()
        .filter_map(|(i, t)| {
            let m = &materials[t.material as usize];
            let area = t.area();
            if !m.is_emissive() || area.is_nan() || area <= 0.0 || !area.is_finite() {
                return None;
            }
            let sides = if m.double_sided { 2.0 } else { 1.0 };
            let mut emission = m.emission;
            if let Some(r) = &m.emissive_texture {
                if let Some(tex) = textures.get(r.texture as usize) {
                    let uv = uvs.get(i).copied().unwrap_or_default();
                    emission *= mean_over_triangle(tex, r, &uv);
                }
            }
            let radiance = emission.as_dvec3().dot(DVec3::ONE) / 3.0;
            let power = radiance * area as f64 * std::f64::consts::PI * sides;
            (power > 0.0 && power.is_finite()).then_some(AreaLight {
                triangle: i as u32,
                area,
                power,
            })
        })
        .collect()
}

/// Mean linear RGB of `tex` (as `r` maps it) over a triangle, from the centres of a
/// K x K grid of the unit square mapped uniformly onto the triangle.
fn mean_over_triangle(tex: &Texture, r: &TextureRef, uv: &TriangleUv) -> Vec3 {
    let k = EMISSION_STRATA;
    let mut sum = Vec3::ZERO;
    for i in 0..k {
        for j in 0..k {
            let (u1, u2) = ((i as f32 + 0.5) / k as f32, (j as f32 + 0.5) / k as f32);
            let s = u1.sqrt();
            let (b1, b2) = (s * (1.0 - u2), s * u2);
            let p = r.transform.apply(uv.uv_at(r.texcoord, b1, b2));
            sum += tex.sample(p).truncate();
        }
    }
    sum / (k * k) as f32
}

impl Scene {
    /// A 64-bit FNV-1a hash of what a render sees: triangles, materials, punctual lights,
    /// the environment and the camera.
    /// Parts of one frame (`crate::part`) must carry the same hash.
    pub fn content_hash(&self) -> u64 {
        let mut h = Fnv(0xcbf2_9ce4_8422_2325);
        for t in &self.triangles {
            for v in t.positions.iter().chain(&t.normals) {
                h.floats(&v.to_array());
            }
            h.bytes(&t.material.to_le_bytes());
        }
        for m in &self.materials {
            h.floats(&m.base_color.to_array());
            h.floats(&m.emission.to_array());
            h.bytes(&[m.double_sided as u8, m.thin_walled as u8]);
            h.floats(&m.attenuation_color.to_array());
            h.floats(&[m.attenuation_distance]);
            for r in [
                &m.base_color_texture,
                &m.metallic_roughness_texture,
                &m.normal_texture,
                &m.emissive_texture,
            ] {
                h.bytes(&r.map_or(u32::MAX, |r| r.texture).to_le_bytes());
            }
        }
        for t in &self.textures {
            h.bytes(&t.width.to_le_bytes());
            h.bytes(&t.height.to_le_bytes());
            h.bytes(bytemuck::cast_slice(&t.rgba8));
        }
        for l in &self.punctual_lights {
            h.bytes(format!("{:?}", l.kind).as_bytes());
            h.floats(&l.position.to_array());
            h.floats(&l.direction.to_array());
            h.floats(&l.radiometric().to_array());
            h.floats(&[l.range.unwrap_or(0.0)]);
        }
        match &self.environment {
            None => {}
            Some(Environment::Constant(l)) => h.floats(&l.to_array()),
            Some(Environment::Map(m)) => {
                h.bytes(&m.width.to_le_bytes());
                for t in &m.texels {
                    h.floats(&t.to_array());
                }
            }
        }
        let c = &self.camera;
        h.floats(&c.position.to_array());
        h.floats(&c.target.to_array());
        h.floats(&c.up.to_array());
        h.floats(&[c.yfov, c.aperture_radius, c.focus_distance]);
        h.0
    }
}

struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn floats(&mut self, f: &[f32]) {
        for x in f {
            self.bytes(&x.to_le_bytes());
        }
    }
}
