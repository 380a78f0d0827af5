//! Images and writing them: linear EXR and sRGB PNG, each written to a temporary file in
//! the same folder and renamed, so an output is whole or absent.

use std::path::{Path, PathBuf};

/// A linear RGB image, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
}

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: cannot write: {message}")]
    Write { path: PathBuf, message: String },
    #[error("{path}: cannot read: {message}")]
    Read { path: PathBuf, message: String },
}

impl Image {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![[0.0; 3]; width as usize * height as usize],
        }
    }

    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Per-channel mean.
    pub fn mean(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for p in &self.pixels {
            for c in 0..3 {
                s[c] += p[c] as f64;
            }
        }
        let n = self.pixels.len().max(1) as f64;
        s.map(|v| v / n)
    }

    pub fn all_finite(&self) -> bool {
        self.pixels.iter().all(|p| p.iter().all(|c| c.is_finite()))
    }

    /// Writes a linear RGB (f32) OpenEXR file, atomically.
    pub fn write_exr(&self, path: &Path) -> Result<(), OutputError> {
        self.write_exr_with_metadata(path, &[])
    }

    /// Writes a linear RGB (f32) OpenEXR file with text attributes (`key`, `value`) in
    /// its header, atomically.
    pub fn write_exr_with_metadata(
        &self,
        path: &Path,
        metadata: &[(String, String)],
    ) -> Result<(), OutputError> {
        use exr::meta::attribute::{AttributeValue, Text};
        use exr::prelude::{
            Encoding, Layer, LayerAttributes, SpecificChannels, Vec2, WritableImage,
        };
        let w = self.width as usize;
        let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
            let p = self.pixels[pos.y() * w + pos.x()];
            (p[0], p[1], p[2])
        });
        let mut attributes = LayerAttributes::default();
        for (key, value) in metadata {
            let (Some(k), Some(v)) = (Text::new_or_none(key), Text::new_or_none(value)) else {
                continue; // non-ASCII text cannot be an EXR attribute
            };
            attributes.other.insert(k, AttributeValue::Text(v));
        }
        let layer = Layer::new(
            (w, self.height as usize),
            attributes,
            Encoding::FAST_LOSSLESS,
            channels,
        );
        let image = exr::prelude::Image::from_layer(layer);
        write_encoded(path, |bytes| {
            image.write().to_buffered(bytes).map_err(|e| e.to_string())
        })
    }

    /// The image times 2^exposure as 8-bit sRGB RGBA bytes (alpha 255), top row first:
    /// what a window shows, the same encoding as [`Self::write_png`].
    pub fn to_srgb_rgba8(&self, exposure: f32) -> Vec<u8> {
        let scale = 2f32.powf(exposure);
        let mut out = Vec::with_capacity(self.pixels.len() * 4);
        for p in &self.pixels {
            let [r, g, b] = p.map(|c| encode_srgb(c * scale));
            out.extend_from_slice(&[r, g, b, 255]);
        }
        out
    }

    /// The exposure in stops that puts the log-average luminance of the image's lit
    /// pixels (finite and above zero) at middle grey, 0.18: Reinhard et al.'s key value
    /// ("Photographic tone reproduction", 2002, §3). Pixels that see nothing (a black
    /// background) are left out, so that they do not brighten what is lit. 0 for an image
    /// without a lit pixel; within ±[`MAX_EXPOSURE_STOPS`].
    pub fn auto_exposure(&self) -> f32 {
        let (sum, n) = self.lit_luminances().fold((0.0f64, 0u64), |(sum, n), y| {
            (sum + f64::from(y).ln(), n + 1)
        });
        if n == 0 {
            return 0.0;
        }
        let log_average = (sum / n as f64).exp();
        ((0.18 / log_average).log2() as f32).clamp(-MAX_EXPOSURE_STOPS, MAX_EXPOSURE_STOPS)
    }

    /// The fraction of the lit pixels (as in [`Self::auto_exposure`]) whose luminance
    /// times 2^stops is above 1, brighter than the PNG's white; 0 without a lit pixel.
    pub fn clipped_fraction(&self, stops: f32) -> f64 {
        let scale = 2f64.powf(f64::from(stops));
        let (clipped, n) = self.lit_luminances().fold((0u64, 0u64), |(c, n), y| {
            (c + u64::from(f64::from(y) * scale > 1.0), n + 1)
        });
        if n == 0 {
            0.0
        } else {
            clipped as f64 / n as f64
        }
    }

    fn lit_luminances(&self) -> impl Iterator<Item = f32> + '_ {
        self.pixels
            .iter()
            .map(|p| crate::scene::luminance(glam::Vec3::from_array(*p)))
            .filter(|y| y.is_finite() && *y > 0.0)
    }

    /// Writes an 8-bit sRGB PNG of the image times 2^exposure (clamped), atomically.
    pub fn write_png(&self, path: &Path, exposure: f32) -> Result<(), OutputError> {
        let scale = 2f32.powf(exposure);
        let img = image::RgbImage::from_fn(self.width, self.height, |x, y| {
            let p = self.get(x, y);
            image::Rgb(p.map(|c| encode_srgb(c * scale)))
        });
        write_png_image(path, &img)
    }

    /// The text attributes of an EXR file's header (what [`Self::write_exr_with_metadata`]
    /// wrote).
    pub fn read_exr_metadata(path: &Path) -> Result<Vec<(String, String)>, OutputError> {
        let meta =
            exr::meta::MetaData::read_from_file(path, false).map_err(|e| OutputError::Read {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        let mut out = Vec::new();
        for header in &meta.headers {
            let shared = header.shared_attributes.other.iter();
            for (k, v) in shared.chain(header.own_attributes.other.iter()) {
                if let exr::meta::attribute::AttributeValue::Text(t) = v {
                    out.push((k.to_string(), t.to_string()));
                }
            }
        }
        out.sort();
        Ok(out)
    }

    /// Reads an image by its extension: `.exr` (linear) or `.png` (sRGB, decoded to
    /// linear).
    pub fn read(path: &Path) -> Result<Self, OutputError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        match ext.as_deref() {
            Some("exr") => Self::read_exr(path),
            Some("png") => Self::read_png(path),
            _ => Err(OutputError::Read {
                path: path.to_path_buf(),
                message: "unknown extension: images are .exr (linear) or .png (sRGB)".into(),
            }),
        }
    }

    /// Reads a PNG (8 or 16 bits, any colour type) and decodes its sRGB values to linear.
    pub fn read_png(path: &Path) -> Result<Self, OutputError> {
        let fail = |message: String| OutputError::Read {
            path: path.to_path_buf(),
            message,
        };
        let img = image::ImageReader::open(path)
            .map_err(|e| fail(e.to_string()))?
            .with_guessed_format()
            .map_err(|e| fail(e.to_string()))?;
        if img.format() != Some(image::ImageFormat::Png) {
            return Err(fail("not a PNG file".into()));
        }
        let rgb = img.decode().map_err(|e| fail(e.to_string()))?.to_rgb32f();
        Ok(Image {
            width: rgb.width(),
            height: rgb.height(),
            pixels: rgb.pixels().map(|p| p.0.map(decode_srgb)).collect(),
        })
    }

    /// Reads the RGB channels of an EXR file (for comparisons with references).
    pub fn read_exr(path: &Path) -> Result<Self, OutputError> {
        let image = exr::prelude::read_first_rgba_layer_from_file(
            path,
            |resolution: exr::prelude::Vec2<usize>, _| {
                let w = resolution.width();
                let h = resolution.height();
                (w, Image::new(w as u32, h as u32))
            },
            |(w, img): &mut (usize, Image),
             pos: exr::prelude::Vec2<usize>,
             (r, g, b, _a): (f32, f32, f32, f32)| {
                img.pixels[pos.y() * *w + pos.x()] = [r, g, b];
            },
        )
        .map_err(|e| OutputError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(image.layer_data.channel_data.pixels.1)
    }
}

/// How a PNG preview maps linear radiance to display values: the image times 2^stops,
/// clamped to [0, 1] and sRGB-encoded ([`Image::write_png`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exposure {
    /// A fixed exposure in stops; 0 by default.
    Stops(f32),
    /// Chosen per image by [`Image::auto_exposure`].
    Auto,
}

