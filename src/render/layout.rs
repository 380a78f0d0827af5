//! Host-GPU structs. Each is `#[repr(C)]` + `Pod`, mirrored field for field in
//! `glsl/layout.glsl` (storage buffers use the `scalar` block layout, so a `[f32; 3]`
//! is a `vec3` with no padding). Sizes and key offsets are asserted at compile time;
//! `tests/gpu_layout.rs` has the GPU read every field back through sentinels.

use bytemuck::{Pod, Zeroable};
use std::mem::{offset_of, size_of};

/// Per-render constants: camera, image, lm, light count (binding FRAME).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct FrameParams {
    pub camera_origin: [f32; 3],
    /// Unit vector through the image centre.
    pub camera_forward: [f32; 3],
    /// Half-width of the image plane at unit distance, along camera right (orthographic:
    /// in scene units, xmag).
    pub camera_right: [f32; 3],
    /// Half-height of the image plane at unit distance, along camera up (orthographic:
    /// in scene units, ymag).
    pub camera_up: [f32; 3],
    /// Thin-lens radius; 0 is a pinhole.
    pub lens_radius: f32,
    pub focus_distance: f32,
    /// Extent of the scene, scaling the near-origin ray offset (Wächter and Binder 2019).
    pub scene_scale: f32,
    pub width: u32,
    pub height: u32,
    /// Segments a path may have (lm, §3.3); longer paths are cut.
    pub max_depth: u32,
    pub light_count: u32,
    pub seed: u32,
    pub flags: u32,
    /// Lanes of one pass: one per pixel.
    pub lanes_per_pass: u32,
    /// `shared::projection::PERSPECTIVE` or `ORTHOGRAPHIC`; orthographic rays leave the
    /// plane through `camera_origin` spanned by `camera_right`/`camera_up` (then the half
    /// extents in scene units), parallel to `camera_forward`.
    pub projection: u32,
}

/// Push constants of `trace_paths`, `accumulate_film` and the ray kernels.
///
/// A batch of the sample pool covers pixels `pixel_offset .. pixel_offset +
/// pixel_count` times samples `sample_base .. sample_base + sample_count`; its job `j`
/// is sample `sample_base + j / pixel_count` of pixel `pixel_offset + j % pixel_count`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct DispatchParams {
    /// First item of this dispatch (ray kernels).
    pub lane_offset: u32,
    pub lane_count: u32,
    /// Global bounce index of this dispatch's first bounce (regeneration, then closing).
    pub bounce_base: u32,
    pub bounce_count: u32,
    pub flags: u32,
    pub pixel_offset: u32,
    pub pixel_count: u32,
    pub sample_base: u32,
    pub sample_count: u32,
    /// `trace_rays` with refilling lanes: the most rays a lane traces (0: no limit).
    pub rays_per_lane: u32,
}

/// Triangle positions in BVH primitive order (binding TRIANGLES).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Triangle {
    /// Vertices as (x, y, z, 0): w pads each to 16 bytes, one aligned load on the GPU.
    pub v0: [f32; 4],
    pub v1: [f32; 4],
    pub v2: [f32; 4],
}

/// What shading needs of a triangle, in BVH primitive order (binding TRIANGLE_SHADING).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct TriangleShading {
    pub n0: [f32; 3],
    pub n1: [f32; 3],
    pub n2: [f32; 3],
    pub material: u32,
    /// Probability of picking this triangle for next-event estimation divided by its
    /// area (the area pdf of light sampling); 0 for triangles that do not emit.
    pub light_pdf_area: f32,
    /// Index of the triangle in scene order (what `--aov primid` shows).
    pub source_index: u32,
    /// Vertex colours (glTF COLOR_0, white without), interpolated at the hit and
    /// multiplied into the material's base colour.
    pub c0: [f32; 3],
    pub c1: [f32; 3],
    pub c2: [f32; 3],
    /// To six whole 16-byte texels (texel reads, glsl/scene.glsl).
    pub _pad: [u32; 3],
}

