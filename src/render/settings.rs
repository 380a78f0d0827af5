//! What to render: the integrator, image size, lm's c, Tr, seed and sample range.

/// The default fraction of paths cut at lm. Chosen by `pathregen study` on four scenes
/// (docs/results/lavapipe/study): c = 0.01 biased an indirectly lit room by -1.0% and a
/// bright one by -0.45%; 1e-3 kept every scene within 0.25% for 3-15% more time
/// (lm grows as ln c). The paper's Table 1 uses 0.01 (`table1`, `bench`, `profile`).
pub const DEFAULT_C: f64 = 1e-3;

/// Which integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The baseline: one path per lane per pass, cut at lm.
    No,
    /// Path regeneration: Tr bounces with restarts, then Tc = lm bounces without.
    Pr,
    /// Bidirectional path tracing with path regeneration (§3.4, docs/bdpt.md): light
    /// and eye subpaths both regenerated.
    Bdpt,
    /// Bidirectional path tracing without regeneration (each lane one subpath).
    BdptNo,
    /// Path tracing as a wavefront (Laine, Karras, Aila 2013): one kernel per stage,
    /// queues compacted by subgroup ballots, regeneration as queue refill.
    Wavefront,
}

impl Mode {
    pub const ALL: [Mode; 5] = [
        Mode::No,
        Mode::Pr,
        Mode::BdptNo,
        Mode::Bdpt,
        Mode::Wavefront,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Mode::No => "no",
            Mode::Pr => "pr",
            Mode::Bdpt => "bdpt",
            Mode::BdptNo => "bdpt-no",
            Mode::Wavefront => "wavefront",
        }
    }

    /// Whether lanes whose path ended take the next job (§3.1): in the regeneration
    /// phase of a megakernel, or in the wavefront's refill stage.
    pub fn regenerates(self) -> bool {
        matches!(self, Mode::Pr | Mode::Bdpt | Mode::Wavefront)
    }

    /// Whether the integrator runs as a wavefront of stage kernels (no Tr, no phases).
    pub fn is_wavefront(self) -> bool {
        self == Mode::Wavefront
    }

    /// Whether this is bidirectional path tracing.
    pub fn is_bdpt(self) -> bool {
        matches!(self, Mode::Bdpt | Mode::BdptNo)
    }

    /// The same integrator without regeneration (the baseline of its Table 1 row).
    pub fn without_regeneration(self) -> Mode {
        match self {
            Mode::No | Mode::Pr | Mode::Wavefront => Mode::No,
            Mode::Bdpt | Mode::BdptNo => Mode::BdptNo,
        }
    }

    /// The same integrator with regeneration.
    pub fn with_regeneration(self) -> Mode {
        match self {
            Mode::No | Mode::Pr => Mode::Pr,
            Mode::Wavefront => Mode::Wavefront,
            Mode::Bdpt | Mode::BdptNo => Mode::Bdpt,
        }
    }
}

/// BDPT debugging: one strategy alone, or one path length, with or without MIS
/// (pbrt-v4's per-strategy images). Ignored by the path tracer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BdptDebug {
    /// Only strategy (s, t) (s light vertices, t eye vertices) contributes.
    pub strategy: Option<(u32, u32)>,
    /// Only paths of this many segments contribute.
    pub path_length: Option<u32>,
    /// Every contribution counts with MIS weight 1.
    pub unweighted: bool,
    /// Record, per pixel sample, the first path the filtered `strategy` made, with the
    /// MIS weight the kernel gave it (`Session::bdpt_path_records`), so that tests can
    /// check the kernels' weights path by path against the explicit power heuristic.
    pub record_paths: bool,
}