/// The exposures `Exposure::Stops` may hold: 2^100 already turns any radiance white or
/// black.
pub const MAX_EXPOSURE_STOPS: f32 = 100.0;

impl Default for Exposure {
    fn default() -> Self {
        Exposure::Stops(0.0)
    }
}

impl Exposure {
    /// The stops this exposure gives `image`.
    pub fn stops_for(self, image: &Image) -> f32 {
        match self {
            Exposure::Stops(s) => s,
            Exposure::Auto => image.auto_exposure(),
        }
    }
}

/// Linear to 8-bit sRGB; NaN maps to 0.
pub fn encode_srgb(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// sRGB-encoded [0, 1] to linear (the inverse of [`encode_srgb`] before quantization).
pub fn decode_srgb(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), OutputError> {
    let tmp = temporary_path(path);
    let fail = |message: String| OutputError::Write {
        path: path.to_path_buf(),
        message,
    };
    if let Err(e) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e.to_string())
    })
}

/// Writes `bytes` to `path` atomically (a temporary file in the same folder, synced to
/// disk, then renamed), so the file is whole or absent.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    use std::io::Write;
    write_atomically(path, |tmp| {
        let mut file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        file.write_all(bytes)
            .and_then(|()| file.sync_all())
            .map_err(|e| e.to_string())
    })
}

