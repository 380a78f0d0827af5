// Numbers shared by Rust and GLSL: binding slots, workgroup size, limits.
//
// This file is the one source of truth. `build.rs` `include!`s it and passes
// [`GLSL_DEFINES`] to every kernel as macro definitions, so GLSL never spells a
// binding number itself. Keep it free of `use` items: build.rs compiles it alone.

/// Invocations per workgroup of every kernel (a multiple of 8 and 32, the subgroup
/// sizes of lavapipe and NVIDIA, so subgroups are never partial).
pub const WORKGROUP_SIZE: u32 = 64;

/// Bounce slots of the profiling counters (§5, Figure 1). Bounces past the last slot
/// are counted in the last.
pub const PROFILE_MAX_BOUNCES: u32 = 1024;

/// Side in pixels of the square tile one workgroup of `bilateral_filter` covers
/// (FILTER_TILE² invocations, one per pixel).
pub const FILTER_TILE: u32 = 8;

/// Entries of the GPU traversal stack (glsl/bvh.glsl) at the least: a scene whose BVH
/// can need more (`BvhStats::stack_entries`) gets that many, through the specialization
/// constant BVH_STACK_ENTRIES. On an H100, 16 and 32 entries trace alike and 8 is 5-7%
/// slower (docs/results/gpu/h100-wave6).
pub const BVH_STACK_SIZE: u32 = 32;

/// The most stack entries a scene kernel is built with (8 bytes each, per lane); a BVH
/// that can need more is refused by `Renderer::with_bvh`.
pub const MAX_BVH_STACK: u32 = 512;

/// Bins of the restart histogram (§5, Figure 2); the last bin holds "this many or more".
pub const PROFILE_RESTART_BINS: u32 = 256;

/// The path tracer's cycle profile (`trace_paths_cycles`, VK_KHR_shader_clock): what
/// each subgroup of a megakernel dispatch spent, summed over subgroups per phase as
/// 64-bit (lo, hi) words after PROFILE_COUNTERS' lane counts. Cycles are the subgroup
/// clock's; the sections nest: VERTEX (tracing and shading a bounce's vertex) holds
/// EXTENSION (camera and extension rays' traversal) and SHADOW (shadow rays'), and
/// DISPATCH holds them and RESTART (regeneration, §3.1: jobs from the pool and their
/// camera rays). The steps count a traversal's node visits and triangle
/// tests as a subgroup runs them, and the lanes active in each, so lanes / steps is the
/// SIMD width the traversal keeps busy. DROPPED_READINGS counts the sections whose clock
/// went backwards or jumped by 2^30 cycles or more (half a second), which are left out of
/// their sums: a sum of the subgroup clock's low words cannot tell such a reading from a
/// long section, and one of them adds about 2^32 cycles.
pub mod profile_cycles {
    pub const DISPATCH: u32 = 0;
    pub const VERTEX: u32 = 1;
    pub const EXTENSION: u32 = 2;
    pub const SHADOW: u32 = 3;
    pub const RESTART: u32 = 4;
    pub const NODE_STEPS: u32 = 5;
    pub const NODE_LANES: u32 = 6;
    pub const TRIANGLE_STEPS: u32 = 7;
    pub const TRIANGLE_LANES: u32 = 8;
    pub const DROPPED_READINGS: u32 = 9;
    pub const COUNT: u32 = 10;
    /// Bits of the pipeline's CYCLE_PROFILE specialization constant (constant_id 2):
    /// time the sections, count the traversal steps. Counting costs more than timing.
    pub const TIME_SECTIONS: u32 = 1;
    pub const COUNT_STEPS: u32 = 2;
}