/// The glTF metallic-roughness material (binding MATERIALS); see
/// [`crate::scene::Material`] for the meaning of each factor. Texture slots index
/// TEXTURE_REFS, or are -1 (the factor alone).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Material {
    pub base_color: [f32; 3],
    pub alpha: f32,
    /// Emitted radiance (emissiveFactor x KHR_materials_emissive_strength).
    pub emission: [f32; 3],
    pub metallic: f32,
    pub specular_color: [f32; 3],
    /// Perceptual roughness.
    pub roughness: f32,
    pub ior: f32,
    pub specular: f32,
    pub transmission: f32,
    pub alpha_cutoff: f32,
    pub normal_scale: f32,
    /// `shared::material_flag` bits.
    pub flags: u32,
    pub base_color_texture: i32,
    pub metallic_roughness_texture: i32,
    pub normal_texture: i32,
    pub emissive_texture: i32,
    /// Hemispherical albedo's largest channel (`scene::Material::reflectance`).
    pub reflectance: f32,
    /// Absorption coefficient per unit length inside a solid dielectric
    /// (`scene::Material::absorption`; `material_flag::VOLUME`), 0 for none.
    pub absorption: [f32; 3],
    pub _pad: [u32; 2],
}

/// A material's use of a texture (binding TEXTURE_REFS; `Material::*_texture` index
/// these): where its texels start in TEXTURES and its size, how it is sampled, which
/// TEXCOORD_n, and the KHR_texture_transform affine map uv' = uv.x * m0 + uv.y * m1 +
/// offset.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct TextureRef {
    pub texel_offset: u32,
    pub width: u32,
    pub height: u32,
    /// `shared::texture_flag` bits: sRGB, nearest, wrap modes.
    pub flags: u32,
    pub texcoord: u32,
    pub m0: [f32; 2],
    pub m1: [f32; 2],
    pub offset: [f32; 2],
    /// To three whole 16-byte texels (texel reads, glsl/scene.glsl).
    pub _pad: u32,
}

/// Per-triangle texture coordinates, tangents and vertex alpha, in BVH primitive order
/// (binding TRIANGLE_UVS; uploaded only for scenes with textures, normal maps or alpha).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct TriangleUvs {
    /// TEXCOORD_0 at v0, v1, v2.
    pub uv0: [[f32; 2]; 3],
    /// TEXCOORD_1 at v0, v1, v2.
    pub uv1: [[f32; 2]; 3],
    /// World-space tangent (xyz) and bitangent sign (w) at each vertex; 0 if none.
    pub t0: [f32; 4],
    pub t1: [f32; 4],
    pub t2: [f32; 4],
    /// COLOR_0 alpha at v0, v1, v2 (1 without).
    pub alpha: [f32; 3],
    /// To seven whole 16-byte texels (texel reads, glsl/scene.glsl).
    pub _pad: u32,
}

/// One entry of the emitter distribution of next-event estimation (binding LIGHTS):
/// every emitter (emissive triangles, punctual lights, the environment) chosen by
/// power from one discrete distribution, so each shading point picks one.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Light {
    /// `shared::light_kind`.
    pub kind: u32,
    /// The triangle in BVH order (TRIANGLE) or the slot in PUNCTUAL_LIGHTS (PUNCTUAL).
    pub index: u32,
    /// Cumulative selection probability up to and including this light.
    pub cdf: f32,
    /// Selection probability of this light.
    pub pick_probability: f32,
    /// Triangle area (TRIANGLE; 0 otherwise).
    pub area: f32,
    /// To two whole 16-byte texels (texel reads, glsl/scene.glsl).
    pub _pad: [u32; 3],
}

