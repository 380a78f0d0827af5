//! Emitters beyond emissive triangles: KHR_lights_punctual lights and the environment.

use super::SceneError;
use glam::{DVec3, Vec2, Vec3, Vec4};
use std::f32::consts::PI;
use std::path::Path;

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
///
/// Units (docs/lights.md): pathregen reads the spec's photometric quantities as
/// radiometric ones per RGB unit, as it reads emissiveFactor as radiance: 1 cd is a
/// radiant intensity of 1 W/sr (a point light gives irradiance I cos / d²), 1 lux an
/// irradiance of 1 W/m² on a surface facing the light.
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

impl PunctualLight {
    /// colour x intensity: radiant intensity (W/sr) of a point or spot light inside its
    /// inner cone, or the irradiance (W/m²) a directional light gives a facing surface.
    pub fn radiometric(&self) -> Vec3 {
        self.color * self.intensity
    }

    /// The spec's reference cone falloff as `(scale, offset)`: the attenuation at
    /// cos(angle) c from the axis is `saturate(c * scale + offset)²` (KHR_lights_punctual,
    /// "Inner and Outer Cone Angles"). Point and directional lights: (0, 1), no falloff.
    pub fn cone_scale_offset(&self) -> (f32, f32) {
        match self.kind {
            PunctualKind::Spot {
                inner_cone,
                outer_cone,
            } => {
                let scale = 1.0 / (inner_cone.cos() - outer_cone.cos()).max(0.001);
                (scale, -outer_cone.cos() * scale)
            }
            _ => (0.0, 1.0),
        }
    }

    /// Emitted power (W, mean over RGB) for light selection, with the range window
    /// ignored: 4 pi I for a point light; for a spot light I times the solid angle of its
    /// falloff, 2 pi ((1 - cos inner) + (cos inner - cos outer) / 3) exactly for the
    /// squared linear ramp in cos; E pi r² for a directional light through the scene's
    /// bounding sphere of radius `scene_radius`.
    /// In double precision, so that the brightest lights single precision holds keep a
    /// finite power.
    pub fn power(&self, scene_radius: f32) -> f64 {
        let mean = self.radiometric().as_dvec3().dot(DVec3::ONE) / 3.0;
        let pi = std::f64::consts::PI;
        let p = match self.kind {
            PunctualKind::Point => 4.0 * pi * mean,
            PunctualKind::Spot { .. } => {
                let (scale, offset) = self.cone_scale_offset();
                // The falloff reaches 1 at c1 and 0 at c0 = cos(outer).
                let c0 = (-offset / scale).clamp(-1.0, 1.0) as f64;
                let c1 = ((1.0 - offset) / scale).clamp(-1.0, 1.0) as f64;
                2.0 * pi * mean * ((1.0 - c1) + (c1 - c0) / 3.0)
            }
            PunctualKind::Directional => pi * (scene_radius as f64).powi(2) * mean,
        };
        if p.is_finite() && p > 0.0 {
            p
        } else {
            0.0
        }
    }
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

impl Environment {
    /// Power (W, mean over RGB) it sends into the scene's bounding sphere of radius r:
    /// pi r² times the integral of its radiance over the sphere of directions (pbrt's
    /// infinite light), for light selection.
    pub fn power(&self, scene_radius: f32) -> f64 {
        let integral = match self {
            Environment::Constant(l) => (4.0 * PI * l.dot(Vec3::ONE) / 3.0) as f64,
            Environment::Map(m) => m.radiance_integral(),
        };
        let p = PI as f64 * (scene_radius as f64).powi(2) * integral;
        if p.is_finite() && p > 0.0 {
            p
        } else {
            0.0
        }
    }
}

/// An equirectangular map: `texels[y * width + x]`, u = x / width along the azimuth,
/// v = y / height from +Y (top) to -Y.
///
/// Direction convention ([`direction_to_uv`]): theta from +Y, v = theta / pi; the
/// azimuth phi = atan2(x, -z), u = 1/2 + phi / (2 pi), so the image centre lies along -Z
/// (where a glTF camera looks by default) and u grows towards +X (its right): seen from
/// inside, the panorama is not mirrored.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    pub source: std::path::PathBuf,
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec3>,
}

/// Largest environment map accepted, in texels (16384 x 8192: 1.5 GB as f32 RGB).
pub const MAX_ENVIRONMENT_TEXELS: u64 = 1 << 27;

