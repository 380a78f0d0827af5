//! The integrators' common driver, and the path tracer, NO and PR (§3): each pass
//! gives every pixel the same number of samples, cut into batches; a batch is a pool of
//! jobs (pixel samples) traced by the regeneration dispatches (PR) and the closing
//! dispatches, then added to the film. BDPT (`super::bdpt`) runs the same batches with
//! its light subpaths traced first and its own eye kernels.

use super::bdpt::{self, LightSubpaths};
use super::cut::CutDepth;
use super::kernels::{self, Profiling};
use super::layout::{
    BounceCounters, Counters, DispatchParams, FilmPixel, PathState, SampleResult, SubpathState,
};
use super::renderer::{cached, check_fits, check_image_size, groups, Renderer};
use super::shared::{
    binding as b, dispatch_flag, frame_flag, pool_word, profile_cycles, PROFILE_MAX_BOUNCES,
    PROFILE_RESTART_BINS, WORKGROUP_SIZE,
};
use super::stats::{CycleProfile, ProfileData, RenderStats, Scope};
use super::wavefront::{self, Wavefront};
use super::{Mode, Normalization, RenderError, RenderSettings, ResidentLanes};
use crate::gpu::{BindGroup, Buffer, Context, Kernel, Readback};
use crate::output::Image;
use crate::scene::Camera;
use std::time::Instant;

/// Words of the cycle profile in PROFILE_COUNTERS, after the phases' lane counts: a
/// (lo, hi) pair per counter and phase (glsl/trace_paths.comp `phase_cycles`).
const CYCLE_WORDS: usize = 2 * 2 * profile_cycles::COUNT as usize;

/// Whether `settings` can have the cycle profile on `ctx`.
fn check_cycle_profile(ctx: &Context, settings: &RenderSettings) -> Result<(), RenderError> {
    if !settings.profile {
        return Err(RenderError::Settings(
            "the cycle profile is a part of the profiling counters: it needs profile on".into(),
        ));
    }
    if !matches!(settings.mode, Mode::No | Mode::Pr) {
        return Err(RenderError::Settings(format!(
            "the cycle profile times the path tracer's megakernels (NO, PR), not {}",
            settings.mode.name()
        )));
    }
    if !ctx.has_subgroup_clock() {
        return Err(RenderError::Settings(format!(
            "the cycle profile reads the subgroup clock, which {} does not offer \
             (VK_KHR_shader_clock, shaderSubgroupClock)",
            ctx.info().name
        )));
    }
    Ok(())
}

/// Lane-bounces per dispatch by default. On lavapipe each dispatch costs some 5 ms
/// besides its work, and each lane loads and stores its path state once a dispatch.
/// Cornell box 256x256 (session 9, two runs each), 2^18 against 2^20: NO 64 spp
/// 8.2-8.3 s against 5.7-5.9 s (longest dispatch 54-64 ms either way); PR 64 spp
/// 3.5-3.6 s against 3.2 s (longest 115 against 300 ms); BDPT 16 spp 4.6 against
/// 4.4-4.5 s; the wavefront, which sizes its own dispatches, unchanged. 2^22 gains PR
/// 4% more at 0.7 s dispatches, which Ctrl-C and the viewer would wait on.
const GPU_BUDGET: u64 = 1 << 24;
const CPU_BUDGET: u64 = 1 << 20;
/// The most bounces of one dispatch on a CPU device. llvmpipe ends every loop of a
/// shader invocation once all its loops together have gone round 65 535 times (Mesa's
/// LP_MAX_TGSI_LOOP_ITERATIONS, one counter an invocation), and a traversal cut there
/// returns a wrong hit: a 4x4 Sibenik at 4 096 spp, whose 1 024 lanes got up to 1 024
/// bounces a dispatch, came out 0.3% off NO and different from run to run, where it is
/// NO's image to the bit. 32 is what CPU_BUDGET gives a full set of CPU_LANES_PR lanes, so
/// only renders of few lanes take more dispatches (docs/results/gpu/h100-wave7).
const CPU_MAX_DISPATCH_BOUNCES: u32 = 32;
/// Lanes of one batch (path state is 132 bytes a lane). NO gives each lane one sample,
/// so it wants many; PR lanes take samples from the pool until it is empty, so about
/// as many as the device keeps resident do (persistent threads, Aila and Laine 2009):
/// on a GPU, PR's first batch has GPU_LANES_PR and measures them (ResidentLanes).
const GPU_LANES_NO: u64 = 1 << 20;
const GPU_LANES_PR: u64 = 1 << 18;
const CPU_LANES_NO: u64 = 1 << 15;
/// lavapipe runs a dispatch's workgroups a few at a time, each through all its bounces:
/// with 4096 PR lanes (64 bounces a dispatch) the first workgroups drained the pool and
/// the rest idled from bounce 1 (31% idle), though the wall time was alike (Cornell
/// 256x256: 3.85 against 3.33 Mrays/s). 32768 lanes keep dispatches at 8 bounces, so
/// every lane draws from the pool.
const CPU_LANES_PR: u64 = 1 << 15;
/// PR's batches on a GPU, unless their lanes are set: the first measures the lanes the
/// GPU runs at once and later ones have that many, one wave a dispatch. On an H200
/// (docs/results/gpu/h200-wave10 run 3) that is 101 376 lanes, 2^18 being 2.59 waves,
/// and PR gains 1.5% on the Cornell box and 3.7% on Sponza, Sibenik within 0.3%; later
/// sessions of the renderer skip the short batch (ResidentMeasure), as `--lanes 101376`
/// does there (+4-5% on the Cornell box and Sponza). CPU devices run a dispatch's
/// workgroups a few at a time, so every lane starts there.
fn default_resident_lanes(is_cpu: bool, settings: &RenderSettings) -> ResidentLanes {
    if is_cpu || settings.lanes.is_some() {
        ResidentLanes::Off
    } else {
        ResidentLanes::FirstBatch
    }
}

/// What a renderer's first batch on resident lanes found (`ResidentLanes::FirstBatch`),
/// kept for its later sessions with the same kernel, which so skip the short batch: the
/// lanes that batch had, and the lanes the GPU ran at once where some were late.
#[derive(Clone, Copy, Debug)]
pub(super) struct ResidentMeasure {
    batch_lanes: u32,
    resident: Option<u32>,
}

/// Lanes of the batches after a measure of `resident` lanes, in whole workgroups, so
/// that each of their dispatches runs in one wave.
fn lanes_after_measure(resident: u32) -> u32 {
    (resident / WORKGROUP_SIZE * WORKGROUP_SIZE).max(WORKGROUP_SIZE)
}

