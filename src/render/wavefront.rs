//! Path tracing as a wavefront (Laine, Karras and Aila 2013, "Megakernels Considered
//! Harmful"), the third strategy beside NO and PR: the path tracer of
//! glsl/path_tracing.glsl run as one kernel per stage (glsl/wavefront.comp), with queues
//! of path slots compacted by subgroup ballots, sized for each dispatch by the GPU
//! (indirect dispatch), and path regeneration (§3.1) as the refill of ended slots from
//! the job pool. The paper's claim is that the megakernel with regeneration needs no
//! such machinery; `table1 --wavefront` and `study` measure it.
//!
//! A batch is the megakernels' (a pool of jobs, one sample-result slot each): generate
//! starts lane i on job i, then waves of extend, shade, shadow and refill run until no
//! path is left, WAVES_PER_SUBMIT waves per submission.

use super::layout::{DispatchParams, ShadowRay, TriangleHit};
use super::renderer::{cached, groups, Renderer};
use super::shared::{binding as b, wave};
use super::stats::{RenderStats, Scope, WAVE_STAGES};
use super::RenderError;
use crate::gpu::{BindGroup, Buffer, Context, Kernel, Readback, Recorder};

/// Waves recorded into one submission between two looks at the queues: each is six
/// timed dispatches, so 16 waves stay within the timestamp pool (128 scopes).
const WAVES_PER_SUBMIT: u32 = 16;

/// The most lanes of a refilling extend or shadow dispatch (glsl/persistent_lanes.glsl):
/// on a GPU about as many as it keeps resident (an H100: 132 SMs x 1 024); on a CPU
/// device few enough that each traces several entries, within llvmpipe's loop limit
/// (`renderer::cpu_persistent_lanes`).
pub(super) const GPU_REFILL_LANES: u32 = 1 << 17;
const CPU_REFILL_LANES: u32 = 1 << 11;

/// Bytes of one slot's path state (structure of arrays, `wave::STATE_GROUPS`).
pub(super) const STATE_BYTES: u64 = wave::STATE_GROUPS as u64 * 16;

/// Bytes of the wavefront's own buffers for `lanes` path slots (its path states apart).
pub(super) fn buffer_bytes(lanes: u64) -> u64 {
    let queue_words = wave::HEADER_WORDS as u64 + 3 * lanes;
    queue_words * 4
        + lanes * std::mem::size_of::<TriangleHit>() as u64
        + lanes * std::mem::size_of::<ShadowRay>() as u64
}

/// The most path slots a wavefront may have: one invocation per queue entry, in at
/// most 65535 workgroups.
pub(super) fn max_lanes(ctx: &Context) -> u64 {
    ctx.info().max_workgroup_count_x.min(65535) as u64 * super::shared::WORKGROUP_SIZE as u64
}

/// The stage kernels, their descriptor set, the queues and the job pool.
pub(super) struct Wavefront<'r> {
    stages: Vec<&'r Kernel>,
    group: BindGroup,
    queues: Buffer,
    header: Readback,
    pool: Buffer,
    /// `DispatchParams::rays_per_lane` of the refilling stages (0 on GPUs).
    rays_per_lane: u32,
    _hits: Buffer,
    _shadow_rays: Buffer,
}

/// The stage kernels, `wave::GENERATE` .. `wave::ROTATE`, whose extend and shadow
/// stages trace with at most `refill_lanes` refilling lanes a dispatch (built once per
/// renderer: its first wavefront's count holds).
pub(super) fn stage_kernels<'r>(
    renderer: &'r Renderer,
    refill_lanes: u32,
) -> Result<Vec<&'r Kernel>, RenderError> {
    let (ctx, spec) = (renderer.ctx, renderer.specialization());
    let mut stages = Vec::new();
    for (stage, cell) in renderer.kernels.wavefront.iter().enumerate() {
        stages.push(cached(cell, || {
            super::kernels::wavefront_stage(ctx, stage as u32, spec, refill_lanes)
        })?);
    }
    Ok(stages)
}