/// (u, v) in [0, 1]² of unit direction `d` ([`EnvironmentMap`]'s convention).
pub fn direction_to_uv(d: Vec3) -> (f32, f32) {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    (u, v)
}

/// The unit direction of (u, v), the inverse of [`direction_to_uv`].
pub fn uv_to_direction(u: f32, v: f32) -> Vec3 {
    let phi = 2.0 * PI * (u - 0.5);
    let theta = PI * v;
    let s = theta.sin();
    Vec3::new(s * phi.sin(), theta.cos(), -s * phi.cos())
}

impl EnvironmentMap {
    /// Reads an equirectangular map from a linear `.exr` (its first RGB(A) layer) or a
    /// Radiance `.hdr` file. Negative and non-finite texels become 0. Errors name the
    /// file and the problem.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let invalid = |message: String| SceneError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        if !path.is_file() {
            let source = std::fs::metadata(path).err().unwrap_or_else(|| {
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file")
            });
            return Err(SceneError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        // Decoders are a last line of defence against hostile files: a panic in one is
        // an error naming the file, not a crash.
        let decoded = match ext.as_deref() {
            Some("exr") => std::panic::catch_unwind(|| read_exr(path)),
            Some("hdr") => std::panic::catch_unwind(|| read_hdr(path)),
            _ => {
                return Err(invalid(
                    "unknown extension: environment maps are .exr or .hdr (equirectangular, \
                     linear RGB)"
                        .into(),
                ))
            }
        };
        let (width, height, texels) = match decoded {
            Ok(Ok(t)) => t,
            Ok(Err(message)) => {
                let format = if ext.as_deref() == Some("exr") {
                    "OpenEXR"
                } else {
                    "Radiance HDR"
                };
                return Err(invalid(format!("not a readable {format} image: {message}")));
            }
            Err(_) => return Err(invalid("the image decoder failed on this file".into())),
        };
        let texels = texels
            .into_iter()
            .map(|t| Vec3::from(t.map(|c| if c.is_finite() && c > 0.0 { c } else { 0.0 })))
            .collect();
        Ok(Self {
            source: path.to_path_buf(),
            width,
            height,
            texels,
        })
    }

    /// The texel seen along unit direction `d` (nearest, as the sampling tables are
    /// piecewise constant).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let (x, y) = self.texel_of(d);
        self.texels[y * self.width as usize + x]
    }

    fn texel_of(&self, d: Vec3) -> (usize, usize) {
        let (u, v) = direction_to_uv(d);
        let x = ((u * self.width as f32) as usize).min(self.width as usize - 1);
        let y = ((v * self.height as f32) as usize).min(self.height as usize - 1);
        (x, y)
    }

    /// The integral of its radiance (mean over RGB) over the sphere of directions.
    pub fn radiance_integral(&self) -> f64 {
        let (w, h) = (self.width as usize, self.height as usize);
        let texel_dphi_dtheta =
            (2.0 * std::f64::consts::PI / w as f64) * (std::f64::consts::PI / h as f64);
        let mut sum = 0.0f64;
        for y in 0..h {
            let sin_theta = row_sin_theta(y, h);
            for t in &self.texels[y * w..(y + 1) * w] {
                sum += t.dot(Vec3::ONE) as f64 / 3.0 * sin_theta;
            }
        }
        sum * texel_dphi_dtheta
    }

    /// Its importance-sampling tables (luminance x sin(theta), PBRT 3rd ed. §14.2.4).
    pub fn distribution(&self) -> EnvironmentDistribution {
        EnvironmentDistribution::new(self)
    }
}

/// sin(theta) at the centre of row y of h (never 0).
fn row_sin_theta(y: usize, h: usize) -> f64 {
    (std::f64::consts::PI * (y as f64 + 0.5) / h as f64).sin()
}

/// Relative luminance of linear Rec. 709 RGB.
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// The piecewise-constant 2D distribution of an environment map over (u, v) (PBRT 3rd
/// ed. §13.6.7, Distribution2D): texel (x, y) is chosen with probability proportional
/// to luminance x sin(theta_y) by a marginal CDF over rows and a conditional CDF within
/// the row, then a point uniformly inside it. Probabilities are differences of the f32
/// CDFs, the exact probabilities of the binary searches that sample them.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentDistribution {
    pub width: u32,
    pub height: u32,
    /// `marginal_cdf[y]`: probability of rows 0..=y (the last is 1).
    pub marginal_cdf: Vec<f32>,
    /// `conditional_cdf[y * width + x]`: probability of texels 0..=x given row y.
    pub conditional_cdf: Vec<f32>,
}