/// BDPT PR's batch on a GPU (its pool is a batch's light subpaths, so there are a
/// quarter as many lanes as jobs at most): fewer lanes than PR's 2^18, as each takes
/// more jobs before the pool is empty and the closing phase's share shrinks. On an H200
/// (docs/results/gpu/h200-wave11 run 2) 135 168 lanes ran Table 1's BDPT 0.3-8.0%
/// faster than 2^18, and 67 584 within 2% of 135 168, but 33 792 lost 9-26% against
/// 2^18: too few lanes cost more than too many, so the larger of the two.
const GPU_LANES_BDPT_PR: u64 = 135_168;
/// Path slots of the wavefront: Laine et al. (2013) keep about a million paths in
/// flight on a GPU, so that every stage's queue fills the device.
const GPU_LANES_WAVEFRONT: u64 = 1 << 20;
const CPU_LANES_WAVEFRONT: u64 = 1 << 15;
/// Sample results of one batch (16 bytes each): a PR batch holds about Tr / la samples
/// per lane, so its regeneration phase lasts about Tr bounces.
const GPU_SLOTS: u64 = 1 << 23;
const CPU_SLOTS: u64 = 1 << 20;

/// How one pass is cut into batches: every batch covers `block` pixels times
/// `samples` samples (the last block may be smaller).
#[derive(Clone, Copy, Debug)]
struct PassPlan {
    block: u32,
    samples: u32,
    /// Bounces of the regeneration phase under primary-hit reuse (Tr, or fewer in a
    /// last pass that needs fewer paths).
    reuse_bounces: u32,
}

/// Whether a pass ran to its end or was cancelled at a dispatch boundary (its partial
/// batch is then discarded, so the film holds only whole samples).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassOutcome {
    Completed,
    Cancelled,
}

/// A progressive render in progress: path state, the pool of pixel samples, the f64
/// film, counters.
///
/// Each pass adds the same number of samples to every pixel. A pass is cut into
/// batches; a batch is a pool of jobs (pixel samples). NO gives each lane one job; PR
/// lanes take the next job whenever a path ends (§3.1) until the pool is empty, then
/// the closing phase finishes the paths still alive (§3.3). Every job's result lands
/// in its own slot, so each pixel gets exactly its samples whatever the path lengths.
pub struct Session<'r, 'c> {
    renderer: &'r Renderer<'c>,
    settings: RenderSettings,
    pub cut: CutDepth,
    /// The eye paths (path tracing's only paths) of the megakernels, or the wavefront.
    eye: EyePaths<'r>,
    /// BDPT: the light subpaths, traced before each batch's eye paths.
    light: Option<LightSubpaths<'r>>,
    dispatcher: Dispatcher<'r, 'c>,
    _buffers: Vec<Buffer>,
    film: Buffer,
    lane_cap: u32,
    slot_cap: u32,
    /// PR drawing from the pool: which lanes start paths (RenderSettings::resident_lanes);
    /// `FirstBatch` turns to `Off` once the first batch has run.
    resident_lanes: ResidentLanes,
    budget: u64,
    /// The most bounces of one dispatch (CPU_MAX_DISPATCH_BOUNCES on CPU devices).
    max_dispatch_bounces: u32,
    samples: u32,
    /// Paths summed into the film (under reuse, more than one per sample).
    film_paths: u64,
    pass: u32,
    /// PR restarts reuse the primary hit (§3.2) instead of drawing from the pool.
    reuse: bool,
    /// Under reuse: a lane's paths share one pixel sample; write their mean.
    lane_mean: bool,
    compaction: Option<Compaction>,
    started: Instant,
}

/// How eye paths are traced: by the megakernels' phases, or by the wavefront's stages.
enum EyePaths<'r> {
    Phases(Tracer<'r>),
    Waves(Wavefront<'r>),
}

/// The dispatches of one kind of path (eye paths, or BDPT light subpaths): its
/// pipelines, descriptor set and job pool.
pub(super) struct Tracer<'r> {
    pub(super) regenerate: Option<&'r Kernel>,
    pub(super) close: &'r Kernel,
    pub(super) group: BindGroup,
    pub(super) pool: Buffer,
    pub(super) pool_readback: Readback,
    pub(super) regeneration_scope: Scope,
    pub(super) closing_scope: Scope,
    /// Whether the batch's last dispatch adds the sample results to the film.
    pub(super) accumulates: bool,
}

impl<'r> Tracer<'r> {
    pub(super) fn new(
        ctx: &Context,
        regenerate: Option<&'r Kernel>,
        close: &'r Kernel,
        bindings: &[(u32, &Buffer)],
        scopes: (Scope, Scope),
        accumulates: bool,
    ) -> Result<Self, RenderError> {
        let pool = ctx.create_buffer("job pool", SAMPLE_POOL_BYTES)?;
        let pool_readback = ctx.create_readback("job pool (readback)", SAMPLE_POOL_BYTES)?;
        let mut bindings = bindings.to_vec();
        bindings.push((b::SAMPLE_POOL, &pool));
        // The regeneration and closing pipelines have identically defined set layouts,
        // so one descriptor set serves both (Vulkan's layout compatibility).
        let group = ctx.bind_group(close, &bindings)?;
        Ok(Self {
            regenerate,
            close,
            group,
            pool,
            pool_readback,
            regeneration_scope: scopes.0,
            closing_scope: scopes.1,
            accumulates,
        })
    }
}

/// What every dispatch of a session shares: the counters and their readbacks, the
/// film accumulation, and the totals.
struct Dispatcher<'r, 'c> {
    ctx: &'c Context,
    accumulate: &'r Kernel,
    group_accumulate: BindGroup,
    counters: Buffer,
    counters_readback: Readback,
    profile: Option<(Buffer, Readback)>,
    stats: RenderStats,
    profile_data: ProfileData,
    /// Debugging the watchdog (RenderSettings::debug_stall): a dispatch that stalls
    /// until released, recorded once before the first batch's last dispatch.
    stall: Option<&'r Kernel>,
    stall_pending: bool,
}

/// The job pool's words (glsl/job_pool.glsl `SamplePool`) after a dispatch.
#[derive(Clone, Copy, Debug)]
struct PoolWords {
    /// Jobs handed out, counting takes past the pool's end.
    next_job: u32,
    /// Lanes that started a path in a RESIDENT_LANES dispatch.
    resident_lanes: u32,
}