/// Storage-buffer binding slots of descriptor set 0, shared by every kernel.
pub mod binding {
    pub const FRAME: u32 = 0;
    pub const BVH_NODES: u32 = 1;
    pub const TRIANGLES: u32 = 2;
    pub const TRIANGLE_SHADING: u32 = 3;
    pub const MATERIALS: u32 = 4;
    pub const LIGHTS: u32 = 5;
    pub const PATH_STATES: u32 = 6;
    pub const SAMPLE_RESULTS: u32 = 7;
    pub const FILM: u32 = 8;
    pub const COUNTERS: u32 = 9;
    pub const PROFILE_COUNTERS: u32 = 10;
    pub const RAYS: u32 = 11;
    pub const HITS: u32 = 12;
    pub const PROBE_IN: u32 = 13;
    pub const PROBE_OUT: u32 = 14;
    pub const SAMPLE_POOL: u32 = 15;
    /// The joint bilateral filter: noisy radiance in, per-pixel guides, filtered out.
    pub const FILTER_INPUT: u32 = 16;
    pub const FILTER_GUIDES: u32 = 17;
    pub const FILTER_OUTPUT: u32 = 18;
    // Reserved for the materials and lights issue (#10) and BDPT (#11):
    /// Texture references: image index, sampler, TEXCOORD set and transform.
    pub const TEXTURE_REFS: u32 = 19;
    /// The scene's textures: every texel (RGBA8 packed in a u32) of every texture, one
    /// after another; TEXTURE_REFS say where each starts. (A storage buffer rather than
    /// an array of sampled images: lavapipe before Mesa 23 cannot index image arrays
    /// dynamically at all.)
    pub const TEXTURES: u32 = 20;
    /// KHR_lights_punctual lights.
    pub const PUNCTUAL_LIGHTS: u32 = 21;
    /// The environment: its map (a storage buffer of RGB texels, row-major) and its
    /// sampling tables (`EnvironmentParams`, then the marginal and conditional CDFs).
    pub const ENVIRONMENT_MAP: u32 = 22;
    pub const ENVIRONMENT_TABLES: u32 = 23;
    /// BDPT: the pool of light subpath vertices, and the film that t = 1 splats into.
    pub const LIGHT_VERTICES: u32 = 24;
    pub const SPLAT_FILM: u32 = 25;
    /// Per-triangle texture coordinates and tangents.
    pub const TRIANGLE_UVS: u32 = 26;
    /// The context's host-visible debug words (crash marker, stall release).
    pub const DEBUG_CONTROL: u32 = 27;
    /// The wavefront's queues (`wave` header, then the path slots of two extend queues
    /// and the refill queue), its hits and its shadow rays.
    pub const WAVE_QUEUES: u32 = 28;
    pub const WAVE_HITS: u32 = 29;
    pub const WAVE_SHADOW_RAYS: u32 = 30;
    /// The wavefront's path states, structure of arrays (`wave::STATE_GROUPS`).
    pub const WAVE_STATES: u32 = 31;
    /// The driver-rt benchmark peer (`render::rt_peer`): the driver's top-level
    /// acceleration structure over the scene's triangles.
    pub const ACCELERATION_STRUCTURE: u32 = 32;
    /// The driver-rt peer: the scene-order index of each BVH-order triangle (`u32`).
    pub const TRIANGLE_SOURCE: u32 = 33;
    /// `trace_rays` with refilling lanes: the next unclaimed ray (one `u32`).
    pub const RAY_FETCH: u32 = 34;
}

/// The wavefront path tracer (glsl/wavefront.comp): its stages (specialization
/// constant 0) and the words of the WAVE_QUEUES header.
pub mod wave {
    pub const GENERATE: u32 = 0;
    pub const EXTEND: u32 = 1;
    pub const SHADE: u32 = 2;
    pub const SHADOW: u32 = 3;
    pub const REFILL: u32 = 4;
    /// Sizes the shadow and refill dispatches after the shade stage.
    pub const ARGS: u32 = 5;
    /// The next wave's queue becomes the current one.
    pub const ROTATE: u32 = 6;
    pub const STAGES: u32 = 7;
    /// Header words: queue lengths, then the indirect dispatch arguments (x, y, z).
    pub const EXTEND_COUNT: u32 = 0;
    pub const NEXT_COUNT: u32 = 1;
    pub const SHADOW_COUNT: u32 = 2;
    pub const REFILL_COUNT: u32 = 3;
    pub const EXTEND_ARGS: u32 = 4;
    /// Waves that found work (counted by the rotate after each).
    pub const WAVES_RUN: u32 = 7;
    pub const SHADOW_ARGS: u32 = 8;
    pub const REFILL_ARGS: u32 = 12;
    /// (active, launched) lanes of stage k at words LANES + 2k (lane utilization); for
    /// the refilling extend and shadow stages, lanes tracing and lanes per step.
    pub const LANES: u32 = 16;
    /// The items the refilling extend and shadow stages have claimed of their queues.
    pub const EXTEND_CLAIMED: u32 = 30;
    pub const SHADOW_CLAIMED: u32 = 31;
    /// The extend stage's own dispatch arguments: with refilling lanes it launches at
    /// most that many lanes, where shade takes one lane a queue entry (EXTEND_ARGS).
    pub const EXTEND_TRACE_ARGS: u32 = 32;
    pub const HEADER_WORDS: u32 = 36;
    /// Path state of one slot as this many 16-byte groups, group g of every slot
    /// together (structure of arrays, so a warp's loads coalesce): origin and bsdf_pdf;
    /// direction and rng; throughput and depth; radiance and flags; job,
    /// paths_completed, segments_completed, restarts (glsl/wavefront.comp).
    pub const STATE_GROUPS: u32 = 5;
}
const _: () = assert!(wave::LANES + 2 * wave::STAGES <= wave::EXTEND_CLAIMED);
const _: () = assert!(wave::EXTEND_TRACE_ARGS + 3 <= wave::HEADER_WORDS);

