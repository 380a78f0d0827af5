//! SPIR-V of every kernel, compiled by build.rs, and the pipelines built from it.

use super::layout::{DispatchParams, FilterDispatchParams};
use super::shared::binding as b;
use super::{CycleCounts, RenderSettings};
use crate::gpu::{
    texel_buffer, uniform_block, Context, GpuResult, Kernel, RayTracingKernel, RayTracingShaders,
};

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// A kernel that reads the scene (shared::TEXEL_READ_KERNELS): its SPIR-V with the
/// read-only scene arrays as storage buffers, and as uniform texel buffers.
#[derive(Clone, Copy)]
pub struct SceneSpirv {
    pub storage: &'static [u8],
    pub texel: &'static [u8],
}

macro_rules! scene_spirv {
    ($name:literal) => {
        SceneSpirv {
            storage: spirv!($name),
            texel: include_bytes!(concat!(env!("OUT_DIR"), "/", $name, "_texel.spv")),
        }
    };
}

pub const TRACE_PATHS: SceneSpirv = scene_spirv!("trace_paths");
pub const TRACE_PATHS_PROFILE: SceneSpirv = scene_spirv!("trace_paths_profile");
pub const TRACE_PATHS_CYCLES: SceneSpirv = scene_spirv!("trace_paths_cycles");
pub const BDPT_TRACE_LIGHT_PATHS: SceneSpirv = scene_spirv!("bdpt_trace_light_paths");
pub const BDPT_TRACE_EYE_PATHS: SceneSpirv = scene_spirv!("bdpt_trace_eye_paths");
pub const BDPT_TRACE_EYE_PATHS_PROFILE: SceneSpirv = scene_spirv!("bdpt_trace_eye_paths_profile");
pub const ACCUMULATE_FILM: &[u8] = spirv!("accumulate_film");
pub const WAVEFRONT: SceneSpirv = scene_spirv!("wavefront");
pub const TRACE_RAYS: SceneSpirv = scene_spirv!("trace_rays");
pub const PRIMARY_AOV: SceneSpirv = scene_spirv!("primary_aov");
pub const SCENE_PROBE: SceneSpirv = scene_spirv!("scene_probe");
pub const LAYOUT_PROBE: &[u8] = spirv!("layout_probe");
pub const DEBUG_STALL: &[u8] = spirv!("debug_stall");
pub const BSDF_PROBE: &[u8] = spirv!("bsdf_probe");
pub const BILATERAL_FILTER: &[u8] = spirv!("bilateral_filter");
pub const DRIVER_RT_TRACE_RAYS: &[u8] = spirv!("driver_rt_trace_rays");
pub const DRIVER_RT_MISS: &[u8] = spirv!("driver_rt_miss");
pub const DRIVER_RT_CLOSEST_HIT: &[u8] = spirv!("driver_rt_closest_hit");

const PUSH: u32 = std::mem::size_of::<DispatchParams>() as u32;
const SCENE: [u32; 9] = [
    uniform_block(b::FRAME),
    b::BVH_NODES,
    b::TRIANGLES,
    b::TRIANGLE_SHADING,
    b::MATERIALS,
    b::LIGHTS,
    b::TEXTURE_REFS,
    b::TEXTURES,
    b::TRIANGLE_UVS,
];

/// The emitters that only the path tracer samples (glsl/lights.glsl), bound after SCENE.
const EMITTERS: [u32; 3] = [
    b::PUNCTUAL_LIGHTS,
    b::ENVIRONMENT_MAP,
    b::ENVIRONMENT_TABLES,
];

/// The read-only scene arrays that a texel-read kernel (glsl/scene.glsl and lights.glsl
/// under SCENE_TEXEL_BUFFERS) reads through uniform texel buffers: every slot of SCENE
/// but the frame, and the EMITTERS.
const _: () = assert!(SCENE[0] == uniform_block(b::FRAME));
fn texel_read_arrays() -> impl Iterator<Item = u32> {
    SCENE[1..].iter().chain(&EMITTERS).copied()
}

/// The SPIR-V of a scene kernel on `ctx` and its bindings: SCENE, then `extra`. Where
/// `Context::texel_reads` is set, the texel-read build, with texel_read_arrays marked as
/// texel buffers; else the storage-buffer build.
fn scene_kernel(ctx: &Context, spirv: SceneSpirv, extra: &[u32]) -> (&'static [u8], Vec<u32>) {
    let mut bindings = SCENE.to_vec();
    bindings.extend(extra);
    scene_kernel_with(ctx, spirv, &bindings)
}