impl EnvironmentDistribution {
    fn new(map: &EnvironmentMap) -> Self {
        let (w, h) = (map.width as usize, map.height as usize);
        let mut conditional_cdf = vec![0f32; w * h];
        let mut row_weight = vec![0f64; h];
        for y in 0..h {
            let sin_theta = row_sin_theta(y, h);
            let row = &map.texels[y * w..(y + 1) * w];
            let f: Vec<f64> = row
                .iter()
                .map(|t| luminance(*t).max(0.0) as f64 * sin_theta)
                .collect();
            let sum: f64 = f.iter().sum();
            row_weight[y] = sum;
            fill_cdf(&f, sum, &mut conditional_cdf[y * w..(y + 1) * w]);
        }
        let total: f64 = row_weight.iter().sum();
        let mut marginal_cdf = vec![0f32; h];
        fill_cdf(&row_weight, total, &mut marginal_cdf);
        Self {
            width: map.width,
            height: map.height,
            marginal_cdf,
            conditional_cdf,
        }
    }

    /// Whether any texel can be sampled (a black map cannot).
    pub fn is_samplable(&self) -> bool {
        self.marginal_cdf.first().is_some_and(|_| {
            self.marginal_cdf
                .iter()
                .zip(std::iter::once(&0.0).chain(&self.marginal_cdf))
                .any(|(b, a)| b > a)
        })
    }

    fn row_probability(&self, y: usize) -> f32 {
        self.marginal_cdf[y] - if y > 0 { self.marginal_cdf[y - 1] } else { 0.0 }
    }

    fn column_probability(&self, x: usize, y: usize) -> f32 {
        let row = &self.conditional_cdf[y * self.width as usize..];
        row[x] - if x > 0 { row[x - 1] } else { 0.0 }
    }

    /// Solid-angle pdf of [`Self::sample`] choosing unit direction `d`:
    /// p(u, v) / (2 pi² sin theta), p(u, v) = P(row) P(column | row) width height.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let (u, v) = direction_to_uv(d);
        let (w, h) = (self.width as usize, self.height as usize);
        let x = ((u * w as f32) as usize).min(w - 1);
        let y = ((v * h as f32) as usize).min(h - 1);
        // From x and z, which keep precision near the poles where 1 - y² does not.
        let sin_theta = (d.x * d.x + d.z * d.z).sqrt();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        let p_uv = self.row_probability(y) * self.column_probability(x, y) * (w * h) as f32;
        p_uv / (2.0 * PI * PI * sin_theta)
    }

    /// A direction for uniform random numbers (u0, u1, u2, u3) in [0, 1): row by u0,
    /// column by u1, the point inside the texel by (u2, u3). Mirrors lights.glsl.
    pub fn sample(&self, u: [f32; 4]) -> (Vec3, f32) {
        let y = search_cdf(&self.marginal_cdf, u[0]);
        let w = self.width as usize;
        let x = search_cdf(&self.conditional_cdf[y * w..(y + 1) * w], u[1]);
        let uu = (x as f32 + u[2]) / w as f32;
        let vv = (y as f32 + u[3]) / self.height as f32;
        let d = uv_to_direction(uu, vv);
        (d, self.pdf(d))
    }
}

/// cdf[i] = sum(f[..=i]) / sum, the last exactly 1; all 0 when sum is 0.
fn fill_cdf(f: &[f64], sum: f64, cdf: &mut [f32]) {
    if sum.is_nan() || sum <= 0.0 {
        cdf.fill(0.0);
        return;
    }
    let mut acc = 0.0f64;
    for (c, v) in cdf.iter_mut().zip(f) {
        acc += v;
        *c = (acc / sum) as f32;
    }
    if let Some(last) = cdf.last_mut() {
        *last = 1.0;
    }
}

/// The first index whose cdf exceeds u (binary search; lights.glsl `search_cdf`).
pub fn search_cdf(cdf: &[f32], u: f32) -> usize {
    let (mut lo, mut hi) = (0usize, cdf.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if cdf[mid] > u {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

type Texels = (u32, u32, Vec<[f32; 3]>);

fn check_size(width: usize, height: usize) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!("the image is {width}x{height}: empty"));
    }
    if width as u64 * height as u64 > MAX_ENVIRONMENT_TEXELS {
        return Err(format!(
            "the image is {width}x{height}, more than the {MAX_ENVIRONMENT_TEXELS} texels \
             pathregen accepts for an environment map"
        ));
    }
    Ok(())
}