/// Writes a text file, atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    write_file(path, text.as_bytes())
}

/// Writes an 8-bit RGB image as a PNG, atomically.
pub fn write_png_image(path: &Path, img: &image::RgbImage) -> Result<(), OutputError> {
    write_encoded(path, |bytes| {
        img.write_to(bytes, image::ImageFormat::Png)
            .map_err(|e| e.to_string())
    })
}

/// Encodes a file in memory with `encode`, then writes it whole ([`write_file`]). The
/// encoders' own buffered file writers can drop the error of their last flush, which
/// left an empty PNG behind on a full disk.
pub(crate) fn write_encoded(
    path: &Path,
    encode: impl FnOnce(&mut std::io::Cursor<Vec<u8>>) -> Result<(), String>,
) -> Result<(), OutputError> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    encode(&mut bytes).map_err(|message| OutputError::Write {
        path: path.to_path_buf(),
        message,
    })?;
    write_file(path, bytes.get_ref())
}

/// Checks that `path` can be written (its folder exists and accepts a file) without
/// touching `path` itself: run before a render starts so no work is lost at the end.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    let fail = |message: String| OutputError::Write {
        path: path.to_path_buf(),
        message,
    };
    if path.is_dir() {
        return Err(fail("is a folder".into()));
    }
    let tmp = temporary_path(path);
    std::fs::write(&tmp, b"").map_err(|e| fail(e.to_string()))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(())
}

/// ε of the relative MSE, (a - b)^2 / (b^2 + ε): keeps dark pixels from dominating
/// (Rousselle, Knaus, Zwicker 2011 use 0.01).
pub const RELATIVE_MSE_EPSILON: f64 = 0.01;

/// Statistics of an image against a reference of the same or an integer-multiple size
/// (the reference is box-downsampled, which is exact for a box pixel filter). Per
/// channel R, G, B; a statistic that is undefined (a black reference) is `None`.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub mean: [f64; 3],
    pub reference_mean: [f64; 3],
    /// mean - reference mean.
    pub bias: [f64; 3],
    /// bias / reference mean; `None` where the reference mean is 0.
    pub relative_bias: [Option<f64>; 3],
    /// Root mean square error per channel.
    pub rmse_channels: [f64; 3],
    /// Root mean square error over all channels.
    pub rmse: f64,
    /// Mean of (a - b)^2 / (b^2 + [`RELATIVE_MSE_EPSILON`]).
    pub relative_mse: [f64; 3],
    /// Largest value of the reference, over all channels: the peak of the PSNR.
    pub peak: f64,
    /// 10 log10(peak^2 / MSE) in dB; `None` where the reference is black (peak 0),
    /// infinite where the images agree exactly.
    pub psnr: [Option<f64>; 3],
    /// How much the reference was downsampled (1: same size).
    pub downsampled: u32,
}

impl Image {
    /// Box-downsamples by an integer factor.
    pub fn downsample(&self, factor: u32) -> Image {
        let (w, h) = (self.width / factor, self.height / factor);
        let mut out = Image::new(w, h);
        let inv = 1.0 / (factor * factor) as f64;
        for y in 0..h {
            for x in 0..w {
                let mut s = [0.0f64; 3];
                for dy in 0..factor {
                    for dx in 0..factor {
                        let p = self.get(x * factor + dx, y * factor + dy);
                        for c in 0..3 {
                            s[c] += p[c] as f64;
                        }
                    }
                }
                out.pixels[(y * w + x) as usize] = s.map(|v| (v * inv) as f32);
            }
        }
        out
    }

