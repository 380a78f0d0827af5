//! Parts of one frame rendered as sample ranges, for farms and several GPUs: an EXR
//! holding per pixel the mean radiance (R, G, B) and the number of samples (`samples`),
//! with the settings as text attributes. Parts that belong together merge exactly:
//! each pixel's mean is weighted by its sample count.
//!
//! Samples are seeded by (pixel, sample index, seed) only (`docs/estimator.md`), so the
//! merge of samples 0..a and a..b is the render of 0..b, to float rounding.

use crate::output::{write_encoded, Image};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Attribute holding a part's sample range, "A..B".
pub const RANGE_KEY: &str = "pathregen:samples";
/// Attributes that must agree between parts of one frame.
pub const IDENTITY_KEYS: &[&str] = &[
    "pathregen:scene",
    "pathregen:mode",
    "pathregen:c",
    "pathregen:tr",
    "pathregen:seed",
    "pathregen:resolution",
];

#[derive(Debug, thiserror::Error)]
pub enum PartError {
    #[error("{path}: cannot read the part: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: not a pathregen part: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("{path} does not belong with {first}: {message}")]
    Mismatch {
        path: PathBuf,
        first: PathBuf,
        message: String,
    },
    #[error("{0}")]
    Output(#[from] crate::output::OutputError),
    #[error("no parts to merge")]
    Empty,
}

/// One part: its attributes, sample range and pixels.
#[derive(Clone, Debug)]
pub struct Part {
    pub attributes: BTreeMap<String, String>,
    pub samples: (u32, u32),
    pub width: u32,
    pub height: u32,
    /// Mean radiance per pixel.
    pub mean: Vec<[f32; 3]>,
    /// Samples per pixel.
    pub count: Vec<f32>,
}

/// Parses "A..B" (A < B).
pub fn parse_range(s: &str) -> Option<(u32, u32)> {
    let (a, b) = s.split_once("..")?;
    let (a, b) = (a.trim().parse().ok()?, b.trim().parse().ok()?);
    (a < b).then_some((a, b))
}

/// Writes a part atomically: `sums` and `counts` per pixel (radiance sums and sample
/// numbers), `attributes` (without the range, which is added from `samples`).
pub fn write_part(
    path: &Path,
    width: u32,
    height: u32,
    sums: &[[f64; 3]],
    counts: &[f64],
    samples: (u32, u32),
    attributes: &[(String, String)],
) -> Result<(), PartError> {
    use exr::meta::attribute::{AttributeValue, Text};
    use exr::prelude::{Encoding, Layer, LayerAttributes, SpecificChannels, Vec2, WritableImage};
    let w = width as usize;
    let mut attrs = LayerAttributes::default();
    let range = format!("{}..{}", samples.0, samples.1);
    for (k, v) in attributes
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .chain([(RANGE_KEY, range.as_str())])
    {
        if let (Some(k), Some(v)) = (Text::new_or_none(k), Text::new_or_none(v)) {
            attrs.other.insert(k, AttributeValue::Text(v));
        }
    }
    let channels = SpecificChannels::build()
        .with_channel("R")
        .with_channel("G")
        .with_channel("B")
        .with_channel("samples")
        .with_pixel_fn(|pos: Vec2<usize>| {
            let i = pos.y() * w + pos.x();
            let n = counts[i];
            let m = |c: usize| {
                if n > 0.0 {
                    (sums[i][c] / n) as f32
                } else {
                    0.0
                }
            };
            (m(0), m(1), m(2), n as f32)
        });
    let layer = Layer::new(
        (w, height as usize),
        attrs,
        Encoding::FAST_LOSSLESS,
        channels,
    );
    let image = exr::prelude::Image::from_layer(layer);
    write_encoded(path, |bytes| {
        image.write().to_buffered(bytes).map_err(|e| e.to_string())
    })?;
    Ok(())
}

/// Parts are 64 Mpixel at most: larger headers are refused before any allocation.
const MAX_PIXELS: u64 = 1 << 26;

/// Reads and validates a part. A truncated or hostile file is an error naming it,
/// never a panic.
pub fn read_part(path: &Path) -> Result<Part, PartError> {
    let invalid = |message: String| PartError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| PartError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    read_part_bytes(&bytes).map_err(invalid)
}

/// [`read_part`] on bytes in memory (what the fuzz target drives).
pub fn read_part_bytes(bytes: &[u8]) -> Result<Part, String> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    // The size check reads the header alone, so a hostile size allocates nothing.
    let meta = catch(|| {
        exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
            .map_err(|e| e.to_string())
    })??;
    let [header] = meta.headers.as_slice() else {
        return Err(format!("{} layers, a part has one", meta.headers.len()));
    };
    let size = header.layer_size;
    if size.area() as u64 > MAX_PIXELS || size.width() == 0 || size.height() == 0 {
        return Err(format!(
            "{}x{} pixels is not a plausible part",
            size.width(),
            size.height()
        ));
    }
    let image = catch(|| {
        read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .map_err(|e| e.to_string())
    })??;
    let layer = &image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let mut attributes = BTreeMap::new();
    for (k, v) in image
        .attributes
        .other
        .iter()
        .chain(layer.attributes.other.iter())
    {
        if let exr::meta::attribute::AttributeValue::Text(t) = v {
            attributes.insert(k.to_string(), t.to_string());
        }
    }
    let range = attributes
        .get(RANGE_KEY)
        .ok_or_else(|| format!("no {RANGE_KEY} attribute (written by `render --sample-range`)"))?;
    let samples = parse_range(range).ok_or_else(|| format!("{RANGE_KEY} '{range}' is not A..B"))?;
    for key in IDENTITY_KEYS {
        if !attributes.contains_key(*key) {
            return Err(format!("no {key} attribute"));
        }
    }
    let channel = |name: &str| -> Result<Vec<f32>, String> {
        let c = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .ok_or_else(|| format!("no channel {name}"))?;
        let v: Vec<f32> = c.sample_data.values_as_f32().collect();
        if v.len() != w * h {
            return Err(format!(
                "channel {name} has {} samples for {w}x{h} pixels",
                v.len()
            ));
        }
        if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(format!("channel {name} holds {bad}"));
        }
        Ok(v)
    };
    let (r, g, b, n) = (
        channel("R")?,
        channel("G")?,
        channel("B")?,
        channel("samples")?,
    );
    if n.iter().any(|&c| c < 0.0 || c.fract() != 0.0) {
        return Err("sample counts must be whole numbers >= 0".into());
    }
    Ok(Part {
        attributes,
        samples,
        width: w as u32,
        height: h as u32,
        mean: (0..w * h).map(|i| [r[i], g[i], b[i]]).collect(),
        count: n,
    })
}