/// Bits of `DispatchParams::flags`.
pub mod dispatch_flag {
    /// Give every lane its first pool job before the first bounce (lane i takes job i;
    /// with RESIDENT_LANES, the pool's next).
    pub const START_PATHS: u32 = 1;
    /// The batch's last dispatch: end any path still alive and, under primary-hit
    /// reuse, write each lane's sum to SAMPLE_RESULTS.
    pub const FINISH_BATCH: u32 = 2;
    /// The lane's paths reused one primary hit: write their mean with weight one.
    pub const LANE_MEAN: u32 = 4;
    /// With START_PATHS, in a regeneration dispatch drawing from the pool: only the
    /// subgroups the GPU runs at once start paths, each lane's first job taken from the
    /// pool. A subgroup that begins after another has left the dispatch was not resident
    /// with it, and stays idle for the whole batch (trace_paths.comp).
    pub const RESIDENT_LANES: u32 = 8;
    /// A closing dispatch (§3.3) that queues its live paths, compacted, for the next
    /// one (the job pool's closing queues, trace_paths.comp): it writes queue 1, or with
    /// COMPACT_ODD queue 0.
    pub const COMPACT_OUT: u32 = 16;
    /// A closing dispatch whose lanes are the paths a previous one queued (queue 0, or
    /// with COMPACT_ODD queue 1), dispatched indirectly by their count.
    pub const COMPACT_IN: u32 = 32;
    /// Which closing queue a compacting dispatch reads (1) and writes (0).
    pub const COMPACT_ODD: u32 = 64;
}

/// Words of the job pool (binding SAMPLE_POOL, glsl/job_pool.glsl): the next job, the
/// first dispatch's exits and resident lanes, the path-state slots of a closing queue,
/// then two closing queues of four words each (their path count, then the indirect
/// dispatch's workgroups x, y, z).
pub mod pool_word {
    pub const NEXT_JOB: u32 = 0;
    pub const RESIDENT_LANES: u32 = 2;
    pub const CLOSING_SLOTS: u32 = 3;
    pub const CLOSING_QUEUES: u32 = 4;
    pub const QUEUE_WORDS: u32 = 4;
    pub const COUNT: u32 = CLOSING_QUEUES + 2 * QUEUE_WORDS;
}

/// Bits of `PathState::flags`.
pub mod path_flag {
    pub const ALIVE: u32 = 1;
    pub const LANE_DONE: u32 = 2;
    pub const HAS_PRIMARY: u32 = 4;
    /// A regenerated path whose first vertex, the cached primary hit, is shaded next bounce.
    pub const PRIMARY_PENDING: u32 = 8;
    /// The path is inside a solid dielectric (KHR_materials_volume) whose material
    /// index is `flags >> MEDIUM_SHIFT` (one medium at a time: no nesting).
    pub const IN_MEDIUM: u32 = 16;
    pub const MEDIUM_SHIFT: u32 = 16;
}

