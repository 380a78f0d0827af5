//! pathregen: a GPU path tracer with path regeneration (Novák, Havran, Dachsbacher,
//! "Path Regeneration for Interactive Path Tracing", Eurographics 2010 short paper).
//!
//! Layers: [`gpu`] (Vulkan on ash, no light transport), [`scene`] (glTF to flat arrays
//! and a BVH, no Vulkan), [`render`] (the integrators, driving `gpu`), and the CLI.

pub mod chart;
pub mod gpu;
pub mod output;
pub mod part;
pub mod render;
pub mod scene;
pub mod study;