/// Bytes of glsl/job_pool.glsl's `SamplePool` (shared.rs `pool_word`).
pub(super) const SAMPLE_POOL_BYTES: u64 = pool_word::COUNT as u64 * 4;

/// The closing phase compacted (§3.3; trace_paths.comp `queue_live_path`): once a
/// dispatch of `every` bounces, its live paths are queued densely for the next, at most
/// `COMPACTIONS` times a batch; the rest of lm runs without. `every` is the live paths'
/// half-life under Russian roulette, ln 2 / ln(1 / ρS) bounces.
#[derive(Clone, Copy, Debug)]
struct Compaction {
    /// Path-state slots of each closing queue: the batch's lanes.
    slots: u32,
    every: u32,
}

/// Compactions of one closing phase: after 8 half-lives about 1/256 of its paths are
/// left, whose dispatches are cheap however they run.
const COMPACTIONS: usize = 8;

impl Compaction {
    /// `rho`: ρS as lm used it, within [RHO_MIN, RHO_MAX] (cut.rs), so the half-life is
    /// finite and positive.
    fn new(slots: u32, rho: f64) -> Self {
        let every = (std::f64::consts::LN_2 / (1.0 / rho).ln()).round();
        Self {
            slots,
            every: every.clamp(1.0, 1024.0) as u32,
        }
    }

    /// Bounces of each closing dispatch, `closing` in all, each at most `per`.
    fn schedule(&self, closing: u32, per: u32) -> Vec<u32> {
        let mut steps = Vec::new();
        let mut left = closing;
        while left > 0 {
            let n = if steps.len() < COMPACTIONS {
                self.every
            } else {
                left
            };
            let n = n.min(left).min(per);
            steps.push(n);
            left -= n;
        }
        steps
    }
}

/// How one batch runs through a [`Tracer`].
#[derive(Clone, Copy, Debug)]
struct PhasePlan {
    /// Lane-bounces per dispatch, over the lanes.
    bounces_per_dispatch: u32,
    /// Bounces of the closing phase: the longest a path may be.
    closing_bounces: u32,
    /// Under primary-hit reuse: the regeneration phase's bounces.
    reuse_bounces: Option<u32>,
    lane_mean: bool,
    /// Only the lanes the GPU runs at once start paths (dispatch_flag::RESIDENT_LANES).
    resident_lanes: bool,
    /// The closing phase's compaction, where its paths may move between lanes.
    compaction: Option<Compaction>,
}