/// Bits of `Material::flags`.
pub mod material_flag {
    pub const DOUBLE_SIDED: u32 = 1;
    /// alphaMode MASK: cut out below alpha_cutoff.
    pub const ALPHA_MASK: u32 = 2;
    /// alphaMode BLEND: stochastic transparency.
    pub const ALPHA_BLEND: u32 = 4;
    /// A solid dielectric (KHR_materials_volume, thicknessFactor > 0, transmissive):
    /// refracts and absorbs inside; always shaded as double-sided.
    pub const VOLUME: u32 = 8;
}

/// Bits of `TextureRef::flags`: how a texture is decoded, filtered and addressed.
pub mod texture_flag {
    /// RGB is sRGB-encoded (base colour, emissive); decoded to linear before filtering.
    pub const SRGB: u32 = 1;
    /// Nearest texel (glTF magFilter NEAREST) instead of bilinear.
    pub const NEAREST: u32 = 2;
    /// Two bits each: the wrap mode along u (wrapS) and v (wrapT).
    pub const WRAP_S_SHIFT: u32 = 2;
    pub const WRAP_T_SHIFT: u32 = 4;
    pub const WRAP_REPEAT: u32 = 0;
    pub const WRAP_MIRRORED_REPEAT: u32 = 1;
    pub const WRAP_CLAMP: u32 = 2;
}

/// `Light::kind`: what an entry of the one emitter distribution (binding LIGHTS) is.
pub mod light_kind {
    /// An emissive triangle (`Light::index`: its BVH-order index).
    pub const TRIANGLE: u32 = 0;
    /// A KHR_lights_punctual light (`Light::index`: its slot in PUNCTUAL_LIGHTS).
    pub const PUNCTUAL: u32 = 1;
    /// The environment (ENVIRONMENT_TABLES).
    pub const ENVIRONMENT: u32 = 2;
}

/// `PunctualLight::kind`.
pub mod punctual_kind {
    pub const POINT: u32 = 0;
    pub const SPOT: u32 = 1;
    pub const DIRECTIONAL: u32 = 2;
}

/// `EnvironmentParams::kind`.
pub mod environment_kind {
    /// Black: rays that leave the scene carry nothing.
    pub const NONE: u32 = 0;
    /// The same radiance from every direction, sampled uniformly over the sphere.
    pub const CONSTANT: u32 = 1;
    /// An equirectangular map, importance-sampled by its tables.
    pub const MAP: u32 = 2;
}

/// Bits of the SCENE_FEATURES specialization constant (`scene::ShadingFeatures`): code
/// for a feature the scene does not use is compiled away.
pub mod scene_feature {
    pub const TEXTURES: u32 = 1;
    pub const NORMAL_MAPS: u32 = 2;
    pub const SPECULAR: u32 = 4;
    pub const ALPHA: u32 = 8;
    pub const PUNCTUAL_LIGHTS: u32 = 16;
    pub const TRANSMISSION: u32 = 32;
    pub const ENVIRONMENT: u32 = 64;
}

/// Specialization constant id of SCENE_FEATURES in every kernel that reads the scene
/// (`Kernel::new` maps entry i of its list to constant_id i).
pub const SPEC_SCENE_FEATURES: u32 = 1;

/// Specialization constant id of BVH_STACK_ENTRIES, the traversal stack's size, in every
/// kernel that traces the scene's BVH.
pub const SPEC_BVH_STACK_ENTRIES: u32 = 3;
/// Specialization constant id of BVH_IF_IF, the traversal pass's form (glsl/bvh.glsl),
/// in every kernel that traces rays.
pub const SPEC_BVH_IF_IF: u32 = 4;

/// Bits of `FrameParams::flags`.
pub mod frame_flag {
    /// Restarts reuse the lane's primary hit (§3.2, the paper's per-lane variant)
    /// instead of taking the next pixel sample from the pool.
    pub const REUSE_PRIMARY_HIT: u32 = 1;
}

/// BDPT debug controls (`BdptParams`): a strategy filter that lets every strategy but
/// one, and the MIS weight switch, so strategies can be checked one by one (pbrt-v4's
/// per-strategy images).
pub mod bdpt_flag {
    /// Every strategy that contributes counts with weight 1 (no MIS).
    pub const UNWEIGHTED: u32 = 1;
}

/// Values of `FrameParams::projection`.
pub mod projection {
    pub const PERSPECTIVE: u32 = 0;
    pub const ORTHOGRAPHIC: u32 = 1;
}

