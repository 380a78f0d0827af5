pub mod gpu;
pub mod render;