impl<'r, 'c> Session<'r, 'c> {
    pub(super) fn new(
        renderer: &'r Renderer<'c>,
        settings: &RenderSettings,
        camera: &Camera,
    ) -> Result<Self, RenderError> {
        let ctx = renderer.ctx;
        let info = ctx.info();
        let (w, h) = (settings.width, settings.height);
        check_image_size(ctx, w, h, std::mem::size_of::<FilmPixel>() as u64)?;
        if settings.mode.regenerates() && !settings.mode.is_wavefront() && settings.tr == 0 {
            return Err(RenderError::Settings(
                "Tr 0: the regeneration phase needs at least one bounce".into(),
            ));
        }
        let is_bdpt = settings.mode.is_bdpt();
        let is_wavefront = settings.mode.is_wavefront();
        if is_wavefront && settings.profile {
            return Err(RenderError::Settings(
                "per-bounce profiling counts the megakernels' lanes (NO, PR, BDPT); the \
                 wavefront reports lane utilization per stage in its statistics"
                    .into(),
            ));
        }
        if settings.profile_cycles.any() {
            check_cycle_profile(ctx, settings)?;
        }
        if is_bdpt {
            bdpt::check_settings(settings, camera, renderer.features)?;
        }
        let cut = renderer.cut_depth(settings.c)?;
        let pixels = w as u64 * h as u64;
        let budget = settings
            .dispatch_budget
            .unwrap_or(if info.is_cpu { CPU_BUDGET } else { GPU_BUDGET })
            .max(WORKGROUP_SIZE as u64);
        // §3.2: reuse only if asked, and never with a thin lens, whose new paths need
        // new camera rays. Decided here once for the kernels.
        let reuse =
            settings.mode == Mode::Pr && settings.reuse_primary && camera.aperture_radius <= 0.0;
        let regenerates = settings.mode.regenerates();
        let max_lanes = (info.max_workgroup_count_x as u64 * WORKGROUP_SIZE as u64).min(1 << 22);
        let lane_cap = match (info.is_cpu, regenerates && !reuse) {
            _ if is_wavefront => {
                let lanes = if info.is_cpu {
                    CPU_LANES_WAVEFRONT
                } else {
                    GPU_LANES_WAVEFRONT
                };
                lanes.min(wavefront::max_lanes(ctx))
            }
            (true, true) => CPU_LANES_PR,
            (true, false) => CPU_LANES_NO,
            (false, true) if is_bdpt => GPU_LANES_BDPT_PR,
            (false, true) => GPU_LANES_PR,
            (false, false) => GPU_LANES_NO,
        };
        let lane_cap = match settings.lanes {
            Some(lanes) if !is_wavefront => lanes.max(1),
            _ => lane_cap,
        }
        .min(max_lanes);
        // NO and reuse give each lane one job; the pool holds many jobs per lane.
        let mut slot_cap = if regenerates && !reuse {
            let slots = if info.is_cpu { CPU_SLOTS } else { GPU_SLOTS };
            slots.max(lane_cap)
        } else {
            lane_cap
        };
        // BDPT: one light subpath per job, whose vertices must fit.
        if is_bdpt {
            slot_cap = slot_cap.min(bdpt::max_light_paths(info, settings, cut.lm));
        }
        // BDPT PR: lanes enough to take several jobs each from its smaller pool.
        let lane_cap = if is_bdpt && regenerates {
            lane_cap.min((slot_cap / 4).max(WORKGROUP_SIZE as u64))
        } else {
            lane_cap
        };
        // No more lanes or slots than a render of this size can use.
        let lane_cap = lane_cap
            .min(pixels.max(1) * if reuse { 1 } else { 64 })
            .min(slot_cap);
        let slot_cap = slot_cap
            .min(pixels * u32::MAX as u64 / pixels.max(1))
            .max(lane_cap);
        let mut resident_lanes = if settings.mode == Mode::Pr && !reuse {
            settings
                .resident_lanes
                .unwrap_or(default_resident_lanes(info.is_cpu, settings))
        } else {
            ResidentLanes::Off
        };
        // An earlier session of this renderer and kernel measured the resident lanes.
        let mut lane_cap = lane_cap;
        let mut resident_measured = None;
        if resident_lanes == ResidentLanes::FirstBatch {
            match renderer.resident_measure[settings.profile as usize].get() {
                Some(ResidentMeasure {
                    resident: Some(r), ..
                }) => {
                    lane_cap = lane_cap.min(lanes_after_measure(r) as u64);
                    resident_measured = Some(r);
                    resident_lanes = ResidentLanes::Off;
                }
                Some(m) if m.resident.is_none() && lane_cap <= m.batch_lanes as u64 => {
                    resident_lanes = ResidentLanes::Off;
                }
                _ => {}
            }
        }
        let state_size = if is_bdpt {
            std::mem::size_of::<SubpathState>() as u64
        } else if is_wavefront {
            wavefront::STATE_BYTES
        } else {
            std::mem::size_of::<PathState>() as u64
        };
        // PR's paths from the pool may move between lanes in the closing phase: each
        // of its two queues has a batch's slots.
        let compacts = regenerates
            && !reuse
            && !is_bdpt
            && !is_wavefront
            && settings
                .compact_closing
                .unwrap_or(super::settings::compacts_closing_by_default(info.is_cpu));
        let compaction = compacts.then(|| Compaction::new(lane_cap as u32, cut.rho_used));
        let state_bytes = lane_cap * state_size * if compacts { 2 } else { 1 };
        let slot_bytes = slot_cap * std::mem::size_of::<SampleResult>() as u64;
        let film_bytes = pixels * std::mem::size_of::<FilmPixel>() as u64;
        let light_bytes = if is_bdpt {
            bdpt::buffer_bytes(slot_cap, lane_cap, pixels, cut.lm)
        } else if is_wavefront {
            wavefront::buffer_bytes(lane_cap)
        } else {
            0
        };
        check_fits(ctx, "path states", state_bytes)?;
        check_fits(ctx, "sample results", slot_bytes)?;
        let total = state_bytes + slot_bytes + film_bytes + light_bytes;
        if total > info.device_local_bytes {
            return Err(RenderError::TooLarge(format!(
                "a {w}x{h} render needs {:.1} MiB of GPU memory, more than {} has ({:.1} MiB)",
                total as f64 / 1048576.0,
                info.name,
                info.device_local_bytes as f64 / 1048576.0
            )));
        }

        let flags = if reuse {
            frame_flag::REUSE_PRIMARY_HIT
        } else {
            0
        };
        let frame_params = renderer.frame_params(camera, w, h, cut.lm, settings.seed, flags)?;
        let frame = ctx.create_buffer_with("frame", &[frame_params])?;
        let states = ctx.create_buffer("path states", state_bytes)?;
        let results = ctx.create_buffer("sample results", slot_bytes)?;
        let film = ctx.create_buffer("film", film_bytes)?;
        ctx.fill_buffer(&film, 0)?;
        let counters = ctx.create_buffer("counters", std::mem::size_of::<Counters>() as u64)?;
        let counters_readback = ctx.create_readback(
            "counters (readback)",
            std::mem::size_of::<Counters>() as u64,
        )?;
        let profile = if settings.profile {
            let bytes = (PROFILE_MAX_BOUNCES as usize * std::mem::size_of::<BounceCounters>()
                + PROFILE_RESTART_BINS as usize * 4
                + 4 * 4 // + (active, total) lanes of the two phases
                + CYCLE_WORDS * 4) as u64;
            let buf = ctx.create_buffer("profile counters", bytes)?;
            let rb = ctx.create_readback("profile counters (readback)", bytes)?;
            Some((buf, rb))
        } else {
            None
        };
        let cache = &renderer.kernels;
        let (regenerate, close) = if is_wavefront {
            (None, None)
        } else {
            let profile = Profiling::of(settings);
            let eye = |regenerate| renderer.eye_path_kernel(is_bdpt, regenerate, profile);
            let regenerate = match regenerates {
                true => Some(eye(true)?),
                false => None,
            };
            (regenerate, Some(eye(false)?))
        };
        let accumulate = cached(&cache.accumulate_film, || kernels::accumulate_film(ctx))?;
        let stall = if settings.debug_stall {
            Some(cached(&cache.debug_stall, || kernels::debug_stall(ctx))?)
        } else {
            None
        };
        let light = if is_bdpt {
            Some(LightSubpaths::new(
                renderer,
                settings,
                &frame,
                &counters,
                bdpt::LightPlan {
                    slots: slot_cap,
                    lanes: lane_cap,
                    pixels,
                    lm: cut.lm,
                },
            )?)
        } else {
            None
        };
        let mut bindings = renderer.scene_bindings(&frame);
        let state_binding = if is_wavefront {
            b::WAVE_STATES
        } else {
            b::PATH_STATES
        };
        bindings.push((state_binding, &states));
        bindings.push((b::SAMPLE_RESULTS, &results));
        bindings.push((b::COUNTERS, &counters));
        if let Some((p, _)) = &profile {
            bindings.push((b::PROFILE_COUNTERS, p));
        }
        if let Some(l) = &light {
            bindings.push((b::LIGHT_VERTICES, l.vertices()));
        }
        let eye = match close {
            Some(close) => EyePaths::Phases(Tracer::new(
                ctx,
                regenerate,
                close,
                &bindings,
                (Scope::Regeneration, Scope::Closing),
                true,
            )?),
            None => EyePaths::Waves(Wavefront::new(renderer, lane_cap, &bindings)?),
        };
        let group_accumulate = ctx.bind_group(
            accumulate,
            &[(b::SAMPLE_RESULTS, &results), (b::FILM, &film)],
        )?;
        Ok(Self {
            renderer,
            settings: settings.clone(),
            cut,
            eye,
            light,
            dispatcher: Dispatcher {
                ctx,
                accumulate,
                group_accumulate,
                counters,
                counters_readback,
                profile,
                stats: RenderStats {
                    resident_lanes: resident_measured,
                    lane_cap: lane_cap as u32,
                    ..Default::default()
                },
                profile_data: ProfileData {
                    cycles: settings
                        .profile_cycles
                        .any()
                        .then(|| CycleProfile::new(settings.profile_cycles)),
                    ..Default::default()
                },
                stall,
                stall_pending: stall.is_some(),
            },
            _buffers: vec![frame, states, results],
            film,
            lane_cap: lane_cap as u32,
            slot_cap: slot_cap as u32,
            resident_lanes,
            budget,
            max_dispatch_bounces: if info.is_cpu {
                CPU_MAX_DISPATCH_BOUNCES
            } else {
                u32::MAX
            },
            samples: 0,
            film_paths: 0,
            pass: 0,
            reuse,
            lane_mean: reuse && settings.normalization == Normalization::Lane,
            compaction,
            started: Instant::now(),
        })
    }

