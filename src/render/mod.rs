/// Numbers shared with GLSL (binding slots, workgroup size); build.rs reads this file.
pub mod shared;
pub mod layout;
