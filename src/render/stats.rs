//! What a render counted: rays by kind, paths, GPU time per kind of dispatch, and the
//! profiling counters of Figures 1 and 2.

use std::time::Duration;

/// The kinds of timed dispatch of the integrators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// The regeneration phase (§3.1).
    Regeneration,
    /// The closing phase (§3.3), and NO.
    Closing,
    /// Sample results added to the film.
    Accumulate,
    /// BDPT light subpaths, with regeneration (PR).
    LightRegeneration,
    /// BDPT light subpaths, without regeneration (their closing phase, and BDPT NO).
    LightClosing,
    /// The wavefront's stages (glsl/wavefront.comp): camera paths started for a batch,
    WaveGenerate,
    /// closest-hit rays of the queued paths,
    WaveExtend,
    /// shading, NEE and BSDF sampling,
    WaveShade,
    /// shadow rays,
    WaveShadow,
    /// ended paths written and their slots refilled from the pool (§3.1),
    WaveRefill,
    /// and the one-lane queue bookkeeping between them.
    WaveQueues,
}

impl Scope {
    pub const ALL: [Scope; 11] = [
        Scope::Regeneration,
        Scope::Closing,
        Scope::Accumulate,
        Scope::LightRegeneration,
        Scope::LightClosing,
        Scope::WaveGenerate,
        Scope::WaveExtend,
        Scope::WaveShade,
        Scope::WaveShadow,
        Scope::WaveRefill,
        Scope::WaveQueues,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Scope::Regeneration => "regeneration",
            Scope::Closing => "closing",
            Scope::Accumulate => "accumulate",
            Scope::LightRegeneration => "light regeneration",
            Scope::LightClosing => "light closing",
            Scope::WaveGenerate => "wave generate",
            Scope::WaveExtend => "wave extend",
            Scope::WaveShade => "wave shade",
            Scope::WaveShadow => "wave shadow",
            Scope::WaveRefill => "wave refill",
            Scope::WaveQueues => "wave queues",
        }
    }

    /// Whether the scope traces rays (counted in Mrays/s).
    pub fn traces(self) -> bool {
        self != Scope::Accumulate
    }
}

/// Totals over a render.
#[derive(Clone, Debug, Default)]
pub struct RenderStats {
    pub passes: u32,
    /// Samples per pixel rendered (every pixel has the same number after each pass).
    pub samples_per_pixel: u32,
    pub camera_rays: u64,
    pub extension_rays: u64,
    pub shadow_rays: u64,
    pub paths_completed: u64,
    pub path_segments: u64,
    pub restarts: u64,
    pub nonfinite_paths: u64,
    /// BDPT light subpaths traced.
    pub light_paths: u64,
    /// GPU milliseconds per kind of dispatch, indexed by [`Scope`].
    pub scope_ms: [f64; Scope::ALL.len()],
    pub dispatches: u64,
    pub max_dispatch_ms: f64,
    pub wall: Duration,
    /// The wavefront: (active, launched) lanes of each stage, indexed by `wave::GENERATE`
    /// .. `wave::REFILL` (shared.rs); zero for the megakernels.
    pub stage_lanes: [[u64; 2]; WAVE_STAGES],
    /// The wavefront: waves run.
    pub waves: u64,
    /// PR on resident lanes (RenderSettings::resident_lanes): the most lanes that started
    /// paths in a batch's first dispatch where some were late, those the GPU ran at once;
    /// later batches are sized by it. Under `FirstBatch`, measured by this session or by
    /// an earlier one of the same renderer.
    pub resident_lanes: Option<u32>,
    /// The megakernels: the most lanes a batch has, as of the last batch (the lane cap,
    /// which `ResidentLanes::FirstBatch` lowers to the resident lanes after the first).
    pub lane_cap: u32,
}

/// Stages of the wavefront that run on many lanes (generate, extend, shade, shadow,
/// refill).
pub const WAVE_STAGES: usize = super::shared::wave::ARGS as usize;

impl RenderStats {
    pub fn rays(&self) -> u64 {
        self.camera_rays + self.extension_rays + self.shadow_rays
    }
    /// GPU milliseconds of one kind of dispatch.
    pub fn ms(&self, scope: Scope) -> f64 {
        self.scope_ms[scope as usize]
    }
    /// (name, GPU milliseconds) of every kind of dispatch that ran.
    pub fn gpu_ms(&self) -> Vec<(&'static str, f64)> {
        Scope::ALL
            .iter()
            .filter(|&&s| self.ms(s) > 0.0)
            .map(|&s| (s.name(), self.ms(s)))
            .collect()
    }
    /// GPU time of the path-tracing dispatches (regeneration + closing, of eye and, for
    /// BDPT, light subpaths).
    pub fn trace_ms(&self) -> f64 {
        Scope::ALL
            .iter()
            .filter(|s| s.traces())
            .map(|&s| self.ms(s))
            .sum()
    }
    /// Rays of every kind per second of path-tracing GPU time, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        let ms = self.trace_ms();
        if ms > 0.0 {
            self.rays() as f64 / (ms * 1e3)
        } else {
            0.0
        }
    }
    /// Mean segments per completed path (la).
    pub fn mean_path_length(&self) -> f64 {
        if self.paths_completed > 0 {
            self.path_segments as f64 / self.paths_completed as f64
        } else {
            0.0
        }
    }
    /// Active over launched lanes of one wavefront stage (`wave::EXTEND` ..); None if it
    /// never ran.
    pub fn stage_utilization(&self, stage: u32) -> Option<f64> {
        let [active, launched] = *self.stage_lanes.get(stage as usize)?;
        (launched > 0).then(|| active as f64 / launched as f64)
    }

    /// (stage name, active over launched lanes) of the wavefront's stages that ran; for
    /// the refilling extend and shadow stages, lanes tracing over lanes per step.
    pub fn stage_utilizations(&self) -> Vec<(&'static str, f64)> {
        use super::shared::wave;
        [
            ("generate", wave::GENERATE),
            ("extend", wave::EXTEND),
            ("shade", wave::SHADE),
            ("shadow", wave::SHADOW),
            ("refill", wave::REFILL),
        ]
        .into_iter()
        .filter_map(|(name, stage)| Some((name, self.stage_utilization(stage)?)))
        .collect()
    }

    /// Active over launched lanes of all the wavefront's stages together.
    pub fn wave_utilization(&self) -> Option<f64> {
        let active: u64 = self.stage_lanes.iter().map(|l| l[0]).sum();
        let launched: u64 = self.stage_lanes.iter().map(|l| l[1]).sum();
        (launched > 0).then(|| active as f64 / launched as f64)
    }

    pub(super) fn add_ms(&mut self, scope: Scope, ms: f64) {
        self.scope_ms[scope as usize] += ms;
    }
}