/// `FilterGuide::class`: the filter mixes only pixels of one class.
pub mod guide_class {
    /// The pixel-centre ray left the scene.
    pub const MISS: u32 = 0;
    /// A surface that does not emit.
    pub const SURFACE: u32 = 1;
    /// An emitter: `EMITTER + material index`, so a light never bleeds into the
    /// surfaces around it (whose guides it may share: the Cornell box's light and
    /// ceiling face the same way, at nearly the same depth, with the same albedo).
    pub const EMITTER: u32 = 2;
    /// Flag bit: the pixel's footprint may straddle an edge (its 2x2 sub-pixel hits
    /// disagree with its centre, or a neighbour is of another class). Its colour mixes
    /// both sides while its guide names one, so it is never a neighbour of a whole
    /// pixel (a light's anti-aliased outline would bleed into the ceiling around it);
    /// it mixes only with pixels split the same way (bits SPLIT_SHIFT.. hold which
    /// sub-pixel hits disagree) in a narrower window (`FilterSettings::mixed_radius`).
    pub const MIXED: u32 = 0x8000_0000;
    pub const SPLIT_SHIFT: u32 = 27;
    /// The bits above the class itself.
    pub const FLAGS: u32 = MIXED | 0xF << SPLIT_SHIFT;
}

/// Specialization constant ids of `bilateral_filter` (`Kernel::new` maps entry i of
/// its list to constant_id i), so a term that is off is compiled away.
pub mod filter_spec {
    /// Filter irradiance (radiance / albedo), then multiply the albedo back.
    pub const DEMODULATE: u32 = 0;
    /// Weigh neighbours by their (demodulated) colour difference too.
    pub const COLOR_WEIGHT: u32 = 1;
}

/// The BSDF probe (tests/bsdf.rs): `BsdfProbeParams::mode` values and the floats of one
/// answer in PROBE_OUT.
pub mod bsdf_probe {
    /// Draw samples: wi (3), pdf, weight f cos / pdf (3), 1 if delta, bsdf_pdf(wo, wi),
    /// bsdf_eval_cos(wo, wi) (3).
    pub const SAMPLE: u32 = 0;
    /// Evaluate at given wi: bsdf_pdf(wo, wi), bsdf_eval_cos(wo, wi) (3), then the same
    /// with wo and wi swapped (4), then 0 (4).
    pub const EVALUATE: u32 = 1;
    pub const WORDS: u32 = 12;
    /// `BsdfProbeParams::volume`: thin-walled transmission, or a solid dielectric
    /// entered (wo outside) or left (wo inside).
    pub const THIN_WALLED: u32 = 0;
    pub const ENTERING: u32 = 1;
    pub const LEAVING: u32 = 2;
}

const _: () = assert!(WORKGROUP_SIZE.is_multiple_of(32));