fn read_exr(path: &Path) -> Result<Texels, String> {
    // The header first, so a hostile size is refused before any allocation.
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| e.to_string())?;
    let header = meta
        .headers
        .first()
        .ok_or_else(|| "the EXR file has no layer".to_string())?;
    let size = header.layer_size;
    check_size(size.width(), size.height())?;
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |resolution: exr::prelude::Vec2<usize>, _| {
            let w = resolution.width();
            (w, vec![[0f32; 3]; w * resolution.height()])
        },
        |(w, px): &mut (usize, Vec<[f32; 3]>),
         pos: exr::prelude::Vec2<usize>,
         (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b];
        },
    )
    .map_err(|e| e.to_string())?;
    let size = image.layer_data.size;
    check_size(size.width(), size.height())?;
    let (_, texels) = image.layer_data.channel_data.pixels;
    Ok((size.width() as u32, size.height() as u32, texels))
}

fn read_hdr(path: &Path) -> Result<Texels, String> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| e.to_string())?
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    if reader.format() != Some(image::ImageFormat::Hdr) {
        return Err("not a Radiance RGBE (.hdr) file".into());
    }
    let (w, h) = reader.into_dimensions().map_err(|e| e.to_string())?;
    check_size(w as usize, h as usize)?;
    let reader = image::ImageReader::open(path)
        .map_err(|e| e.to_string())?
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    let rgb = reader.decode().map_err(|e| e.to_string())?.to_rgb32f();
    Ok((
        rgb.width(),
        rgb.height(),
        rgb.pixels().map(|p| p.0).collect(),
    ))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A small map with a bright texel, a black row and a gradient.
    fn map() -> EnvironmentMap {
        let (w, h) = (12u32, 6u32);
        let mut texels = Vec::new();
        for y in 0..h {
            for x in 0..w {
                texels.push(if y == 4 {
                    Vec3::ZERO
                } else if (x, y) == (7, 1) {
                    Vec3::new(300.0, 200.0, 100.0)
                } else {
                    Vec3::new(0.1 + x as f32 * 0.05, 0.2, 0.05 * y as f32)
                });
            }
        }
        EnvironmentMap {
            source: "test".into(),
            width: w,
            height: h,
            texels,
        }
    }

    #[test]
    fn uv_and_direction_are_inverse() {
        for &(u, v) in &[(0.5, 0.5), (0.1, 0.2), (0.9, 0.75), (0.3, 0.99)] {
            let d = uv_to_direction(u, v);
            assert!((d.length() - 1.0).abs() < 1e-5);
            let (u2, v2) = direction_to_uv(d);
            assert!(
                (u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5,
                "{u},{v} -> {u2},{v2}"
            );
        }
        // The image centre lies along -Z, u grows towards +X.
        assert!((uv_to_direction(0.5, 0.5) - Vec3::NEG_Z).length() < 1e-6);
        assert!(direction_to_uv(Vec3::new(0.1, 0.0, -1.0).normalize()).0 > 0.5);
        assert!(direction_to_uv(Vec3::Y).1 < 1e-6);
    }

    #[test]
    fn the_environment_pdf_integrates_to_one_over_the_sphere() {
        let d = map().distribution();
        // Midpoint rule on a grid finer than the texels (and aligned with them).
        let (nu, nv) = (12 * 16, 6 * 16);
        let mut integral = 0.0f64;
        for j in 0..nv {
            let theta = std::f64::consts::PI * (j as f64 + 0.5) / nv as f64;
            for i in 0..nu {
                let phi = 2.0 * std::f64::consts::PI * (i as f64 + 0.5) / nu as f64;
                let dir = uv_to_direction(
                    (phi / (2.0 * std::f64::consts::PI)) as f32,
                    (theta / std::f64::consts::PI) as f32,
                );
                let d_omega = (2.0 * std::f64::consts::PI / nu as f64)
                    * (std::f64::consts::PI / nv as f64)
                    * theta.sin();
                integral += d.pdf(dir) as f64 * d_omega;
            }
        }
        assert!((integral - 1.0).abs() < 2e-3, "integral {integral}");
        // The black row is never sampled.
        assert_eq!(d.pdf(uv_to_direction(0.5, 4.5 / 6.0)), 0.0);
    }

    #[test]
    fn environment_samples_follow_luminance_times_sin_theta() {
        let m = map();
        let d = m.distribution();
        let (w, h) = (m.width as usize, m.height as usize);
        let mut counts = vec![0u32; w * h];
        let n = 200_000u32;
        let mut state = 0x1234_5678u64;
        let mut next = || {
            // SplitMix64 to floats in [0, 1).
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..n {
            let (dir, pdf) = d.sample([next(), next(), next(), next()]);
            assert!(pdf > 0.0, "sampled a direction of pdf 0: {dir}");
            let (x, y) = m.texel_of(dir);
            counts[y * w + x] += 1;
        }
        let weights: Vec<f64> = (0..w * h)
            .map(|i| luminance(m.texels[i]) as f64 * row_sin_theta(i / w, h))
            .collect();
        let total: f64 = weights.iter().sum();
        let mut chi2 = 0.0;
        let mut dof = 0;
        for i in 0..w * h {
            let expect = n as f64 * weights[i] / total;
            if expect == 0.0 {
                assert_eq!(counts[i], 0, "texel {i} of weight 0 was sampled");
                continue;
            }
            chi2 += (counts[i] as f64 - expect).powi(2) / expect;
            dof += 1;
        }
        // chi² of `dof - 1` degrees of freedom: mean dof, sd sqrt(2 dof).
        let limit = dof as f64 + 5.0 * (2.0 * dof as f64).sqrt();
        assert!(
            chi2 < limit,
            "chi² {chi2:.1} over {dof} texels (limit {limit:.1})"
        );
    }

    #[test]
    fn spot_power_is_intensity_times_the_falloff_solid_angle() {
        let (inner, outer) = (0.3f32, 0.8f32);
        let l = PunctualLight {
            name: String::new(),
            kind: PunctualKind::Spot {
                inner_cone: inner,
                outer_cone: outer,
            },
            position: Vec3::ZERO,
            direction: Vec3::NEG_Y,
            color: Vec3::ONE,
            intensity: 2.0,
            range: None,
        };
        let (scale, offset) = l.cone_scale_offset();
        let n = 100_000;
        let mut omega = 0.0f64;
        for i in 0..n {
            let c = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            let a = (c as f32 * scale + offset).clamp(0.0, 1.0) as f64;
            omega += 2.0 * std::f64::consts::PI * a * a * 2.0 / n as f64;
        }
        let want = 2.0 * omega;
        assert!(
            (l.power(1.0) - want).abs() < 1e-3 * want,
            "{} vs {want}",
            l.power(1.0)
        );
    }

    #[test]
    fn the_brightest_light_single_precision_holds_keeps_its_power() {
        // 4 pi x 1e38 overflows f32: such a light was dropped as powerless.
        let l = PunctualLight {
            name: String::new(),
            kind: PunctualKind::Point,
            position: Vec3::ZERO,
            direction: Vec3::NEG_Y,
            color: Vec3::ONE,
            intensity: 1e38,
            range: None,
        };
        let want = 4.0 * std::f64::consts::PI * 1e38;
        assert!(
            (l.power(1.0) - want).abs() < 1e-6 * want,
            "{}",
            l.power(1.0)
        );
    }

    #[test]
    fn bad_environment_files_are_errors_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("pathregen-env-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("missing.exr");
        let e = EnvironmentMap::load(&missing).unwrap_err().to_string();
        assert!(
            e.contains("missing.exr") && e.contains("cannot read"),
            "{e}"
        );
        for name in ["corrupt.exr", "corrupt.hdr"] {
            let p = dir.join(name);
            std::fs::write(&p, b"not an image at all").unwrap();
            let e = EnvironmentMap::load(&p).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
        let p = dir.join("sky.png");
        std::fs::write(&p, b"x").unwrap();
        let e = EnvironmentMap::load(&p).unwrap_err().to_string();
        assert!(e.contains("sky.png") && e.contains(".exr or .hdr"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn hdr_files_load() {
        let dir = std::env::temp_dir().join(format!("pathregen-hdr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("tiny.hdr");
        let px: Vec<image::Rgb<f32>> = (0..8).map(|i| image::Rgb([i as f32, 0.5, 2.0])).collect();
        let f = std::fs::File::create(&p).unwrap();
        image::codecs::hdr::HdrEncoder::new(f)
            .encode(&px, 4, 2)
            .unwrap();
        let m = EnvironmentMap::load(&p).unwrap();
        assert_eq!((m.width, m.height), (4, 2));
        assert!(
            (m.texels[3] - Vec3::new(3.0, 0.5, 2.0)).length() < 0.05,
            "{}",
            m.texels[3]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