/// A KHR_lights_punctual light (binding PUNCTUAL_LIGHTS), in the renderer's radiometric
/// units (docs/lights.md).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct PunctualLight {
    pub position: [f32; 3],
    /// `shared::punctual_kind`.
    pub kind: u32,
    /// Unit direction the light points along (spot, directional).
    pub direction: [f32; 3],
    /// 1 / range (0: infinite range).
    pub inv_range: f32,
    /// Radiant intensity W/sr (point, spot) or irradiance W/m² (directional), RGB.
    pub intensity: [f32; 3],
    /// The spec's cone falloff saturate(cos * cone_scale + cone_offset)²; (0, 1) is none.
    pub cone_scale: f32,
    pub cone_offset: f32,
    /// To four whole 16-byte texels (texel reads, glsl/scene.glsl).
    pub _pad: [u32; 3],
}

/// The head of binding ENVIRONMENT_TABLES; the marginal CDF (`height` floats) and the
/// conditional CDFs (`width * height`) follow it (`scene::EnvironmentDistribution`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct EnvironmentParams {
    /// The constant radiance (CONSTANT), or a factor on the map's texels (MAP).
    pub radiance: [f32; 3],
    /// `shared::environment_kind`.
    pub kind: u32,
    pub width: u32,
    pub height: u32,
    /// Probability that next-event estimation picks the environment (MIS of rays that
    /// escape).
    pub pick_probability: f32,
    pub _pad: u32,
}

/// Per-lane path state that persists between the regeneration and closing dispatches.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct PathState {
    /// The extension ray to trace next.
    pub ray_origin: [f32; 3],
    pub ray_direction: [f32; 3],
    pub throughput: [f32; 3],
    /// Radiance gathered by the current path so far.
    pub path_radiance: [f32; 3],
    /// Sum of the radiance of this lane's completed paths in this pass (kept under
    /// primary-hit reuse).
    pub lane_radiance: [f32; 3],
    /// Camera ray of this lane's pixel sample and its first hit, reused when a path
    /// is regenerated (§3.2).
    pub primary_origin: [f32; 3],
    pub primary_direction: [f32; 3],
    pub primary_t: f32,
    pub primary_u: f32,
    pub primary_v: f32,
    pub primary_triangle: u32,
    /// Solid-angle pdf of the BSDF sample that made `ray_direction`, for MIS at its hit;
    /// 0 when the ray is a camera ray (emission then counts in full).
    pub bsdf_pdf: f32,
    pub rng: u32,
    /// Segments the current path has traced.
    pub depth: u32,
    /// The lane's completed paths, segments and restarts. The megakernel keeps in the
    /// slot only what it reads back: paths under primary-hit reuse (the lane's sample
    /// weight) and restarts when profiling (trace_paths.comp).
    pub paths_completed: u32,
    pub segments_completed: u32,
    pub restarts: u32,
    pub flags: u32,
    /// The pool job (pixel sample) this lane's current path belongs to.
    pub job: u32,
}

/// The result of one pool job, one pixel sample (binding SAMPLE_RESULTS): its radiance
/// and the number of paths summed into it (1, except under primary-hit reuse).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct SampleResult {
    pub radiance_sum: [f32; 3],
    pub paths: u32,
}

/// Counters of one submission (binding COUNTERS).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Counters {
    pub camera_rays: u32,
    pub extension_rays: u32,
    pub shadow_rays: u32,
    pub paths_completed: u32,
    pub path_segments: u32,
    pub restarts: u32,
    /// Paths whose radiance was NaN or infinite and was dropped (should stay 0).
    pub nonfinite_paths: u32,
    /// BDPT light subpaths completed (not counted in `paths_completed`, which is la's).
    pub light_paths: u32,
}

/// Per-bounce subgroup counters of the profiling kernels (binding PROFILE_COUNTERS).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct BounceCounters {
    pub active_lanes: u32,
    pub total_lanes: u32,
    pub active_subgroups: u32,
}

/// A ray for `trace_rays` (binding RAYS).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Ray {
    pub origin: [f32; 3],
    pub tmin: f32,
    pub direction: [f32; 3],
    pub tmax: f32,
}