    /// Passes run so far.
    pub fn passes(&self) -> u32 {
        self.pass
    }

    /// Samples every pixel has so far.
    pub fn samples_per_pixel(&self) -> u32 {
        self.samples
    }

    /// Whether restarts reuse the primary hit (the paper's per-lane variant).
    pub fn reuses_primary_hit(&self) -> bool {
        self.reuse
    }

    /// Mean segments per path so far, or an estimate from ρS before any path ended.
    fn mean_path_length(&self) -> f64 {
        if self.dispatcher.stats.paths_completed >= 1024 {
            return self.dispatcher.stats.mean_path_length().max(1.0);
        }
        (1.0 / (1.0 - self.cut.rho_used)).clamp(1.0, self.cut.lm as f64)
    }

    /// Lanes that run a batch's paths: the lane cap, or with every batch on resident
    /// lanes only, the lanes the GPU ran at once in the first batch, once measured.
    fn running_lanes(&self) -> u64 {
        match self.dispatcher.stats.resident_lanes {
            Some(r) if self.resident_lanes == ResidentLanes::EveryBatch => {
                (r as u64).min(self.lane_cap as u64)
            }
            _ => self.lane_cap as u64,
        }
    }

    /// How the next pass is cut, adding at most `max_samples` samples per pixel.
    fn plan(&self, max_samples: u32) -> PassPlan {
        let pixels = self.settings.width as u64 * self.settings.height as u64;
        let lanes = self.running_lanes();
        let max_samples = max_samples.max(1) as u64;
        let (block, samples) = if !self.settings.mode.regenerates() || self.reuse {
            // One job per lane: as many samples per pixel as fill the lanes.
            let samples = (lanes / pixels).clamp(1, max_samples);
            (pixels.min(lanes / samples), samples)
        } else {
            // §3.1: enough jobs that the regeneration phase lasts about Tr bounces.
            let block = pixels.min(self.slot_cap as u64);
            let wanted = if self.resident_lanes == ResidentLanes::FirstBatch {
                // A short first batch that measures the resident lanes: a job for every
                // lane, so that the late ones would find the pool full.
                lanes.div_ceil(block)
            } else {
                let per_lane = self.settings.tr as f64 / self.mean_path_length();
                (per_lane * lanes as f64 / block as f64).round() as u64
            };
            let samples = wanted.clamp(1, (self.slot_cap as u64 / block).max(1));
            (block, samples.min(max_samples))
        };
        // Under reuse every completed path counts as a sample of its pixel (the
        // paper's normalization): a last pass runs only as many bounces as the paths it
        // still needs take, about la each.
        let reuse_bounces = if self.lane_mean {
            self.settings.tr
        } else {
            // Before any path has ended, la is unknown: assume the shortest (one
            // segment) so the first pass never overshoots; later passes use the
            // measured la.
            let la = if self.dispatcher.stats.paths_completed > 0 {
                self.mean_path_length()
            } else {
                1.0
            };
            // The closing phase completes each lane's path in flight: one more.
            let needed = ((max_samples as f64 - 0.5).max(0.5) * la).ceil();
            (needed as u64).clamp(1, self.settings.tr as u64) as u32
        };
        PassPlan {
            block: block.max(1) as u32,
            samples: samples as u32,
            reuse_bounces,
        }
    }

    /// Renders one more pass: the same number of samples (at least one, at most
    /// `max_samples`) for every pixel.
    pub fn run_pass(&mut self, max_samples: u32) -> Result<(), RenderError> {
        self.run_pass_cancellable(max_samples, &|| false)
            .map(|_| ())
    }

    /// Runs passes until every pixel has `spp` samples.
    pub fn run_until(&mut self, spp: u32) -> Result<(), RenderError> {
        while self.samples < spp {
            self.run_pass(spp - self.samples)?;
        }
        Ok(())
    }

    /// Like [`Self::run_pass`], but checks `cancel` before every dispatch and, once it
    /// returns true, stops there and drops the unfinished batch.
    pub fn run_pass_cancellable(
        &mut self,
        max_samples: u32,
        cancel: &dyn Fn() -> bool,
    ) -> Result<PassOutcome, RenderError> {
        let plan = self.plan(max_samples);
        let pixels = self.settings.width * self.settings.height;
        let sample_base = self
            .settings
            .first_sample
            .checked_add(self.samples)
            .and_then(|b| b.checked_add(plan.samples))
            .map(|end| end - plan.samples)
            .ok_or_else(|| {
                RenderError::Settings("sample indices past 2^32: too many samples".into())
            })?;
        let mut offset = 0u32;
        while offset < pixels {
            let block = (pixels - offset).min(plan.block);
            let batch = DispatchParams {
                pixel_offset: offset,
                pixel_count: block,
                sample_base,
                sample_count: plan.samples,
                ..Default::default()
            };
            let paths_before = self.dispatcher.stats.paths_completed;
            if self.run_batch(batch, plan.reuse_bounces, cancel)? == PassOutcome::Cancelled {
                return Ok(PassOutcome::Cancelled);
            }
            self.film_paths += self.dispatcher.stats.paths_completed - paths_before;
            offset += block;
        }
        self.samples = if self.reuse && !self.lane_mean {
            // Mean completed paths per pixel: each is a sample under this normalization.
            (self.film_paths as f64 / pixels as f64).round() as u32
        } else {
            self.samples + plan.samples
        };
        self.pass += 1;
        self.dispatcher.stats.passes = self.pass;
        self.dispatcher.stats.samples_per_pixel = self.samples;
        self.dispatcher.stats.wall = self.started.elapsed();
        Ok(PassOutcome::Completed)
    }