    /// `reference` at this image's size (box-downsampled if an integer multiple
    /// larger) and the factor, or `None` if the sizes do not fit.
    pub fn aligned(&self, reference: &Image) -> Option<(Image, u32)> {
        if reference.width == self.width && reference.height == self.height {
            return Some((reference.clone(), 1));
        }
        if self.width == 0 || !reference.width.is_multiple_of(self.width) {
            return None;
        }
        let f = reference.width / self.width;
        (reference.height == self.height * f).then(|| (reference.downsample(f), f))
    }

    /// Compares with `reference`, downsampling it if it is an integer multiple larger.
    pub fn compare(&self, reference: &Image) -> Option<Comparison> {
        let (reference, downsampled) = self.aligned(reference)?;
        let n = self.pixels.len().max(1) as f64;
        let mean = self.mean();
        let reference_mean = reference.mean();
        let mut se = [0.0f64; 3];
        let mut rel = [0.0f64; 3];
        let mut peak = 0.0f64;
        for (a, b) in self.pixels.iter().zip(&reference.pixels) {
            for c in 0..3 {
                let (a, b) = (a[c] as f64, b[c] as f64);
                let d = a - b;
                se[c] += d * d;
                rel[c] += d * d / (b * b + RELATIVE_MSE_EPSILON);
                peak = peak.max(b);
            }
        }
        let mse = se.map(|v| v / n);
        let bias = [0, 1, 2].map(|c| mean[c] - reference_mean[c]);
        Some(Comparison {
            mean,
            reference_mean,
            bias,
            relative_bias: [0, 1, 2]
                .map(|c| (reference_mean[c] != 0.0).then(|| bias[c] / reference_mean[c])),
            rmse_channels: mse.map(f64::sqrt),
            rmse: (mse.iter().sum::<f64>() / 3.0).sqrt(),
            relative_mse: rel.map(|v| v / n),
            peak,
            psnr: mse.map(|m| {
                (peak > 0.0).then(|| {
                    if m > 0.0 {
                        10.0 * (peak * peak / m).log10()
                    } else {
                        f64::INFINITY
                    }
                })
            }),
            downsampled,
        })
    }

    /// A false-colour picture of the signed difference of the channel means, self minus
    /// `reference` (aligned as by [`Self::compare`]): white where equal, red where this
    /// image is brighter, blue where darker, at full colour from `scale` on, `scale` the
    /// 99th percentile of |difference| (so a few outliers do not wash it out). Linear
    /// values of the display colours, for [`Self::write_png`] at exposure 0.
    pub fn difference_image(&self, reference: &Image) -> Option<(Image, f64)> {
        let (reference, _) = self.aligned(reference)?;
        let d: Vec<f64> = self
            .pixels
            .iter()
            .zip(&reference.pixels)
            .map(|(a, b)| (0..3).map(|c| a[c] as f64 - b[c] as f64).sum::<f64>() / 3.0)
            .collect();
        let mut mags: Vec<f64> = d
            .iter()
            .map(|v| v.abs())
            .filter(|v| v.is_finite())
            .collect();
        mags.sort_by(f64::total_cmp);
        let scale = mags
            .get(((mags.len() as f64 * 0.99) as usize).min(mags.len().saturating_sub(1)))
            .copied()
            .filter(|&s| s > 0.0)
            .unwrap_or(1.0);
        let (white, red, blue) = ([1.0f32; 3], [0.85f32, 0.1, 0.1], [0.1f32, 0.25, 0.85]);
        let mut out = Image::new(self.width, self.height);
        for (p, v) in out.pixels.iter_mut().zip(&d) {
            let t = if v.is_finite() {
                (v / scale).clamp(-1.0, 1.0)
            } else {
                0.0
            } as f32;
            let to = if t >= 0.0 { red } else { blue };
            let t = t.abs();
            *p = [0, 1, 2].map(|c| decode_srgb(white[c] + (to[c] - white[c]) * t));
        }
        Some((out, scale))
    }
}

/// A bar chart: for each x, bars of each series drawn over one another (first series
/// behind), scaled to the largest value. Written as PNG or SVG, each with title, axis
/// labels, ticks and a legend.
pub struct BarChart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// (name, colour as RGB, values)
    pub series: Vec<(&'a str, [u8; 3], Vec<f64>)>,
}