/// What to render.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub mode: Mode,
    pub width: u32,
    pub height: u32,
    /// Fraction of paths accepted to be cut at lm (§3.3).
    pub c: f64,
    /// Bounces of the regeneration phase (PR).
    pub tr: u32,
    pub seed: u32,
    /// PR restarts reuse the lane's primary hit (§3.2, the paper's per-lane variant)
    /// instead of taking the next pixel sample from the pool. Biased: see
    /// docs/estimator.md. Ignored with a thin lens, whose paths need new camera rays.
    /// Path tracing only.
    pub reuse_primary: bool,
    /// BDPT strategy filter for tests (`None`: every strategy, MIS-weighted).
    pub bdpt_debug: Option<BdptDebug>,
    /// Count per-bounce subgroup occupancy with the profiling kernels.
    pub profile: bool,
    /// With `profile`, what the path tracer's megakernels (NO, PR) also count
    /// ([`CycleProfile`](super::CycleProfile)). Needs the subgroup clock
    /// (`Context::has_subgroup_clock`).
    pub profile_cycles: CycleCounts,
    /// Lane-bounces per dispatch (lanes x bounces); `None` picks by device type so a
    /// dispatch stays well under a watchdog (tens of ms on a GPU, < 2 s on lavapipe).
    pub dispatch_budget: Option<u64>,
    /// Lanes of one batch (path state slots the megakernels run); `None` picks by mode
    /// and device. Megakernel modes only: the wavefront sizes its own path slots.
    pub lanes: Option<u64>,
    /// PR drawing from the pool: whether batches start paths on the lanes the GPU runs
    /// at once only ([`ResidentLanes`]). `None`: `FirstBatch` on GPU devices unless
    /// `lanes` is set, else `Off`.
    pub resident_lanes: Option<ResidentLanes>,
    /// PR drawing from the pool: the closing phase (§3.3) queues its live paths,
    /// compacted, every few bounces, so that its subgroups trace with full lanes rather
    /// than for the few paths left in each. The image is the same either way. `None`:
    /// [`compacts_closing_by_default`].
    pub compact_closing: Option<bool>,
    /// How primary-hit reuse normalizes a pixel (docs/estimator.md).
    pub normalization: Normalization,
    /// Index of every pixel's first sample: a render of samples `first_sample ..
    /// first_sample + spp` (each sample's random stream depends on its index only).
    pub first_sample: u32,
    /// Debugging crash markers: the first batch's last trace dispatch spins until the
    /// host sets the context's `debug_control` release word (its watchdog does).
    pub debug_stall: bool,
}

/// Which lanes of a PR batch start paths from the pool (dispatch_flag::RESIDENT_LANES).
/// A regeneration dispatch of more lanes than the GPU holds at once runs them in waves,
/// each workgroup to its bounce count, and the last wave is partly empty: 2^18 lanes are
/// 2.59 waves of an H100's or H200's 101 376 at the megakernel's 80 registers. A subgroup
/// that begins after another has left a batch's first dispatch was not resident with the
/// others; under `FirstBatch` and `EveryBatch` it stays idle, and the pool's jobs go to
/// the lanes the GPU ran at once. Not for CPU devices, which run a dispatch's workgroups
/// a few at a time to their end: there the resident lanes are a few subgroups.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResidentLanes {
    /// Every lane of the batch starts paths.
    Off,
    /// The first batch measures the lanes the GPU runs at once; later batches have that
    /// many lanes, so that every dispatch of theirs runs in one wave. The renderer keeps
    /// the count: its later sessions start with that many lanes.
    FirstBatch,
    /// Every batch dispatches its lanes and only the resident ones start paths.
    EveryBatch,
}

/// How completed paths become a pixel value under primary-hit reuse (the pool's
/// samples are always one path each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Normalization {
    /// Every completed path is a sample of its pixel: radiance sum / path count over all
    /// passes (the paper's).
    Pixel,
    /// Each lane contributes the mean of its paths with weight one.
    Lane,
}

/// What the cycle profile counts: its subgroups' clock cycles by section, and the
/// traversal's steps with the lanes active in each (its SIMD width). Counting the steps
/// slows the traversal more than timing the sections does, so the two can be measured
/// apart.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CycleCounts {
    pub sections: bool,
    pub steps: bool,
}

impl CycleCounts {
    pub fn any(self) -> bool {
        self.sections || self.steps
    }

    /// The cycle pipeline's CYCLE_PROFILE specialization constant (glsl/bvh.glsl).
    pub(crate) fn bits(self) -> u32 {
        use super::shared::profile_cycles as c;
        (self.sections as u32 * c::TIME_SECTIONS) | (self.steps as u32 * c::COUNT_STEPS)
    }
}

/// Whether PR's closing phase compacts (`RenderSettings::compact_closing`) where it is
/// not set: on no device. On an H200 it made PR 3-7% slower, its extra dispatches costing
/// more than the idle lanes they remove (docs/results/gpu/h200-wave15), and lavapipe's
/// timings did not tell the two apart (docs/results/lavapipe/compact-closing.md).
pub fn compacts_closing_by_default(_is_cpu: bool) -> bool {
    false
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            mode: Mode::Pr,
            width: 512,
            height: 512,
            c: DEFAULT_C,
            tr: 100,
            seed: 0,
            reuse_primary: false,
            bdpt_debug: None,
            profile: false,
            profile_cycles: CycleCounts::default(),
            dispatch_budget: None,
            lanes: None,
            resident_lanes: None,
            compact_closing: None,
            normalization: Normalization::Pixel,
            first_sample: 0,
            debug_stall: false,
        }
    }
}