    /// One batch: for BDPT its light subpaths first, then its eye paths, and the
    /// accumulation into the film.
    fn run_batch(
        &mut self,
        mut batch: DispatchParams,
        reuse_bounces: u32,
        cancel: &dyn Fn() -> bool,
    ) -> Result<PassOutcome, RenderError> {
        let jobs = batch.pixel_count as u64 * batch.sample_count as u64;
        let lanes = jobs.min(self.lane_cap as u64) as u32;
        batch.lane_count = lanes;
        // The dispatch budget over the lanes that run: where only resident lanes start
        // paths, as many as the first batch measured.
        let running = self.running_lanes().min(lanes as u64);
        let per = (self.budget / running).clamp(1, self.max_dispatch_bounces as u64) as u32;
        if let Some(light) = &mut self.light {
            let plan = PhasePlan {
                bounces_per_dispatch: per,
                closing_bounces: light.max_segments(),
                reuse_bounces: None,
                lane_mean: false,
                resident_lanes: false,
                compaction: None,
            };
            // Light subpaths splat their t = 1 strategy into the film as they go, so
            // their phase is never cut short: a cancel lands before it or in the eye
            // paths, whose unfinished batch is dropped whole.
            if cancel() {
                return Ok(PassOutcome::Cancelled);
            }
            self.dispatcher
                .run_phases(light.tracer(), batch, &plan, &|| false)?;
            light.add_traced(jobs);
        }
        let plan = PhasePlan {
            bounces_per_dispatch: per,
            closing_bounces: self.cut.lm,
            reuse_bounces: self.reuse.then_some(reuse_bounces),
            lane_mean: self.lane_mean,
            resident_lanes: self.resident_lanes != ResidentLanes::Off,
            compaction: self.compaction,
        };
        let outcome = match &self.eye {
            EyePaths::Phases(eye) => self.dispatcher.run_phases(eye, batch, &plan, cancel)?,
            EyePaths::Waves(waves) => self.dispatcher.run_waves(waves, batch, cancel)?,
        };
        if self.resident_lanes == ResidentLanes::FirstBatch && outcome == PassOutcome::Completed {
            // Later batches, and later sessions of the renderer, have as many lanes as
            // the GPU ran at once. Where no lane was late, the GPU holds the batch's
            // lanes: they stay, unless the batch had fewer than later ones will, which
            // measure again.
            let resident = self.dispatcher.stats.resident_lanes;
            if resident.is_some() || lanes >= self.lane_cap {
                let measure = ResidentMeasure {
                    batch_lanes: lanes,
                    resident,
                };
                self.renderer.resident_measure[self.settings.profile as usize].set(Some(measure));
                if let Some(r) = resident {
                    self.lane_cap = self.lane_cap.min(lanes_after_measure(r));
                }
                self.resident_lanes = ResidentLanes::Off;
            }
        }
        self.dispatcher.stats.lane_cap = self.lane_cap;
        Ok(outcome)
    }

    /// The image so far: per pixel, the radiance sum of its samples over their number
    /// (for BDPT, plus the light-tracing splats).
    pub fn image(&self) -> Result<Image, RenderError> {
        let (sums, counts) = self.sums()?;
        let mut img = Image::new(self.settings.width, self.settings.height);
        for ((p, s), &n) in img.pixels.iter_mut().zip(&sums).zip(&counts) {
            if n > 0.0 {
                *p = s.map(|s| (s / n) as f32);
            }
        }
        Ok(img)
    }

    /// Per pixel, the f64 radiance sums and the number of samples (paths, under reuse).
    /// BDPT's light-tracing splats are included, as their per-sample mean times the
    /// sample count, so sums of several renders still merge by adding.
    pub fn sums(&self) -> Result<(Vec<[f64; 3]>, Vec<f64>), RenderError> {
        let film: Vec<FilmPixel> = self.renderer.ctx.download(&self.film)?;
        let (mut sums, counts): (Vec<[f64; 3]>, Vec<f64>) =
            film.iter().map(|f| (f.radiance_sum, f.paths)).unzip();
        if let Some(light) = &self.light {
            let splats = light.splat_means(self.renderer.ctx)?;
            for ((s, splat), &n) in sums.iter_mut().zip(&splats).zip(&counts) {
                for c in 0..3 {
                    s[c] += splat[c] * n;
                }
            }
        }
        Ok((sums, counts))
    }

    /// BDPT: the light subpaths that light tracing's splats are normalized by (every one
    /// whose splats are in the image, and no other); None for path tracing.
    pub fn light_subpaths_traced(&self) -> Option<u64> {
        self.light.as_ref().map(|l| l.traced())
    }

    /// BDPT's recorded paths (debug, `BdptDebug::record_paths`); empty otherwise.
    pub fn bdpt_path_records(&self) -> Result<Vec<super::bdpt::PathRecord>, RenderError> {
        match &self.light {
            Some(l) => l.path_records(self.renderer.ctx),
            None => Ok(Vec::new()),
        }
    }

    /// The sample indices this session has rendered: `first_sample ..` its end.
    pub fn sample_range(&self) -> (u32, u32) {
        let a = self.settings.first_sample;
        (a, a + self.samples)
    }

    pub fn stats(&self) -> &RenderStats {
        &self.dispatcher.stats
    }

    /// The integrator.
    pub fn mode(&self) -> Mode {
        self.settings.mode
    }

    /// Profiling counters (empty unless `settings.profile`), trimmed to the bounces used.
    pub fn profile(&self) -> ProfileData {
        let mut p = self.dispatcher.profile_data.clone();
        while p.bounces.last().is_some_and(|b| b[1] == 0) {
            p.bounces.pop();
        }
        p
    }
}