/// As [`scene_kernel`], for a kernel with these `bindings`.
fn scene_kernel_with(
    ctx: &Context,
    spirv: SceneSpirv,
    bindings: &[u32],
) -> (&'static [u8], Vec<u32>) {
    if ctx.texel_reads() {
        let marked = bindings
            .iter()
            .map(|&s| {
                if texel_read_arrays().any(|t| t == s) {
                    texel_buffer(s)
                } else {
                    s
                }
            })
            .collect();
        (spirv.texel, marked)
    } else {
        (spirv.storage, bindings.to_vec())
    }
}

/// What a scene kernel is specialized to: SCENE_FEATURES (`scene_feature` bits) at
/// constant_id SPEC_SCENE_FEATURES, BVH_STACK_ENTRIES at SPEC_BVH_STACK_ENTRIES, and the
/// traversal pass's form, BVH_IF_IF, at SPEC_BVH_IF_IF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneSpecialization {
    pub features: u32,
    pub stack_entries: u32,
    pub if_if: bool,
}

impl SceneSpecialization {
    /// The specialization constants of a scene kernel whose own are `own0` and `own2`
    /// (constant_id 0 and 2; 0 where it has none): entry i of the list is constant_id i.
    fn constants(self, own0: u32, own2: u32) -> Vec<u32> {
        vec![
            own0,
            self.features,
            own2,
            self.stack_entries,
            self.if_if as u32,
        ]
    }
}
const _: () = assert!(super::shared::SPEC_SCENE_FEATURES == 1);
const _: () = assert!(super::shared::SPEC_BVH_STACK_ENTRIES == 3);
const _: () = assert!(super::shared::SPEC_BVH_IF_IF == 4);

/// What an eye-path megakernel counts besides its rays: nothing, its lanes per bounce
/// (PROFILE), or those and (the path tracer's, PROFILE_CYCLES) its cycles by section
/// and/or its traversal steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profiling {
    Off,
    Lanes,
    Cycles(CycleCounts),
}

impl Profiling {
    /// What `profile` and `profile_cycles` of a render's settings ask for.
    pub fn of(settings: &RenderSettings) -> Self {
        match (settings.profile, settings.profile_cycles.any()) {
            (false, _) => Profiling::Off,
            (true, false) => Profiling::Lanes,
            (true, true) => Profiling::Cycles(settings.profile_cycles),
        }
    }
}

/// An eye-path megakernel of an integrator: its regeneration (§3.1) or closing (§3.3)
/// pipeline, profiled or not, reading the scene and `extra` bindings; `spirv` is the
/// build that `profile` asks for. `stem` names it: "regenerate_STEM",
/// "close_STEM (profile)", "close_STEM (cycles)".
#[allow(clippy::too_many_arguments)]
fn eye_path_kernel(
    ctx: &Context,
    stem: &str,
    spirv: SceneSpirv,
    extra: &[u32],
    regenerate: bool,
    profile: Profiling,
    scene: SceneSpecialization,
) -> GpuResult<Kernel> {
    let (code, mut bindings) = scene_kernel(ctx, spirv, extra);
    bindings.extend([
        b::SAMPLE_RESULTS,
        b::SAMPLE_POOL,
        b::COUNTERS,
        b::PATH_STATES,
    ]);
    if profile != Profiling::Off {
        bindings.push(b::PROFILE_COUNTERS);
    }
    let phase = if regenerate { "regenerate" } else { "close" };
    let name = match profile {
        Profiling::Off => format!("{phase}_{stem}"),
        Profiling::Lanes => format!("{phase}_{stem} (profile)"),
        Profiling::Cycles(_) => format!("{phase}_{stem} (cycles)"),
    };
    // CYCLE_PROFILE (constant_id 2, glsl/bvh.glsl): what the cycle profile counts.
    let cycle_bits = match profile {
        Profiling::Cycles(counts) => counts.bits(),
        _ => 0,
    };
    Kernel::new(
        ctx,
        &name,
        code,
        &bindings,
        PUSH,
        &scene.constants(regenerate as u32, cycle_bits),
    )
}

