//! Light transport: the NO and PR integrators (kernels in glsl/), lm, progressive
//! accumulation. Drives the GPU through [`crate::gpu`] only.

pub mod cut;
pub mod filter;
pub mod kernels;
pub mod layout;
pub mod preview;
mod renderer;
/// Numbers shared with GLSL (binding slots, workgroup size); build.rs reads this file.
pub mod shared;

pub use cut::{cut_depth, CutDepth};
pub use filter::{Filter, FilterSettings, Filtered, Guides};
pub use preview::PreviewSchedule;
pub use renderer::{
    Mode, Normalization, PassOutcome, ProfileData, RenderSettings, RenderStats, Renderer, Session,
};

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