impl<'r> Wavefront<'r> {
    /// `bindings`: the scene's, the path states, sample results and counters.
    pub(super) fn new(
        renderer: &'r Renderer,
        lanes: u64,
        bindings: &[(u32, &Buffer)],
    ) -> Result<Self, RenderError> {
        let ctx = renderer.ctx;
        // A CPU device's lanes each take their share of a queue at most: their capacity
        // holds the longest queue (`lanes` entries).
        let (refill_lanes, rays_per_lane) = if ctx.info().is_cpu {
            let (refill_lanes, per_lane) = super::renderer::cpu_persistent_lanes(
                lanes,
                CPU_REFILL_LANES as u64,
                max_lanes(ctx),
            );
            (refill_lanes as u32, per_lane)
        } else {
            (GPU_REFILL_LANES, 0)
        };
        let stages = stage_kernels(renderer, refill_lanes)?;
        let queue_words = wave::HEADER_WORDS as u64 + 3 * lanes;
        let queues = ctx.create_buffer("wavefront queues", queue_words * 4)?;
        let header =
            ctx.create_readback("wavefront queues (readback)", wave::HEADER_WORDS as u64 * 4)?;
        let pool = ctx.create_buffer("job pool", super::path_tracer::SAMPLE_POOL_BYTES)?;
        let hits = ctx.create_buffer(
            "wavefront hits",
            lanes * std::mem::size_of::<TriangleHit>() as u64,
        )?;
        let shadow_rays = ctx.create_buffer(
            "wavefront shadow rays",
            lanes * std::mem::size_of::<ShadowRay>() as u64,
        )?;
        let mut all = bindings.to_vec();
        all.extend([
            (b::SAMPLE_POOL, &pool),
            (b::WAVE_QUEUES, &queues),
            (b::WAVE_HITS, &hits),
            (b::WAVE_SHADOW_RAYS, &shadow_rays),
        ]);
        // Every stage has the same bindings: one descriptor set serves them all.
        let group = ctx.bind_group(stages[0], &all)?;
        Ok(Self {
            stages,
            group,
            queues,
            header,
            pool,
            rays_per_lane,
            _hits: hits,
            _shadow_rays: shadow_rays,
        })
    }

    fn dispatch(&self, rec: &mut Recorder, stage: u32, push: &DispatchParams, scope: Scope) {
        let kernel = self.stages[stage as usize];
        let lanes = push.lane_count as u64;
        let push = bytemuck::bytes_of(push);
        rec.timed(scope.name(), |rec| match stage {
            wave::EXTEND => {
                let at = wave::EXTEND_TRACE_ARGS as u64 * 4;
                rec.dispatch_indirect(kernel, &self.group, push, &self.queues, at)
            }
            wave::SHADE => {
                let at = wave::EXTEND_ARGS as u64 * 4;
                rec.dispatch_indirect(kernel, &self.group, push, &self.queues, at)
            }
            wave::SHADOW => {
                let at = wave::SHADOW_ARGS as u64 * 4;
                rec.dispatch_indirect(kernel, &self.group, push, &self.queues, at)
            }
            wave::REFILL => {
                let at = wave::REFILL_ARGS as u64 * 4;
                rec.dispatch_indirect(kernel, &self.group, push, &self.queues, at)
            }
            wave::GENERATE => rec.dispatch(kernel, &self.group, push, groups(lanes)),
            _ => rec.dispatch(kernel, &self.group, push, 1),
        });
    }

    /// Records the batch's start (when `start`) and `waves` waves from wave `first`.
    pub(super) fn record_waves(
        &self,
        rec: &mut Recorder,
        batch: &DispatchParams,
        start: bool,
        first: u32,
        waves: u32,
    ) -> Vec<Scope> {
        let mut scopes = Vec::new();
        if start {
            rec.fill_range(&self.queues, 0, wave::HEADER_WORDS as u64 * 4, 0);
            // Lane i starts job i; refills take jobs from lane_count on.
            rec.fill(&self.pool, batch.lane_count);
            // Generate runs as wave -1: it fills the queue wave 0 reads.
            let push = DispatchParams {
                bounce_base: u32::MAX,
                ..*batch
            };
            self.dispatch(rec, wave::GENERATE, &push, Scope::WaveGenerate);
            self.dispatch(rec, wave::ROTATE, &push, Scope::WaveQueues);
            scopes.extend([Scope::WaveGenerate, Scope::WaveQueues]);
        }
        for w in first..first + waves {
            let push = DispatchParams {
                bounce_base: w,
                rays_per_lane: self.rays_per_lane,
                ..*batch
            };
            let order = [
                (wave::EXTEND, Scope::WaveExtend),
                (wave::SHADE, Scope::WaveShade),
                (wave::ARGS, Scope::WaveQueues),
                (wave::SHADOW, Scope::WaveShadow),
                (wave::REFILL, Scope::WaveRefill),
                (wave::ROTATE, Scope::WaveQueues),
            ];
            for (stage, scope) in order {
                self.dispatch(rec, stage, &push, scope);
                scopes.push(scope);
            }
        }
        rec.read_back(&self.queues, &self.header);
        scopes
    }

    /// Whether the batch is over (no path left to extend), after a submission of
    /// [`Self::record_waves`]; then adds its lane counts and waves to `stats`.
    pub(super) fn finish_if_done(&self, stats: &mut RenderStats) -> bool {
        let words: Vec<u32> = self.header.read();
        if words[wave::EXTEND_COUNT as usize] != 0 {
            return false;
        }
        for (k, lanes) in stats.stage_lanes.iter_mut().enumerate().take(WAVE_STAGES) {
            let at = (wave::LANES as usize) + 2 * k;
            lanes[0] += words[at] as u64;
            lanes[1] += words[at + 1] as u64;
        }
        stats.waves += words[wave::WAVES_RUN as usize] as u64;
        true
    }

    /// Waves per submission.
    pub(super) fn waves_per_submit() -> u32 {
        WAVES_PER_SUBMIT
    }
}