/// A hit record of `trace_rays` and `primary_aov` (binding HITS).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Hit {
    /// Hit distance; `f32::INFINITY` (or `tmax` for any-hit) on a miss.
    pub t: f32,
    /// Scene-order triangle index, `u32::MAX` on a miss.
    pub triangle: u32,
    pub normal: [f32; 3],
    /// `primary_aov`: the surface's albedo (base colour x COLOR_0 x texture); 0 else.
    pub albedo: [f32; 3],
}

/// A traced segment's end for the wavefront's shade stage (binding WAVE_HITS): bvh.glsl's
/// `TriangleHit`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct TriangleHit {
    pub t: f32,
    /// BVH-order triangle index, `u32::MAX` on a miss.
    pub triangle: u32,
    /// Barycentric weights of v1 and v2.
    pub b1: f32,
    pub b2: f32,
}

/// A next-event shadow ray queued by the wavefront's shade stage (binding
/// WAVE_SHADOW_RAYS): if nothing blocks it before `tmax`, `contribution` (throughput
/// included) is added to the radiance of the path in `slot`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct ShadowRay {
    pub origin: [f32; 3],
    pub tmax: f32,
    pub direction: [f32; 3],
    pub slot: u32,
    pub contribution: [f32; 3],
}

/// One pixel of the accumulation film: radiance sums and the number of paths, in f64
/// so long progressive runs do not drift (binding FILM).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct FilmPixel {
    pub radiance_sum: [f64; 3],
    pub paths: f64,
}

/// What the joint bilateral filter knows of one pixel: its pixel-centre primary hit
/// (binding FILTER_GUIDES). Misses hold normal 0, depth 1 and albedo 1, so every range
/// term is 0 between two of them.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct FilterGuide {
    /// Unit shading normal.
    pub normal: [f32; 3],
    /// Hit distance along the camera ray.
    pub depth: f32,
    /// The material's base colour.
    pub albedo: [f32; 3],
    /// `shared::guide_class`: miss, surface or emitter (+ material).
    pub guide_class: u32,
}

/// Push constants of `bilateral_filter`. Each range term enters the weight as
/// `exp(-k * d^2)` with `k = 1 / (2 sigma^2)` (0: the term is off).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct FilterDispatchParams {
    pub width: u32,
    pub height: u32,
    /// Half-width of the square window in pixels.
    pub radius: u32,
    /// Tiles of FILTER_TILE² pixels per image row.
    pub tiles_x: u32,
    /// First tile of this dispatch (the workgroup count is limited per dispatch).
    pub tile_offset: u32,
    /// Squared distance in pixels.
    pub k_spatial: f32,
    /// Squared length of the difference of unit normals.
    pub k_normal: f32,
    /// Squared depth difference relative to the centre pixel's depth.
    pub k_depth: f32,
    /// Squared length of the albedo difference.
    pub k_albedo: f32,
    /// Squared length of the (demodulated) colour difference.
    pub k_color: f32,
    /// Window half-width and squared-distance coefficient for pixels split by an edge
    /// (`guide_class::MIXED`).
    pub mixed_radius: u32,
    pub k_spatial_mixed: f32,
}

/// One case of the BSDF probe (binding PROBE_IN, tests only: glsl/bsdf_probe.comp): a
/// surface's glTF factors (see [`crate::scene::Material`]) with its normal, the
/// outgoing direction wo, and what to do (`shared::bsdf_probe`): SAMPLE draws `count`
/// samples (stream `seed`); EVALUATE evaluates at the `count` directions that follow
/// this struct in PROBE_IN. Each answer is `bsdf_probe::WORDS` floats of PROBE_OUT.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct BsdfProbeParams {
    pub base_color: [f32; 3],
    pub metallic: f32,
    pub specular_color: [f32; 3],
    pub roughness: f32,
    /// Unit shading and geometric normal.
    pub normal: [f32; 3],
    pub ior: f32,
    /// Unit outgoing direction.
    pub wo: [f32; 3],
    pub specular: f32,
    pub transmission: f32,
    /// `shared::bsdf_probe::SAMPLE` or `EVALUATE`.
    pub mode: u32,
    pub count: u32,
    pub seed: u32,
    /// `shared::bsdf_probe::THIN_WALLED`, `ENTERING` or `LEAVING`: how a transmissive
    /// surface is shaded (a solid dielectric seen from outside or inside, the normal
    /// on wo's side in both).
    pub volume: u32,
    pub _pad: [u32; 3],
}