/// Names and values handed to GLSL as `#define NAME VALUE`.
pub const GLSL_DEFINES: &[(&str, u32)] = &[
    ("WORKGROUP_SIZE", WORKGROUP_SIZE),
    ("PROFILE_MAX_BOUNCES", PROFILE_MAX_BOUNCES),
    ("PROFILE_RESTART_BINS", PROFILE_RESTART_BINS),
    ("CYCLES_DISPATCH", profile_cycles::DISPATCH),
    ("CYCLES_VERTEX", profile_cycles::VERTEX),
    ("CYCLES_EXTENSION", profile_cycles::EXTENSION),
    ("CYCLES_SHADOW", profile_cycles::SHADOW),
    ("CYCLES_RESTART", profile_cycles::RESTART),
    ("CYCLES_NODE_STEPS", profile_cycles::NODE_STEPS),
    ("CYCLES_NODE_LANES", profile_cycles::NODE_LANES),
    ("CYCLES_TRIANGLE_STEPS", profile_cycles::TRIANGLE_STEPS),
    ("CYCLES_TRIANGLE_LANES", profile_cycles::TRIANGLE_LANES),
    ("CYCLES_DROPPED_READINGS", profile_cycles::DROPPED_READINGS),
    ("CYCLES_COUNT", profile_cycles::COUNT),
    ("CYCLE_PROFILE_SECTIONS", profile_cycles::TIME_SECTIONS),
    ("CYCLE_PROFILE_STEPS", profile_cycles::COUNT_STEPS),
    ("FILTER_TILE", FILTER_TILE),
    ("BVH_STACK_SIZE", BVH_STACK_SIZE),
    ("BINDING_FRAME", binding::FRAME),
    ("BINDING_BVH_NODES", binding::BVH_NODES),
    ("BINDING_TRIANGLES", binding::TRIANGLES),
    ("BINDING_TRIANGLE_SHADING", binding::TRIANGLE_SHADING),
    ("BINDING_MATERIALS", binding::MATERIALS),
    ("BINDING_LIGHTS", binding::LIGHTS),
    ("BINDING_PATH_STATES", binding::PATH_STATES),
    ("BINDING_SAMPLE_RESULTS", binding::SAMPLE_RESULTS),
    ("BINDING_SAMPLE_POOL", binding::SAMPLE_POOL),
    ("BINDING_FILM", binding::FILM),
    ("BINDING_COUNTERS", binding::COUNTERS),
    ("BINDING_PROFILE_COUNTERS", binding::PROFILE_COUNTERS),
    ("BINDING_RAYS", binding::RAYS),
    ("BINDING_HITS", binding::HITS),
    ("BINDING_RAY_FETCH", binding::RAY_FETCH),
    ("BINDING_PROBE_IN", binding::PROBE_IN),
    ("BINDING_PROBE_OUT", binding::PROBE_OUT),
    ("BINDING_FILTER_INPUT", binding::FILTER_INPUT),
    ("BINDING_FILTER_GUIDES", binding::FILTER_GUIDES),
    ("BINDING_FILTER_OUTPUT", binding::FILTER_OUTPUT),
    ("BINDING_TEXTURE_REFS", binding::TEXTURE_REFS),
    ("BINDING_TEXTURES", binding::TEXTURES),
    ("BINDING_PUNCTUAL_LIGHTS", binding::PUNCTUAL_LIGHTS),
    ("BINDING_ENVIRONMENT_MAP", binding::ENVIRONMENT_MAP),
    ("BINDING_ENVIRONMENT_TABLES", binding::ENVIRONMENT_TABLES),
    ("BINDING_LIGHT_VERTICES", binding::LIGHT_VERTICES),
    ("BINDING_SPLAT_FILM", binding::SPLAT_FILM),
    ("BINDING_TRIANGLE_UVS", binding::TRIANGLE_UVS),
    ("BINDING_DEBUG_CONTROL", binding::DEBUG_CONTROL),
    ("BINDING_WAVE_QUEUES", binding::WAVE_QUEUES),
    ("BINDING_WAVE_HITS", binding::WAVE_HITS),
    ("BINDING_WAVE_SHADOW_RAYS", binding::WAVE_SHADOW_RAYS),
    ("BINDING_WAVE_STATES", binding::WAVE_STATES),
    ("WAVE_STATE_GROUPS", wave::STATE_GROUPS),
    ("WAVE_GENERATE", wave::GENERATE),
    ("WAVE_EXTEND", wave::EXTEND),
    ("WAVE_SHADE", wave::SHADE),
    ("WAVE_SHADOW", wave::SHADOW),
    ("WAVE_REFILL", wave::REFILL),
    ("WAVE_ARGS", wave::ARGS),
    ("WAVE_ROTATE", wave::ROTATE),
    ("WAVE_EXTEND_COUNT", wave::EXTEND_COUNT),
    ("WAVE_NEXT_COUNT", wave::NEXT_COUNT),
    ("WAVE_SHADOW_COUNT", wave::SHADOW_COUNT),
    ("WAVE_REFILL_COUNT", wave::REFILL_COUNT),
    ("WAVE_EXTEND_ARGS", wave::EXTEND_ARGS),
    ("WAVE_WAVES_RUN", wave::WAVES_RUN),
    ("WAVE_SHADOW_ARGS", wave::SHADOW_ARGS),
    ("WAVE_REFILL_ARGS", wave::REFILL_ARGS),
    ("WAVE_LANES", wave::LANES),
    ("WAVE_EXTEND_CLAIMED", wave::EXTEND_CLAIMED),
    ("WAVE_SHADOW_CLAIMED", wave::SHADOW_CLAIMED),
    ("WAVE_EXTEND_TRACE_ARGS", wave::EXTEND_TRACE_ARGS),
    ("WAVE_HEADER_WORDS", wave::HEADER_WORDS),
    (
        "BINDING_ACCELERATION_STRUCTURE",
        binding::ACCELERATION_STRUCTURE,
    ),
    ("BINDING_TRIANGLE_SOURCE", binding::TRIANGLE_SOURCE),
    ("DISPATCH_START_PATHS", dispatch_flag::START_PATHS),
    ("DISPATCH_FINISH_BATCH", dispatch_flag::FINISH_BATCH),
    ("DISPATCH_LANE_MEAN", dispatch_flag::LANE_MEAN),
    ("DISPATCH_RESIDENT_LANES", dispatch_flag::RESIDENT_LANES),
    ("DISPATCH_COMPACT_OUT", dispatch_flag::COMPACT_OUT),
    ("DISPATCH_COMPACT_IN", dispatch_flag::COMPACT_IN),
    ("DISPATCH_COMPACT_ODD", dispatch_flag::COMPACT_ODD),
    ("PATH_ALIVE", path_flag::ALIVE),
    ("PATH_LANE_DONE", path_flag::LANE_DONE),
    ("PATH_HAS_PRIMARY", path_flag::HAS_PRIMARY),
    ("PATH_PRIMARY_PENDING", path_flag::PRIMARY_PENDING),
    ("PATH_IN_MEDIUM", path_flag::IN_MEDIUM),
    ("PATH_MEDIUM_SHIFT", path_flag::MEDIUM_SHIFT),
    ("MATERIAL_DOUBLE_SIDED", material_flag::DOUBLE_SIDED),
    ("MATERIAL_ALPHA_MASK", material_flag::ALPHA_MASK),
    ("MATERIAL_ALPHA_BLEND", material_flag::ALPHA_BLEND),
    ("MATERIAL_VOLUME", material_flag::VOLUME),
    ("FEATURE_TEXTURES", scene_feature::TEXTURES),
    ("FEATURE_NORMAL_MAPS", scene_feature::NORMAL_MAPS),
    ("FEATURE_SPECULAR", scene_feature::SPECULAR),
    ("FEATURE_ALPHA", scene_feature::ALPHA),
    ("FEATURE_PUNCTUAL_LIGHTS", scene_feature::PUNCTUAL_LIGHTS),
    ("FEATURE_TRANSMISSION", scene_feature::TRANSMISSION),
    ("FEATURE_ENVIRONMENT", scene_feature::ENVIRONMENT),
    ("LIGHT_KIND_TRIANGLE", light_kind::TRIANGLE),
    ("LIGHT_KIND_PUNCTUAL", light_kind::PUNCTUAL),
    ("LIGHT_KIND_ENVIRONMENT", light_kind::ENVIRONMENT),
    ("PUNCTUAL_POINT", punctual_kind::POINT),
    ("PUNCTUAL_SPOT", punctual_kind::SPOT),
    ("PUNCTUAL_DIRECTIONAL", punctual_kind::DIRECTIONAL),
    ("ENVIRONMENT_KIND_NONE", environment_kind::NONE),
    ("ENVIRONMENT_KIND_CONSTANT", environment_kind::CONSTANT),
    ("ENVIRONMENT_KIND_MAP", environment_kind::MAP),
    ("SPEC_SCENE_FEATURES", SPEC_SCENE_FEATURES),
    ("SPEC_BVH_STACK_ENTRIES", SPEC_BVH_STACK_ENTRIES),
    ("SPEC_BVH_IF_IF", SPEC_BVH_IF_IF),
    ("TEXTURE_SRGB", texture_flag::SRGB),
    ("TEXTURE_NEAREST", texture_flag::NEAREST),
    ("TEXTURE_WRAP_S_SHIFT", texture_flag::WRAP_S_SHIFT),
    ("TEXTURE_WRAP_T_SHIFT", texture_flag::WRAP_T_SHIFT),
    ("TEXTURE_WRAP_REPEAT", texture_flag::WRAP_REPEAT),
    (
        "TEXTURE_WRAP_MIRRORED_REPEAT",
        texture_flag::WRAP_MIRRORED_REPEAT,
    ),
    ("TEXTURE_WRAP_CLAMP", texture_flag::WRAP_CLAMP),
    ("FRAME_REUSE_PRIMARY_HIT", frame_flag::REUSE_PRIMARY_HIT),
    ("BDPT_UNWEIGHTED", bdpt_flag::UNWEIGHTED),
    ("PROJECTION_PERSPECTIVE", projection::PERSPECTIVE),
    ("PROJECTION_ORTHOGRAPHIC", projection::ORTHOGRAPHIC),
    ("GUIDE_MIXED", guide_class::MIXED),
    ("BSDF_PROBE_SAMPLE", bsdf_probe::SAMPLE),
    ("BSDF_PROBE_EVALUATE", bsdf_probe::EVALUATE),
    ("BSDF_PROBE_WORDS", bsdf_probe::WORDS),
    ("BSDF_PROBE_THIN_WALLED", bsdf_probe::THIN_WALLED),
    ("BSDF_PROBE_ENTERING", bsdf_probe::ENTERING),
    ("BSDF_PROBE_LEAVING", bsdf_probe::LEAVING),
    ("FILTER_SPEC_DEMODULATE", filter_spec::DEMODULATE),
    ("FILTER_SPEC_COLOR_WEIGHT", filter_spec::COLOR_WEIGHT),
];