impl BarChart<'_> {
    fn max(&self) -> f64 {
        self.series
            .iter()
            .flat_map(|s| s.2.iter().copied())
            .fold(0.0, f64::max)
            .max(1e-300)
    }

    fn bars(&self) -> usize {
        self.series
            .iter()
            .map(|s| s.2.len())
            .max()
            .unwrap_or(0)
            .max(1)
    }

    /// Writes the chart as an 8-bit PNG of `width` x `height` pixels with title, axis
    /// labels, ticks and a legend (an 8x8 bitmap font), atomically.
    pub fn write_png(&self, path: &Path, width: u32, height: u32) -> Result<(), OutputError> {
        let (ml, mr, mt, mb) = (78u32, 12u32, 34u32, 44u32);
        let black = image::Rgb([0, 0, 0]);
        let mut img = image::RgbImage::from_pixel(width, height, image::Rgb([255, 255, 255]));
        let pw = width.saturating_sub(ml + mr).max(1);
        let ph = height.saturating_sub(mt + mb).max(1);
        let max = self.max();
        let n = self.bars();
        for (_, colour, values) in &self.series {
            for (i, v) in values.iter().enumerate() {
                let x0 = ml + (i as u64 * pw as u64 / n as u64) as u32;
                let x1 = (ml + ((i as u64 + 1) * pw as u64 / n as u64) as u32).max(x0 + 1);
                let bh = ((v / max).clamp(0.0, 1.0) * ph as f64).round() as u32;
                for x in x0..x1.saturating_sub(u32::from(x1 - x0 > 2)) {
                    for y in (mt + ph - bh)..(mt + ph) {
                        put(&mut img, x as i64, y as i64, image::Rgb(*colour));
                    }
                }
            }
        }
        for x in ml..ml + pw {
            put(&mut img, x as i64, (mt + ph) as i64, black);
        }
        for y in mt..=mt + ph {
            put(&mut img, ml as i64, y as i64, black);
        }
        // Title: twice the size if it fits.
        let scale = if text_width(self.title, 2) <= width {
            2
        } else {
            1
        };
        let tx = (width as i64 - text_width(self.title, scale) as i64) / 2;
        draw_text(&mut img, tx.max(0), 6, self.title, scale, black);
        // y ticks at 0, 1/4, ..., max, labelled to the left of the axis.
        for k in 0..=4u32 {
            let y = (mt + ph) as i64 - (ph as i64 * k as i64) / 4;
            for x in ml as i64 - 4..ml as i64 {
                put(&mut img, x, y, black);
            }
            let label = short(max * k as f64 / 4.0);
            let x = ml as i64 - 6 - text_width(&label, 1) as i64;
            draw_text(&mut img, x, y - 4, &label, 1, black);
        }
        // x ticks at five bar indices, labelled below.
        for k in 0..=4u64 {
            let i = ((n as u64 - 1) * k + 2) / 4;
            let x = ml as i64 + ((2 * i + 1) * pw as u64 / (2 * n as u64)) as i64;
            for y in (mt + ph) as i64..(mt + ph) as i64 + 4 {
                put(&mut img, x, y, black);
            }
            let label = i.to_string();
            draw_text(
                &mut img,
                x - text_width(&label, 1) as i64 / 2,
                (mt + ph + 7) as i64,
                &label,
                1,
                black,
            );
        }
        let xl = ml as i64 + (pw as i64 - text_width(self.x_label, 1) as i64) / 2;
        draw_text(&mut img, xl, height as i64 - 14, self.x_label, 1, black);
        let yl = mt as i64 + (ph as i64 + text_width(self.y_label, 1) as i64) / 2;
        draw_text_up(&mut img, 6, yl, self.y_label, black);
        // Legend in the top right corner of the plot.
        let legend_w = self
            .series
            .iter()
            .map(|s| text_width(s.0, 1))
            .max()
            .unwrap_or(0)
            + 16;
        let lx = (ml + pw) as i64 - legend_w as i64 - 6;
        let lh = 12 * self.series.len() as i64 + 8;
        for y in mt as i64 + 2..mt as i64 + 2 + lh {
            for x in lx - 4..lx + legend_w as i64 + 2 {
                let edge = y == mt as i64 + 2
                    || y == mt as i64 + 1 + lh
                    || x == lx - 4
                    || x == lx + legend_w as i64 + 1;
                put(
                    &mut img,
                    x,
                    y,
                    if edge { black } else { image::Rgb([255; 3]) },
                );
            }
        }
        for (k, (name, colour, _)) in self.series.iter().enumerate() {
            let ly = mt as i64 + 6 + 12 * k as i64;
            for dy in 0..8 {
                for dx in 0..10 {
                    put(&mut img, lx + dx, ly + dy, image::Rgb(*colour));
                }
            }
            draw_text(&mut img, lx + 14, ly, name, 1, black);
        }
        write_png_image(path, &img)
    }

    /// Writes the chart as SVG with title, axis labels and a legend, atomically.
    pub fn write_svg(&self, path: &Path) -> Result<(), OutputError> {
        let (w, h, ml, mb, mt) = (800.0, 400.0, 70.0, 50.0, 40.0);
        let (pw, ph) = (w - ml - 20.0, h - mb - mt);
        let max = self.max();
        let n = self.bars() as f64;
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
            w / 2.0,
            xml(self.title)
        );
        for (name, c, values) in &self.series {
            for (i, v) in values.iter().enumerate() {
                let bh = (v / max).clamp(0.0, 1.0) * ph;
                s.push_str(&format!(
                    "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"rgb({},{},{})\"><title>{} {}: {}</title></rect>\n",
                    ml + i as f64 * pw / n,
                    mt + ph - bh,
                    (pw / n * 0.9).max(0.5),
                    bh,
                    c[0],
                    c[1],
                    c[2],
                    xml(name),
                    i,
                    v
                ));
            }
        }
        s.push_str(&format!(
            "<line x1=\"{ml}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n<line x1=\"{ml}\" y1=\"{mt}\" x2=\"{ml}\" y2=\"{}\" stroke=\"black\"/>\n",
            mt + ph,
            ml + pw,
            mt + ph,
            mt + ph
        ));
        for k in 0..=4 {
            let v = max * k as f64 / 4.0;
            let y = mt + ph - ph * k as f64 / 4.0;
            s.push_str(&format!(
                "<text x=\"{}\" y=\"{y:.1}\" text-anchor=\"end\">{}</text>\n",
                ml - 5.0,
                short(v)
            ));
        }
        for k in 0..=4 {
            let i = ((n - 1.0) * k as f64 / 4.0).round();
            let x = ml + (i + 0.5) * pw / n;
            s.push_str(&format!(
                "<text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{i}</text>\n",
                mt + ph + 15.0
            ));
        }
        s.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n<text x=\"15\" y=\"{}\" transform=\"rotate(-90 15 {})\" text-anchor=\"middle\">{}</text>\n",
            ml + pw / 2.0,
            h - 10.0,
            xml(self.x_label),
            mt + ph / 2.0,
            mt + ph / 2.0,
            xml(self.y_label)
        ));
        for (k, (name, c, _)) in self.series.iter().enumerate() {
            let y = mt + 15.0 * k as f64 + 5.0;
            s.push_str(&format!(
                "<rect x=\"{}\" y=\"{y}\" width=\"10\" height=\"10\" fill=\"rgb({},{},{})\"/><text x=\"{}\" y=\"{}\">{}</text>\n",
                ml + pw - 160.0,
                c[0],
                c[1],
                c[2],
                ml + pw - 145.0,
                y + 9.0,
                xml(name)
            ));
        }
        s.push_str("</svg>\n");
        write_text(path, &s)
    }
}

