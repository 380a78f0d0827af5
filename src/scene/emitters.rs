//! Emitters beyond emissive triangles: KHR_lights_punctual lights and the environment.

use glam::{Vec2, Vec3, Vec4};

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

impl Wrap {
    /// The texel index `i` addresses in a row of `n` texels (Vulkan's address modes).
    pub fn texel(self, i: i64, n: u32) -> usize {
        let n = n.max(1) as i64;
        let j = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::MirroredRepeat => {
                let t = i.rem_euclid(2 * n);
                if t >= n {
                    2 * n - 1 - t
                } else {
                    t
                }
            }
            Wrap::ClampToEdge => i.clamp(0, n - 1),
        };
        j as usize
    }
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

/// sRGB transfer function to linear (IEC 61966-2-1), as the GPU's `_SRGB` formats decode.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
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

impl Texture {
    /// Texel (x, y) as linear RGBA (colour decoded from sRGB if the texture is sRGB;
    /// alpha is always linear).
    pub fn texel(&self, x: usize, y: usize) -> Vec4 {
        let [r, g, b, a] = self.rgba8[y * self.width as usize + x].map(|c| c as f32 / 255.0);
        if self.srgb {
            Vec4::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), a)
        } else {
            Vec4::new(r, g, b, a)
        }
    }

    /// The texture at `uv` as the GPU samples mip level 0: the sampler's wrap modes,
    /// bilinear between texel centres or nearest (the magnification filter).
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        if self.width == 0 || self.height == 0 || self.rgba8.is_empty() || !uv.is_finite() {
            return Vec4::ONE;
        }
        let (w, h) = (self.width, self.height);
        let s = &self.sampler;
        let x = uv.x as f64 * w as f64;
        let y = uv.y as f64 * h as f64;
        if !s.mag_linear {
            let (i, j) = (x.floor() as i64, y.floor() as i64);
            return self.texel(s.wrap_s.texel(i, w), s.wrap_t.texel(j, h));
        }
        let (x, y) = (x - 0.5, y - 0.5);
        let (i, j) = (x.floor() as i64, y.floor() as i64);
        let (fx, fy) = ((x - x.floor()) as f32, (y - y.floor()) as f32);
        let (x0, x1) = (s.wrap_s.texel(i, w), s.wrap_s.texel(i + 1, w));
        let (y0, y1) = (s.wrap_t.texel(j, h), s.wrap_t.texel(j + 1, h));
        let top = self.texel(x0, y0).lerp(self.texel(x1, y0), fx);
        let bottom = self.texel(x0, y1).lerp(self.texel(x1, y1), fx);
        top.lerp(bottom, fy)
    }

    /// Mean linear RGBA over every texel.
    pub fn mean(&self) -> Vec4 {
        let n = (self.width as usize * self.height as usize).min(self.rgba8.len());
        if n == 0 {
            return Vec4::ONE;
        }
        let mut sum = glam::DVec4::ZERO;
        for y in 0..self.height as usize {
            for x in 0..self.width as usize {
                sum += self.texel(x, y).as_dvec4();
            }
        }
        (sum / n as f64).as_vec4()
    }
}