/// One BDPT subpath in flight, eye or light (binding PATH_STATES of the BDPT kernels):
/// the state that persists between the regeneration and closing dispatches.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct SubpathState {
    /// The ray to trace next.
    pub ray_origin: [f32; 3],
    pub ray_direction: [f32; 3],
    /// Eye: f cos / pdf product (importance 1 at the camera). Light: the light
    /// subpath's weight alpha (Le over the pdfs, with the adjoint shading-normal factor).
    pub throughput: [f32; 3],
    /// Eye: radiance gathered by all strategies so far (weighted by MIS).
    pub radiance: [f32; 3],
    /// The partial MIS quantities of the recursive power heuristic (docs/bdpt.md,
    /// after Georgiev's "Implementing VCM"), completed at the next hit.
    pub d_vcm: f32,
    pub d_vc: f32,
    pub rng: u32,
    /// Segments traced by this subpath.
    pub depth: u32,
    /// The pool job: the pixel sample (eye) or the light subpath index (light).
    pub job: u32,
    pub flags: u32,
    /// The eye subpath's lane: its completed paths, segments and restarts over the
    /// batch (restarts feed the profile's histogram). The light kernel only zeroes
    /// them: it totals its counts in the dispatch's counters.
    pub paths_completed: u32,
    pub segments_completed: u32,
    pub restarts: u32,
}

/// A scattering vertex y_i (i >= 1) of a BDPT light subpath (binding LIGHT_VERTICES,
/// after a [`BdptParams`] header): path p's vertex i sits at `p * vertex_stride + i - 1`.
/// The surface is rebuilt from the hit (triangle, barycentrics, arrival direction) so
/// that any BSDF can be evaluated there.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct LightVertex {
    pub position: [f32; 3],
    /// BVH-order triangle index.
    pub triangle: u32,
    /// Unit direction of the segment that reached this vertex (from y_{i-1}).
    pub arrival: [f32; 3],
    pub b1: f32,
    /// The light subpath weight alpha_i up to (not including) scattering here.
    pub throughput: [f32; 3],
    pub b2: f32,
    /// The partial MIS quantities at this vertex (see [`SubpathState`]).
    pub d_vcm: f32,
    pub d_vc: f32,
    /// In the slot of y_1 only: how many vertices the path stored.
    pub path_vertices: u32,
    pub _pad: u32,
}

/// Head of the LIGHT_VERTICES buffer: the session's BDPT constants.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct BdptParams {
    /// Vertex slots per light subpath: lm - 1 (at least 1).
    pub vertex_stride: u32,
    /// Debug: only strategy (s, t) contributes; `strategy_t` 0 (no strategy has t = 0
    /// with a pinhole camera) lets all contribute.
    pub strategy_s: u32,
    pub strategy_t: u32,
    /// Debug: only paths of this many segments contribute (0: all).
    pub path_length: u32,
    /// `shared::bdpt_flag` bits.
    pub flags: u32,
    /// Debug (`BdptDebug::record_paths`): the slot of LIGHT_VERTICES where the path
    /// records start (after every light vertex), and the slots of one job's record
    /// (0: not recording). See `bdpt::PathRecord`.
    pub record_base: u32,
    pub record_slots: u32,
    pub _pad: u32,
}