/// `regenerate_paths` (§3.1, 3.2) or `close_paths` (§3.3, and the NO baseline).
pub fn trace_paths(
    ctx: &Context,
    regenerate: bool,
    profile: Profiling,
    scene: SceneSpecialization,
) -> GpuResult<Kernel> {
    let spirv = match profile {
        Profiling::Off => TRACE_PATHS,
        Profiling::Lanes => TRACE_PATHS_PROFILE,
        Profiling::Cycles(_) => TRACE_PATHS_CYCLES,
    };

    eye_path_kernel(ctx, "paths", spirv, &EMITTERS, regenerate, profile, scene)
}

/// BDPT light subpaths (docs/bdpt.md): `trace_light_paths` with regeneration (PR) or
/// without (NO, and the closing dispatches).
pub fn bdpt_trace_light_paths(
    ctx: &Context,
    regenerate: bool,
    scene: SceneSpecialization,
) -> GpuResult<Kernel> {
    let (code, mut bindings) = scene_kernel(ctx, BDPT_TRACE_LIGHT_PATHS, &[]);
    bindings.extend([
        b::PATH_STATES,
        b::SAMPLE_POOL,
        b::COUNTERS,
        b::LIGHT_VERTICES,
        b::SPLAT_FILM,
    ]);
    let name = if regenerate {
        "regenerate_light_paths"
    } else {
        "close_light_paths"
    };
    Kernel::new(
        ctx,
        name,
        code,
        &bindings,
        PUSH,
        &scene.constants(regenerate as u32, 0),
    )
}

/// BDPT eye subpaths: `regenerate_eye_paths` or `close_eye_paths`, connecting to the
/// light subpaths of LIGHT_VERTICES (their lanes profiled, or not: no cycle profile).
pub fn bdpt_trace_eye_paths(
    ctx: &Context,
    regenerate: bool,
    profile: bool,
    scene: SceneSpecialization,
) -> GpuResult<Kernel> {
    let (spirv, profile) = match profile {
        true => (BDPT_TRACE_EYE_PATHS_PROFILE, Profiling::Lanes),
        false => (BDPT_TRACE_EYE_PATHS, Profiling::Off),
    };
    eye_path_kernel(
        ctx,
        "eye_paths",
        spirv,
        &[b::LIGHT_VERTICES],
        regenerate,
        profile,
        scene,
    )
}

/// One stage of the wavefront path tracer (`wave::GENERATE` .. `wave::ROTATE`, the
/// specialization constant STAGE = 0). Every stage has the same bindings, so one
/// descriptor set serves them all. The extend and shadow stages trace with at most
/// `refill_lanes` refilling lanes a dispatch.
pub fn wavefront_stage(
    ctx: &Context,
    stage: u32,
    scene: SceneSpecialization,
    refill_lanes: u32,
) -> GpuResult<Kernel> {
    use super::shared::wave;
    let name = match stage {
        wave::GENERATE => "wave_generate",
        wave::EXTEND => "wave_extend",
        wave::SHADE => "wave_shade",
        wave::SHADOW => "wave_shadow",
        wave::REFILL => "wave_refill",
        wave::ARGS => "wave_args",
        _ => "wave_rotate",
    };
    let (code, mut bindings) = scene_kernel(ctx, WAVEFRONT, &EMITTERS);
    bindings.extend([
        b::SAMPLE_RESULTS,
        b::SAMPLE_POOL,
        b::COUNTERS,
        b::WAVE_STATES,
        b::WAVE_QUEUES,
        b::WAVE_HITS,
        b::WAVE_SHADOW_RAYS,
    ]);
    let constants = scene.constants(stage, refill_lanes);
    Kernel::new(ctx, name, code, &bindings, PUSH, &constants)
}

pub fn accumulate_film(ctx: &Context) -> GpuResult<Kernel> {
    Kernel::new(
        ctx,
        "accumulate_film",
        ACCUMULATE_FILM,
        &[b::SAMPLE_RESULTS, b::FILM],
        PUSH,
        &[],
    )
}

pub fn trace_rays(
    ctx: &Context,
    any_hit: bool,
    refill: bool,
    scene: SceneSpecialization,
) -> GpuResult<Kernel> {
    let (code, mut bindings) = scene_kernel(ctx, TRACE_RAYS, &[]);
    bindings.extend([b::RAYS, b::HITS, b::RAY_FETCH]);
    let name = match (any_hit, refill) {
        (true, false) => "trace_rays (any hit)",
        (false, false) => "trace_rays (closest hit)",
        (true, true) => "trace_rays (any hit, refill)",
        (false, true) => "trace_rays (closest hit, refill)",
    };
    Kernel::new(
        ctx,
        name,
        code,
        &bindings,
        PUSH,
        &scene.constants(any_hit as u32, refill as u32),
    )
}