impl Dispatcher<'_, '_> {
    /// One batch through `tracer`: the regeneration phase (§3.1; Tr bounces under
    /// primary-hit reuse, else until the pool is empty), then the closing phase (§3.3,
    /// `closing_bounces` end every path still alive; for NO, the only phase). Each
    /// dispatch is its own submission so that a cancel lands within one dispatch.
    fn run_phases(
        &mut self,
        tracer: &Tracer,
        batch: DispatchParams,
        plan: &PhasePlan,
        cancel: &dyn Fn() -> bool,
    ) -> Result<PassOutcome, RenderError> {
        let jobs = batch.pixel_count as u64 * batch.sample_count as u64;
        let per = plan.bounces_per_dispatch;
        let mut bounce = 0u32;
        let mut first = true;
        if let Some(regenerate) = tracer.regenerate {
            let mut done = 0u32;
            loop {
                if cancel() {
                    return Ok(PassOutcome::Cancelled);
                }
                let n = match plan.reuse_bounces {
                    Some(total) => (total - done).min(per),
                    None => per,
                };
                let flags = match (first, plan.resident_lanes) {
                    (true, true) => dispatch_flag::START_PATHS | dispatch_flag::RESIDENT_LANES,
                    (true, false) => dispatch_flag::START_PATHS,
                    _ => 0,
                };
                let push = DispatchParams {
                    bounce_base: bounce,
                    bounce_count: n,
                    flags,
                    ..batch
                };
                let pool = self.submit_trace(
                    tracer,
                    regenerate,
                    tracer.regeneration_scope,
                    &[push],
                    None,
                    first,
                    false,
                )?;
                // Where some lanes were late, the others are what the GPU holds at once
                // (where none was, it holds at least the batch's lanes: no measure).
                if first && plan.resident_lanes && pool.resident_lanes < batch.lane_count {
                    let measured = pool.resident_lanes.max(1);
                    let r = self
                        .stats
                        .resident_lanes
                        .map_or(measured, |r| r.max(measured));
                    self.stats.resident_lanes = Some(r);
                }
                first = false;
                bounce += n;
                done += n;
                let finished = match plan.reuse_bounces {
                    Some(total) => done >= total,
                    None => pool.next_job as u64 >= jobs,
                };
                if finished {
                    break;
                }
            }
        }
        let closing = plan.closing_bounces.max(1);
        if let Some(compaction) = plan.compaction.filter(|_| !first) {
            if cancel() {
                return Ok(PassOutcome::Cancelled);
            }
            // One submission: the host needs nothing back between the dispatches.
            let steps = compaction.schedule(closing, per);
            let mut pushes = Vec::with_capacity(steps.len());
            for (k, &n) in steps.iter().enumerate() {
                let mut flags = 0;
                if k > 0 {
                    flags |= dispatch_flag::COMPACT_IN;
                }
                if k + 1 < steps.len() {
                    flags |= dispatch_flag::COMPACT_OUT;
                } else {
                    flags |= dispatch_flag::FINISH_BATCH;
                }
                // Dispatch k reads queue k % 2 (the batch's own lanes first) and
                // writes the other.
                if k % 2 == 1 {
                    flags |= dispatch_flag::COMPACT_ODD;
                }
                pushes.push(DispatchParams {
                    bounce_base: bounce,
                    bounce_count: n,
                    flags,
                    ..batch
                });
                bounce += n;
            }
            self.submit_trace(
                tracer,
                tracer.close,
                tracer.closing_scope,
                &pushes,
                Some(compaction.slots),
                false,
                tracer.accumulates,
            )?;
            return Ok(PassOutcome::Completed);
        }
        let mut done = 0u32;
        while done < closing {
            if cancel() {
                return Ok(PassOutcome::Cancelled);
            }
            let n = (closing - done).min(per);
            let last = done + n >= closing;
            let mut flags = if first { dispatch_flag::START_PATHS } else { 0 };
            if last {
                flags |= dispatch_flag::FINISH_BATCH;
                if plan.lane_mean {
                    flags |= dispatch_flag::LANE_MEAN;
                }
            }
            let push = DispatchParams {
                bounce_base: bounce,
                bounce_count: n,
                flags,
                ..batch
            };
            self.submit_trace(
                tracer,
                tracer.close,
                tracer.closing_scope,
                &[push],
                None,
                first,
                last && tracer.accumulates,
            )?;
            first = false;
            bounce += n;
            done += n;
        }
        Ok(PassOutcome::Completed)
    }

    /// Submits trace dispatches of `kernel`, one per push (and, after the batch's last,
    /// the accumulation), reads back the counters; returns the job pool's words. With
    /// `closing_slots`, the closing queues' path-state slots: the dispatches compact
    /// (dispatch_flag::COMPACT_*), each reading the queue the one before wrote.
    #[allow(clippy::too_many_arguments)]
    fn submit_trace(
        &mut self,
        tracer: &Tracer,
        kernel: &Kernel,
        scope: Scope,
        pushes: &[DispatchParams],
        closing_slots: Option<u32>,
        start: bool,
        accumulate: bool,
    ) -> Result<PoolWords, RenderError> {
        let Some(&first_push) = pushes.first() else {
            return Err(RenderError::Settings("a submission of no dispatch".into()));
        };
        let (counters, counters_rb) = (&self.counters, &self.counters_readback);
        let (pool, pool_rb) = (&tracer.pool, &tracer.pool_readback);
        let profile = &self.profile;
        let group_trace = &tracer.group;
        let (acc_kernel, group_acc) = (self.accumulate, &self.group_accumulate);
        let stall_group;
        let stall = match self.stall {
            Some(k) if accumulate && std::mem::take(&mut self.stall_pending) => {
                let ctx = self.ctx;
                stall_group = ctx.bind_group(k, &[(b::DEBUG_CONTROL, ctx.debug_control())])?;
                Some((k, &stall_group))
            }
            _ => None,
        };
        let timings = self.ctx.submit(|rec| {
            rec.fill(counters, 0);
            if start {
                // Lane i starts with job i and restarts take jobs from lane_count on;
                // or, with RESIDENT_LANES, every first job comes from the pool.
                let resident = first_push.flags & dispatch_flag::RESIDENT_LANES != 0;
                rec.fill(pool, if resident { 0 } else { first_push.lane_count });
            }
            let queue_at =
                |q: u32| (pool_word::CLOSING_QUEUES + q * pool_word::QUEUE_WORDS) as u64 * 4;
            if let Some(slots) = closing_slots {
                rec.fill_range(pool, pool_word::CLOSING_SLOTS as u64 * 4, 4, slots);
                for q in 0..2 {
                    // Workgroups y and z of each queue's indirect dispatch.
                    rec.fill_range(pool, queue_at(q) + 8, 8, 1);
                }
            }
            if let Some((p, _)) = profile {
                rec.fill(p, 0);
            }
            if let Some((k, g)) = stall {
                rec.dispatch(k, g, &[], 65535);
            }
            for push in pushes {
                if push.flags & dispatch_flag::COMPACT_OUT != 0 {
                    // The queue it writes starts empty: its count and workgroups x.
                    let q = if push.flags & dispatch_flag::COMPACT_ODD != 0 {
                        0
                    } else {
                        1
                    };
                    rec.fill_range(pool, queue_at(q), 8, 0);
                }
                rec.timed(scope.name(), |rec| {
                    let push_bytes = bytemuck::bytes_of(push);
                    if push.flags & dispatch_flag::COMPACT_IN != 0 {
                        let q = if push.flags & dispatch_flag::COMPACT_ODD != 0 {
                            1
                        } else {
                            0
                        };
                        rec.dispatch_indirect(
                            kernel,
                            group_trace,
                            push_bytes,
                            pool,
                            queue_at(q) + 4,
                        )
                    } else {
                        rec.dispatch(
                            kernel,
                            group_trace,
                            push_bytes,
                            groups(push.lane_count as u64),
                        )
                    }
                });
            }
            if accumulate {
                record_accumulate(rec, acc_kernel, group_acc, &first_push);
            }
            rec.read_back(counters, counters_rb);
            rec.read_back(pool, pool_rb);
            if let Some((p, rb)) = profile {
                rec.read_back(p, rb);
            }
            Ok(())
        })?;
        // Scopes come back in recording order: the trace dispatches, then the
        // accumulation if recorded.
        let mut kinds = vec![scope; pushes.len()];
        kinds.push(Scope::Accumulate);
        self.add_timings(&kinds, &timings);
        self.take_counters();
        let words = tracer.pool_readback.read::<u32>();
        Ok(PoolWords {
            next_job: words[pool_word::NEXT_JOB as usize],
            resident_lanes: words[pool_word::RESIDENT_LANES as usize],
        })
    }