/// One pixel of the BDPT splat film (binding SPLAT_FILM): each channel a 64-bit
/// fixed-point sum with 32 fraction bits, added with two 32-bit atomics (the carry of
/// the fraction word goes to the whole word), so the sum is exact and independent of
/// the order of the splats (docs/bdpt.md).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct SplatPixel {
    pub fraction: [u32; 3],
    pub whole: [u32; 3],
}

impl SplatPixel {
    /// The channel sums.
    pub fn value(&self) -> [f64; 3] {
        std::array::from_fn(|c| self.whole[c] as f64 + self.fraction[c] as f64 / 4294967296.0)
    }
}

/// Sentinel for "never written" in output buffers (wgpu's test-suite convention).
pub const SENTINEL: u32 = 0xFFFF_FFFF;

const _: () = {
    assert!(size_of::<FrameParams>() == 92);
    assert!(offset_of!(FrameParams, lens_radius) == 48);
    assert!(offset_of!(FrameParams, width) == 60);
    assert!(offset_of!(FrameParams, lanes_per_pass) == 84);
    assert!(offset_of!(FrameParams, projection) == 88);
    assert!(size_of::<DispatchParams>() == 40);
    assert!(size_of::<Triangle>() == 48);
    assert!(size_of::<TriangleShading>() == 96);
    assert!(offset_of!(TriangleShading, material) == 36);
    assert!(offset_of!(TriangleShading, c0) == 48);
    assert!(size_of::<Material>() == 112);
    assert!(offset_of!(Material, absorption) == 92);
    assert!(offset_of!(Material, ior) == 48);
    assert!(offset_of!(Material, flags) == 68);
    assert!(offset_of!(Material, reflectance) == 88);
    assert!(size_of::<TextureRef>() == 48);
    assert!(offset_of!(TextureRef, m0) == 20);
    assert!(size_of::<TriangleUvs>() == 112);
    assert!(offset_of!(TriangleUvs, t0) == 48);
    assert!(offset_of!(TriangleUvs, alpha) == 96);
    assert!(size_of::<Light>() == 32);
    assert!(size_of::<PunctualLight>() == 64);
    assert!(offset_of!(PunctualLight, inv_range) == 28);
    assert!(offset_of!(PunctualLight, cone_scale) == 44);
    assert!(size_of::<EnvironmentParams>() == 32);
    assert!(offset_of!(EnvironmentParams, pick_probability) == 24);
    assert!(size_of::<PathState>() == 132);
    assert!(offset_of!(PathState, primary_t) == 84);
    assert!(offset_of!(PathState, bsdf_pdf) == 100);
    assert!(offset_of!(PathState, flags) == 124);
    assert!(size_of::<SampleResult>() == 16);
    assert!(size_of::<Counters>() == 32);
    assert!(size_of::<BounceCounters>() == 12);
    assert!(size_of::<Ray>() == 32);
    assert!(size_of::<Hit>() == 32);
    assert!(size_of::<TriangleHit>() == 16);
    assert!(size_of::<ShadowRay>() == 44);
    assert!(offset_of!(ShadowRay, slot) == 28);
    assert!(size_of::<FilmPixel>() == 32);
    assert!(size_of::<FilterGuide>() == 32);
    assert!(offset_of!(FilterGuide, albedo) == 16);
    assert!(size_of::<FilterDispatchParams>() == 48);
    assert!(size_of::<SubpathState>() == 84);
    assert!(offset_of!(SubpathState, d_vcm) == 48);
    assert!(size_of::<LightVertex>() == 64);
    assert!(offset_of!(LightVertex, throughput) == 32);
    assert!(size_of::<BdptParams>() == 32);
    assert!(size_of::<SplatPixel>() == 24);
    assert!(offset_of!(FilterDispatchParams, k_spatial) == 20);
    assert!(size_of::<BsdfProbeParams>() == 96);
    assert!(offset_of!(BsdfProbeParams, wo) == 48);
    assert!(offset_of!(BsdfProbeParams, mode) == 68);
};