/// Sets a pixel, ignoring coordinates outside the image.
pub(crate) fn put(img: &mut image::RgbImage, x: i64, y: i64, c: image::Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

/// The 8x8 glyph of `ch` (font8x8's public-domain IBM-PC-style set; bit 0 of each row
/// byte is the leftmost pixel); '?' for what is not ASCII.
fn glyph(ch: char) -> [u8; 8] {
    let i = if ch.is_ascii() {
        ch as usize
    } else {
        '?' as usize
    };
    font8x8::legacy::BASIC_LEGACY[i]
}

/// Width in pixels of `text` drawn at `scale`.
pub(crate) fn text_width(text: &str, scale: u32) -> u32 {
    text.chars().count() as u32 * 8 * scale
}

/// Draws `text` left to right with its top-left corner at (x, y).
pub(crate) fn draw_text(
    img: &mut image::RgbImage,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    c: image::Rgb<u8>,
) {
    let s = scale as i64;
    for (k, ch) in text.chars().enumerate() {
        for (row, bits) in glyph(ch).iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for dy in 0..s {
                        for dx in 0..s {
                            let px = x + (k as i64 * 8 + col) * s + dx;
                            put(img, px, y + row as i64 * s + dy, c);
                        }
                    }
                }
            }
        }
    }
}