/// Per-bounce subgroup counters and the restart histogram (profiling kernels).
#[derive(Clone, Debug, Default)]
pub struct ProfileData {
    /// (active lanes, total lanes, active subgroups) per global bounce index.
    pub bounces: Vec<[u64; 3]>,
    pub restarts_histogram: Vec<u64>,
    /// (active, total) lanes summed over the bounces of the regeneration [0] and the
    /// closing [1] dispatches (NO runs closing dispatches only).
    pub phase_lanes: [[u64; 2]; 2],
    /// The cycle profile, where `RenderSettings::profile_cycles` asked for it.
    pub cycles: Option<CycleProfile>,
}

/// The path tracer's cycle profile: the `shared::profile_cycles` counters of the
/// regeneration [0] and closing [1] dispatches (NO: closing only), each summed over the
/// dispatches' subgroups. Cycles are the subgroup clock's (on lavapipe, its time base).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CycleProfile {
    /// What the pipeline counted: shares need `sections`, widths `steps`.
    pub counts: super::CycleCounts,
    pub phases: [[u64; super::shared::profile_cycles::COUNT as usize]; 2],
}

/// Where a phase's subgroup cycles went, as fractions of its dispatch cycles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleShares {
    /// Traversal of camera and extension rays.
    pub extension: f64,
    /// Traversal of shadow rays.
    pub shadow: f64,
    /// The rest of the vertices' work: emission, light and BSDF sampling, RR.
    pub shading: f64,
    /// Restarts (§3.1): jobs taken from the pool and their camera rays made.
    pub restart: f64,
    /// The rest of the dispatch: counters, loading and storing state, the loop.
    pub other: f64,
}

impl CycleProfile {
    /// An empty profile of what `counts` says.
    pub fn new(counts: super::CycleCounts) -> Self {
        Self {
            counts,
            ..Self::default()
        }
    }

    /// Counter `k` (`shared::profile_cycles`) of `phase` (0 regeneration, 1 closing),
    /// or of both for `None`.
    pub fn counter(&self, phase: Option<usize>, k: u32) -> u64 {
        let k = k as usize;
        match phase {
            Some(p) => self.phases[p][k],
            None => self.phases[0][k] + self.phases[1][k],
        }
    }

    /// The shares of `phase` (both for `None`); None where it ran no dispatch or the
    /// sections were not timed.
    pub fn shares(&self, phase: Option<usize>) -> Option<CycleShares> {
        use super::shared::profile_cycles as c;
        let total = self.counter(phase, c::DISPATCH) as f64;
        if !self.counts.sections || total <= 0.0 {
            return None;
        }
        let vertex = self.counter(phase, c::VERTEX) as f64;
        let extension = self.counter(phase, c::EXTENSION) as f64;
        let shadow = self.counter(phase, c::SHADOW) as f64;
        let restart = self.counter(phase, c::RESTART) as f64;
        Some(CycleShares {
            extension: extension / total,
            shadow: shadow / total,
            shading: (vertex - extension - shadow) / total,
            restart: restart / total,
            other: (total - vertex - restart) / total,
        })
    }

    /// Mean lanes active in a node visit and in a triangle test of `phase` (both for
    /// `None`): the traversal's SIMD width. None where there was none or the steps were
    /// not counted.
    pub fn traversal_widths(&self, phase: Option<usize>) -> (Option<f64>, Option<f64>) {
        use super::shared::profile_cycles as c;
        let width = |steps: u32, lanes: u32| {
            let n = self.counter(phase, steps);
            (self.counts.steps && n > 0).then(|| self.counter(phase, lanes) as f64 / n as f64)
        };
        (
            width(c::NODE_STEPS, c::NODE_LANES),
            width(c::TRIANGLE_STEPS, c::TRIANGLE_LANES),
        )
    }

    /// Sections left out of the sums because their clock went backwards or jumped
    /// (`shared::profile_cycles::DROPPED_READINGS`), both phases.
    pub fn dropped_readings(&self) -> u64 {
        self.counter(None, super::shared::profile_cycles::DROPPED_READINGS)
    }
}

impl ProfileData {
    /// Active over total lanes of all bounces.
    pub fn utilization(&self) -> f64 {
        let active: u64 = self.bounces.iter().map(|b| b[0]).sum();
        let total: u64 = self.bounces.iter().map(|b| b[1]).sum();
        active as f64 / total.max(1) as f64
    }

    /// Active over total lanes of the regeneration dispatches (§3.1); None without any.
    pub fn regeneration_utilization(&self) -> Option<f64> {
        let [active, total] = self.phase_lanes[0];
        (total > 0).then(|| active as f64 / total as f64)
    }
}
