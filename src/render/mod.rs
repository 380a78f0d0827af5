//! Light transport, driving the GPU through [`crate::gpu`] only:
//! - `renderer`: the scene on the GPU (named buffers, pipelines built on first use,
//!   ray kernels and AOVs);
//! - `path_tracer`: the NO and PR integrators (passes, batches, the sample pool);
//! - `emitters`: the one emitter distribution of NEE, punctual lights, the environment;
//! - `path_tracer`: the NO and PR integrators (passes, batches, the sample pool), and
//!   the driver both integrators share;
//! - `bdpt`: bidirectional path tracing with and without regeneration (docs/bdpt.md);
//! - `settings`, `stats`: what to render and what a render counted;
//! - `multi`: one frame over several devices; `cut`: lm (§3.3);
//! - `rt_peer`: the driver-rt benchmark peer (the driver's ray tracing on our rays);
//! - `repetition`: benchmark dispatches, repeated after the GPU's clocks settle;
//! - `layout` + `glsl/layout.glsl`, `shared`: the host-GPU structs and numbers.

mod bdpt;
pub mod cut;
mod emitters;
pub mod filter;
pub mod kernels;
pub mod layout;
pub mod multi;
mod path_tracer;
pub mod preview;
mod renderer;
pub mod repetition;
pub mod rt_peer;
mod settings;
/// Numbers shared with GLSL (binding slots, workgroup size); build.rs reads this file.
pub mod shared;
mod stats;
mod wavefront;

pub use bdpt::{PathRecord, RecordedVertex};
pub use cut::{cut_depth, CutDepth};
pub use filter::{Filter, FilterSettings, Filtered, Guides};
pub use path_tracer::{PassOutcome, Session};
pub use preview::PreviewSchedule;
pub use renderer::{gpu_triangles, Renderer, TraceLaunch};
pub use repetition::{Repeated, Repetition};
pub use rt_peer::{HitAgreement, PeerBuild, RtPeer};
pub use settings::{
    compacts_closing_by_default, BdptDebug, CycleCounts, Mode, Normalization, RenderSettings,
    ResidentLanes, DEFAULT_C,
};
pub use stats::{CycleProfile, CycleShares, ProfileData, RenderStats, Scope};

use crate::gpu::GpuError;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("{0}")]
    Settings(String),
    #[error("{0}")]
    TooLarge(String),
    #[error(transparent)]
    Filter(#[from] filter::InvalidFilterSetting),
}