/// Draws `text` bottom to top (turned a quarter left), starting at (x, y) at its
/// bottom-left: a y-axis label.
pub(crate) fn draw_text_up(
    img: &mut image::RgbImage,
    x: i64,
    y: i64,
    text: &str,
    c: image::Rgb<u8>,
) {
    for (k, ch) in text.chars().enumerate() {
        for (row, bits) in glyph(ch).iter().enumerate() {
            for col in 0..8i64 {
                if bits & (1 << col) != 0 {
                    put(img, x + row as i64, y - (k as i64 * 8 + col), c);
                }
            }
        }
    }
}

pub(crate) fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn short(v: f64) -> String {
    if v >= 1e9 {
        format!("{:.1}G", v / 1e9)
    } else if v >= 1e6 {
        format!("{:.1}M", v / 1e6)
    } else if v >= 1e3 {
        format!("{:.1}k", v / 1e3)
    } else {
        format!("{v:.2}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(pixels: Vec<[f32; 3]>) -> Image {
        let width = pixels.len() as u32;
        Image {
            width,
            height: 1,
            pixels,
        }
    }

    fn grey(y: f32) -> [f32; 3] {
        [y; 3]
    }

    /// Relative error of the exposed log-average against middle grey.
    fn exposed_key(img: &Image, y: f32) -> f32 {
        y * 2f32.powf(img.auto_exposure()) / 0.18 - 1.0
    }

    #[test]
    fn auto_exposure_puts_the_log_average_at_middle_grey() {
        for y in [1e-6, 0.18, 1.0, 520.0, 3e7] {
            let img = image(vec![grey(y); 16]);
            assert!(exposed_key(&img, y).abs() < 1e-5, "{y}");
        }
        // The log-average of 2 and 8 is 4.
        let img = image(vec![grey(2.0), grey(8.0)]);
        assert!(exposed_key(&img, 4.0).abs() < 1e-5);
    }

    #[test]
    fn auto_exposure_leaves_out_black_and_non_finite_pixels() {
        let lit = image(vec![grey(300.0); 4]);
        let mut pixels = vec![grey(300.0); 4];
        pixels.extend([grey(0.0), grey(0.0), grey(f32::NAN), grey(f32::INFINITY)]);
        pixels.push([-1.0, -1.0, -1.0]);
        assert_eq!(image(pixels).auto_exposure(), lit.auto_exposure());
        assert_eq!(image(vec![grey(0.0); 4]).auto_exposure(), 0.0);
        assert_eq!(image(vec![grey(f32::NAN); 4]).auto_exposure(), 0.0);
        assert_eq!(image(Vec::new()).auto_exposure(), 0.0);
    }

    #[test]
    fn auto_exposure_stays_within_its_bounds() {
        // 1e-40 is subnormal: about 133 stops below middle grey.
        assert_eq!(image(vec![grey(1e-40)]).auto_exposure(), MAX_EXPOSURE_STOPS);
        assert_eq!(
            image(vec![grey(f32::MAX)]).auto_exposure(),
            -MAX_EXPOSURE_STOPS
        );
    }

    #[test]
    fn clipped_fraction_counts_lit_pixels_above_white() {
        let img = image(vec![grey(2.0), grey(0.5), grey(0.0), grey(0.0)]);
        assert_eq!(img.clipped_fraction(0.0), 0.5);
        assert_eq!(img.clipped_fraction(-2.0), 0.0);
        assert_eq!(img.clipped_fraction(2.0), 1.0);
        assert_eq!(image(vec![grey(0.0)]).clipped_fraction(0.0), 0.0);
    }

    #[test]
    fn a_fixed_exposure_is_its_stops() {
        let img = image(vec![grey(1000.0)]);
        assert_eq!(Exposure::Stops(-3.5).stops_for(&img), -3.5);
        assert_eq!(Exposure::Auto.stops_for(&img), img.auto_exposure());
    }
}