/// Kernels that build.rs compiles: (SPIR-V name, GLSL source under glsl/, extra defines).
/// Profiling variants are the same source with `PROFILE` defined, so the measured code
/// is the shipped code. The source's extension is its shader stage (glslang's
/// convention): `.comp` compute; `.rgen`, `.rmiss`, `.rchit` the ray generation, miss
/// and closest-hit stages of the driver-rt benchmark peer (GL_EXT_ray_tracing), which
/// only a device offering VK_KHR_ray_tracing_pipeline ever loads.
pub const KERNEL_SOURCES: &[(&str, &str, &[&str])] = &[
    ("trace_paths", "trace_paths.comp", &[]),
    ("trace_paths_profile", "trace_paths.comp", &["PROFILE"]),
    (
        "trace_paths_cycles",
        "trace_paths.comp",
        &["PROFILE", "PROFILE_CYCLES"],
    ),
    ("bdpt_trace_light_paths", "bdpt_trace_light_paths.comp", &[]),
    ("bdpt_trace_eye_paths", "bdpt_trace_eye_paths.comp", &[]),
    (
        "bdpt_trace_eye_paths_profile",
        "bdpt_trace_eye_paths.comp",
        &["PROFILE"],
    ),
    ("accumulate_film", "accumulate_film.comp", &[]),
    ("wavefront", "wavefront.comp", &[]),
    ("trace_rays", "trace_rays.comp", &[]),
    ("primary_aov", "primary_aov.comp", &[]),
    ("bilateral_filter", "bilateral_filter.comp", &[]),
    ("layout_probe", "layout_probe.comp", &[]),
    ("scene_probe", "layout_probe.comp", &["SCENE_PROBE"]),
    ("debug_stall", "debug_stall.comp", &[]),
    ("bsdf_probe", "bsdf_probe.comp", &[]),
    ("driver_rt_trace_rays", "driver_rt_trace_rays.rgen", &[]),
    ("driver_rt_miss", "driver_rt_miss.rmiss", &[]),
    ("driver_rt_closest_hit", "driver_rt_closest_hit.rchit", &[]),
];

/// Kernels that read the scene's read-only arrays (kernels.rs SCENE): build.rs compiles
/// each a second time with TEXEL_READS_DEFINE, as "NAME_texel", which reads those arrays
/// through uniform texel buffers (glsl/scene.glsl) for devices where
/// `Context::texel_reads` is set.
pub const TEXEL_READ_KERNELS: &[&str] = &[
    "trace_paths",
    "trace_paths_profile",
    "trace_paths_cycles",
    "bdpt_trace_light_paths",
    "bdpt_trace_eye_paths",
    "bdpt_trace_eye_paths_profile",
    "wavefront",
    "trace_rays",
    "primary_aov",
    "scene_probe",
];
pub const TEXEL_READS_DEFINE: &str = "SCENE_TEXEL_BUFFERS";