/// The driver-rt peer of `trace_rays` (closest hit): the driver's ray-tracing pipeline
/// over its acceleration structure, reading RAYS and writing HITS as `trace_rays` does.
/// Only on a context with the driver's ray tracing enabled.
pub fn driver_rt_trace_rays(ctx: &Context) -> GpuResult<RayTracingKernel> {
    RayTracingKernel::new(
        ctx,
        "driver_rt_trace_rays (closest hit)",
        RayTracingShaders {
            ray_generation: DRIVER_RT_TRACE_RAYS,
            miss: DRIVER_RT_MISS,
            closest_hit: DRIVER_RT_CLOSEST_HIT,
        },
        b::ACCELERATION_STRUCTURE,
        &[b::RAYS, b::HITS, b::TRIANGLES, b::TRIANGLE_SOURCE],
        PUSH,
    )
}

pub fn primary_aov(ctx: &Context, scene: SceneSpecialization) -> GpuResult<Kernel> {
    let (code, mut bindings) = scene_kernel(ctx, PRIMARY_AOV, &[]);
    bindings.push(b::HITS);
    Kernel::new(
        ctx,
        "primary_aov",
        code,
        &bindings,
        PUSH,
        &scene.constants(0, 0),
    )
}

/// The joint bilateral filter; `demodulate` and `color_weight` are specialization
/// constants (`shared::filter_spec`), so a term that is off costs nothing.
pub fn bilateral_filter(ctx: &Context, demodulate: bool, color_weight: bool) -> GpuResult<Kernel> {
    let name = match (demodulate, color_weight) {
        (false, false) => "bilateral_filter",
        (true, false) => "bilateral_filter (demodulated)",
        (false, true) => "bilateral_filter (colour weight)",
        (true, true) => "bilateral_filter (demodulated, colour weight)",
    };
    // Entry i is constant_id i: DEMODULATE = 0, COLOR_WEIGHT = 1.
    const _: () = assert!(
        super::shared::filter_spec::DEMODULATE == 0
            && super::shared::filter_spec::COLOR_WEIGHT == 1
    );
    Kernel::new(
        ctx,
        name,
        BILATERAL_FILTER,
        &[b::FILTER_INPUT, b::FILTER_GUIDES, b::FILTER_OUTPUT],
        std::mem::size_of::<FilterDispatchParams>() as u32,
        &[demodulate as u32, color_weight as u32],
    )
}

pub fn layout_probe(ctx: &Context) -> GpuResult<Kernel> {
    Kernel::new(
        ctx,
        "layout_probe",
        LAYOUT_PROBE,
        &[b::PROBE_IN, b::PROBE_OUT],
        0,
        &[],
    )
}

/// Writes record 1 of each array that the scene accessors read (texel_read_arrays)
/// to PROBE_OUT, through the accessors of this context's build (tests/gpu_layout.rs).
pub fn scene_probe(ctx: &Context) -> GpuResult<Kernel> {
    let mut bindings: Vec<u32> = texel_read_arrays().collect();
    bindings.push(b::PROBE_OUT);
    let (code, bindings) = scene_kernel_with(ctx, SCENE_PROBE, &bindings);
    Kernel::new(ctx, "scene_probe", code, &bindings, 0, &[])
}

/// Spins until the watchdog releases it (testing crash markers).
pub fn debug_stall(ctx: &Context) -> GpuResult<Kernel> {
    Kernel::new(ctx, "debug_stall", DEBUG_STALL, &[b::DEBUG_CONTROL], 0, &[])
}

/// The BSDF probe (tests): samples and evaluates bsdf.glsl for one `BsdfProbeParams`
/// case (PROBE_IN) into PROBE_OUT, all features on.
pub fn bsdf_probe(ctx: &Context) -> GpuResult<Kernel> {
    Kernel::new(
        ctx,
        "bsdf_probe",
        BSDF_PROBE,
        &[b::PROBE_IN, b::PROBE_OUT],
        0,
        &[],
    )
}