/// Runs `f`, turning a panic inside the EXR decoder into an error.
fn catch<T>(f: impl FnOnce() -> T + std::panic::UnwindSafe) -> Result<T, String> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let r =
        std::panic::catch_unwind(f).map_err(|_| "the EXR decoder failed on this file".to_string());
    std::panic::set_hook(hook);
    r
}

/// A merged frame.
pub struct Merged {
    /// Each pixel the count-weighted mean of the parts.
    pub image: Image,
    /// The sample range the parts tile.
    pub samples: (u32, u32),
    /// The parts' common attributes, the range and the number of parts.
    pub attributes: Vec<(String, String)>,
}

/// Merges parts of one frame: they must share scene, settings and resolution, and their
/// sample ranges must tile one range with no gap or overlap.
pub fn merge(parts: &[(PathBuf, Part)]) -> Result<Merged, PartError> {
    let (first_path, first) = parts.first().ok_or(PartError::Empty)?;
    let mismatch = |path: &Path, message: String| PartError::Mismatch {
        path: path.to_path_buf(),
        first: first_path.clone(),
        message,
    };
    for (path, p) in &parts[1..] {
        for key in IDENTITY_KEYS {
            let (a, b) = (first.attributes.get(*key), p.attributes.get(*key));
            if a != b {
                return Err(mismatch(
                    path,
                    format!("{key} is {} here, {} there", show(b), show(a)),
                ));
            }
        }
        if (p.width, p.height) != (first.width, first.height) {
            return Err(mismatch(
                path,
                format!(
                    "{}x{} against {}x{}",
                    p.width, p.height, first.width, first.height
                ),
            ));
        }
    }
    let mut order: Vec<&(PathBuf, Part)> = parts.iter().collect();
    order.sort_by_key(|(_, p)| p.samples);
    for w in order.windows(2) {
        let ((pa, a), (pb, b)) = (w[0], w[1]);
        if b.samples.0 < a.samples.1 {
            return Err(mismatch(
                pb,
                format!(
                    "samples {}..{} overlap {}..{} of {}",
                    b.samples.0,
                    b.samples.1,
                    a.samples.0,
                    a.samples.1,
                    pa.display()
                ),
            ));
        }
        if b.samples.0 > a.samples.1 {
            return Err(mismatch(
                pb,
                format!(
                    "samples {}..{} are missing between {} and this part",
                    a.samples.1,
                    b.samples.0,
                    pa.display()
                ),
            ));
        }
    }
    let range = (order[0].1.samples.0, order[order.len() - 1].1.samples.1);
    let n = (first.width * first.height) as usize;
    let mut sums = vec![[0f64; 3]; n];
    let mut counts = vec![0f64; n];
    for (_, p) in &order {
        for ((sum, count), (mean, &c)) in sums
            .iter_mut()
            .zip(counts.iter_mut())
            .zip(p.mean.iter().zip(&p.count))
        {
            for (s, m) in sum.iter_mut().zip(mean) {
                *s += *m as f64 * c as f64;
            }
            *count += c as f64;
        }
    }
    let mut image = Image::new(first.width, first.height);
    for (px, (s, c)) in image.pixels.iter_mut().zip(sums.iter().zip(&counts)) {
        if *c > 0.0 {
            *px = s.map(|v| (v / c) as f32);
        }
    }
    let mut attributes: Vec<(String, String)> = IDENTITY_KEYS
        .iter()
        .filter_map(|k| first.attributes.get(*k).map(|v| (k.to_string(), v.clone())))
        .collect();
    attributes.push((RANGE_KEY.to_string(), format!("{}..{}", range.0, range.1)));
    attributes.push(("pathregen:parts".to_string(), parts.len().to_string()));
    Ok(Merged {
        image,
        samples: range,
        attributes,
    })
}

fn show(v: Option<&String>) -> String {
    v.map_or("absent".into(), |v| format!("'{v}'"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse() {
        assert_eq!(parse_range("0..16"), Some((0, 16)));
        assert_eq!(parse_range("4..4"), None);
        assert_eq!(parse_range("a..b"), None);
        assert_eq!(parse_range("8"), None);
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        for bytes in [
            &b""[..],
            b"v/1\x01garbage",
            &[0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0, 0xff],
        ] {
            assert!(read_part_bytes(bytes).is_err());
        }
    }
}