    /// Adds the GPU times of a submission's scopes, `kinds` in recording order.
    fn add_timings(&mut self, kinds: &[Scope], timings: &crate::gpu::Timings) {
        for (&kind, (_, ms)) in kinds.iter().zip(&timings.scopes) {
            self.stats.add_ms(kind, *ms);
            if kind != Scope::Accumulate {
                self.stats.dispatches += 1;
                self.stats.max_dispatch_ms = self.stats.max_dispatch_ms.max(*ms);
            }
        }
    }

    /// Adds the counters (and profiling counters) a submission read back.
    fn take_counters(&mut self) {
        let c: Counters = self.counters_readback.read::<Counters>()[0];
        self.stats.camera_rays += c.camera_rays as u64;
        self.stats.extension_rays += c.extension_rays as u64;
        self.stats.shadow_rays += c.shadow_rays as u64;
        self.stats.paths_completed += c.paths_completed as u64;
        self.stats.path_segments += c.path_segments as u64;
        self.stats.restarts += c.restarts as u64;
        self.stats.nonfinite_paths += c.nonfinite_paths as u64;
        self.stats.light_paths += c.light_paths as u64;
        if let Some((_, rb)) = &self.profile {
            // Only the eye kernels are profiled: the light kernels leave the counters 0.
            let words: Vec<u32> = rb.read();
            let nb = PROFILE_MAX_BOUNCES as usize;
            let pd = &mut self.profile_data;
            if pd.bounces.is_empty() {
                pd.bounces = vec![[0; 3]; nb];
                pd.restarts_histogram = vec![0; PROFILE_RESTART_BINS as usize];
            }
            for i in 0..nb {
                for k in 0..3 {
                    pd.bounces[i][k] += words[i * 3 + k] as u64;
                }
            }
            for i in 0..PROFILE_RESTART_BINS as usize {
                pd.restarts_histogram[i] += words[nb * 3 + i] as u64;
            }
            let phases = nb * 3 + PROFILE_RESTART_BINS as usize;
            for (k, lanes) in pd.phase_lanes.iter_mut().flatten().enumerate() {
                *lanes += words[phases + k] as u64;
            }
            if let Some(profile) = &mut pd.cycles {
                let cycles = &words[phases + 4..][..CYCLE_WORDS];
                for (k, sum) in profile.phases.iter_mut().flatten().enumerate() {
                    *sum += cycles[2 * k] as u64 | (cycles[2 * k + 1] as u64) << 32;
                }
            }
        }
    }

    /// One batch through the wavefront: its start and waves, a submission of
    /// `Wavefront::waves_per_submit` at a time until no path is left, then the
    /// accumulation into the film. A cancel lands between submissions.
    fn run_waves(
        &mut self,
        waves: &Wavefront,
        batch: DispatchParams,
        cancel: &dyn Fn() -> bool,
    ) -> Result<PassOutcome, RenderError> {
        let per = Wavefront::waves_per_submit();
        let mut first = 0u32;
        loop {
            if cancel() {
                return Ok(PassOutcome::Cancelled);
            }
            let counters = (&self.counters, &self.counters_readback);
            let mut kinds = Vec::new();
            let timings = self.ctx.submit(|rec| {
                rec.fill(counters.0, 0);
                kinds = waves.record_waves(rec, &batch, first == 0, first, per);
                rec.read_back(counters.0, counters.1);
                Ok(())
            })?;
            self.add_timings(&kinds, &timings);
            self.take_counters();
            first += per;
            if waves.finish_if_done(&mut self.stats) {
                break;
            }
        }
        let (counters, counters_rb) = (&self.counters, &self.counters_readback);
        let (acc_kernel, group_acc) = (self.accumulate, &self.group_accumulate);
        let timings = self.ctx.submit(|rec| {
            rec.fill(counters, 0);
            record_accumulate(rec, acc_kernel, group_acc, &batch);
            rec.read_back(counters, counters_rb);
            Ok(())
        })?;
        self.add_timings(&[Scope::Accumulate], &timings);
        Ok(PassOutcome::Completed)
    }
}

/// Records the accumulation of a batch's sample results into the film, timed.
fn record_accumulate(
    rec: &mut crate::gpu::Recorder,
    kernel: &Kernel,
    group: &BindGroup,
    batch: &DispatchParams,
) {
    rec.timed(Scope::Accumulate.name(), |rec| {
        rec.dispatch(
            kernel,
            group,
            bytemuck::bytes_of(batch),
            groups(batch.pixel_count as u64),
        )
    });
}

#[cfg(test)]
mod tests {
    use super::{Compaction, COMPACTIONS};

    #[test]
    fn compaction_runs_every_half_life_then_the_rest_in_one() {
        // ρ 0.5: half the paths end each bounce.
        assert_eq!(Compaction::new(64, 0.5).every, 1);
        assert_eq!(Compaction::new(64, 0.8).every, 3);
        // A dark scene's paths end within a bounce; a bright one's half-life is long.
        assert_eq!(Compaction::new(64, 1e-3).every, 1);
        assert_eq!(Compaction::new(64, 0.999).every, 693);
        let c = Compaction::new(64, 0.8);
        let steps = c.schedule(31, 1000);
        assert_eq!(steps.len(), COMPACTIONS + 1);
        assert!(steps[..COMPACTIONS].iter().all(|&n| n == 3));
        assert_eq!(steps[COMPACTIONS], 7);
        // Fewer bounces than compactions allow: the last dispatch is short.
        assert_eq!(c.schedule(7, 1000), vec![3, 3, 1]);
        assert_eq!(c.schedule(2, 1000), vec![2]);
        // No dispatch over the per-dispatch limit.
        let steps = c.schedule(100, 10);
        assert!(steps.iter().all(|&n| n <= 10));
        assert_eq!(steps.iter().sum::<u32>(), 100);
    }
}
