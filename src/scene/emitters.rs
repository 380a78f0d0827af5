//! Emitters beyond emissive triangles: KHR_lights_punctual lights and the environment.

use glam::Vec3;

/// The shape of a KHR_lights_punctual light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualKind {
    /// Intensity in candela (lm/sr).
    Point,
    /// Intensity in candela, with the spec's smooth falloff between the cone angles
    /// (radians, inner < outer <= pi/2).
    Spot { inner_cone: f32, outer_cone: f32 },
    /// Illuminance in lux (lm/m²) on a surface facing it.
    Directional,
}

/// A KHR_lights_punctual light placed in the world (node transform applied).
#[derive(Clone, Debug, PartialEq)]
pub struct PunctualLight {
    pub name: String,
    pub kind: PunctualKind,
    /// World position (unused by directional lights).
    pub position: Vec3,
    /// Unit direction the light points along (-Z of its node; spot and directional).
    pub direction: Vec3,
    /// Linear RGB colour.
    pub color: Vec3,
    /// candela (point, spot) or lux (directional), as the spec defines.
    pub intensity: f32,
    /// The spec's range: beyond it the light contributes nothing (None: infinite).
    pub range: Option<f32>,
}

/// Light from infinitely far away, seen by rays that leave the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// The same radiance from every direction (`--background R,G,B`).
    Constant(Vec3),
    /// An equirectangular radiance map (`--env FILE.exr|.hdr`), linear RGB, row 0 at
    /// the top (+Y up).
    Map(EnvironmentMap),
}

/// An equirectangular map: `texels[y * width + x]`, u = x / width along the azimuth,
/// v = y / height from +Y (top) to -Y.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    pub source: std::path::PathBuf,
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec3>,
}

/// How a texture is addressed outside [0, 1] (glTF sampler wrapS / wrapT).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// A glTF sampler's modes (filters: true = linear).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampler {
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    pub mag_linear: bool,
    pub min_linear: bool,
    pub mipmaps: bool,
}

impl Default for Sampler {
    fn default() -> Self {
        Self {
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            mag_linear: true,
            min_linear: true,
            mipmaps: true,
        }
    }
}

/// A decoded glTF texture: 8-bit RGBA as stored in the file (sRGB or linear depends on
/// the material slot that samples it), and its sampler.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Row-major RGBA8, row 0 at the top (glTF uv (0, 0)).
    pub rgba8: Vec<[u8; 4]>,
    pub sampler: Sampler,
    /// Whether a slot samples it as sRGB colour (base colour, emissive); a texture used
    /// both ways is stored twice.
    pub srgb: bool,
}
