//! The speed/accuracy study: error of a render against a reference, with the
//! reference's own noise taken out, and the time each setting needs to reach an error.
//!
//! A reference made of two independent halves `a` and `b` estimates its own noise: the
//! per-pixel variance of their mean is `(a - b)^2 / 4` in expectation. An unbiased
//! render `x` then has `E[(x - ref)^2] = MSE(x, truth) + var(ref)`, so subtracting the
//! reference's variance leaves the render's own error, however many samples either has.

use crate::output::Image;

/// A reference image and what is known of its own noise.
#[derive(Clone, Debug)]
pub struct Reference {
    pub image: Image,
    /// Per pixel and channel, the variance of `image` around the truth, when two
    /// halves were given.
    pub variance: Option<Vec<[f64; 3]>>,
    /// The reference's own mean squared error when only a figure is known (e.g. from
    /// its README); used when `variance` is absent.
    pub known_mse: f64,
}

impl Reference {
    /// One reference image whose own MSE is `known_mse` (0 if unknown).
    pub fn single(image: Image, known_mse: f64) -> Self {
        Self {
            image,
            variance: None,
            known_mse,
        }
    }

    /// The mean of two independent halves, with its per-pixel variance.
    pub fn from_halves(a: &Image, b: &Image) -> Option<Self> {
        if a.width != b.width || a.height != b.height {
            return None;
        }
        let mut image = Image::new(a.width, a.height);
        let mut variance = Vec::with_capacity(a.pixels.len());
        for ((m, pa), pb) in image.pixels.iter_mut().zip(&a.pixels).zip(&b.pixels) {
            let mut v = [0.0; 3];
            for c in 0..3 {
                m[c] = 0.5 * (pa[c] + pb[c]);
                let d = pa[c] as f64 - pb[c] as f64;
                v[c] = 0.25 * d * d;
            }
            variance.push(v);
        }
        Some(Self {
            image,
            variance: Some(variance),
            known_mse: 0.0,
        })
    }

    /// The reference at `width` x `height`: box-downsampled by an integer factor (exact
    /// for a box pixel filter); the variance of a mean of f² pixels is their mean / f².
    pub fn at_size(&self, width: u32, height: u32) -> Option<Self> {
        if self.image.width == width && self.image.height == height {
            return Some(self.clone());
        }
        if width == 0 || !self.image.width.is_multiple_of(width) {
            return None;
        }
        let f = self.image.width / width;
        if self.image.height != height * f {
            return None;
        }
        let variance = self.variance.as_ref().map(|var| {
            let mut out = vec![[0.0; 3]; (width * height) as usize];
            let inv = 1.0 / (f as f64 * f as f64);
            for y in 0..self.image.height {
                for x in 0..self.image.width {
                    let o = &mut out[((y / f) * width + x / f) as usize];
                    let v = var[(y * self.image.width + x) as usize];
                    for c in 0..3 {
                        o[c] += v[c] * inv * inv;
                    }
                }
            }
            out
        });
        Some(Self {
            image: self.image.downsample(f),
            variance,
            known_mse: self.known_mse / (f as f64 * f as f64),
        })
    }
}

/// Error of one image against a [`Reference`].
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ErrorMetrics {
    /// Root mean squared error over pixels and channels, reference noise removed.
    pub rmse: f64,
    /// Mean of (x - ref)^2 / (ref^2 + 0.01), reference noise removed.
    pub rel_mse: f64,
    /// mean(x) / mean(ref) - 1, per channel.
    pub bias: [f64; 3],
    /// RMSE over the pixels that do not see a light directly.
    pub rmse_without_lights: f64,
    /// RMSE before removing the reference's noise.
    pub rmse_raw: f64,
}

const REL_EPS: f64 = 0.01;

/// Measures `image` against `reference` (same size). `lights`, if given, marks the
/// pixels whose primary hit is an emitter, left out of `rmse_without_lights`.
pub fn measure(image: &Image, reference: &Reference, lights: Option<&[bool]>) -> ErrorMetrics {
    let r = &reference.image;
    assert_eq!((image.width, image.height), (r.width, r.height));
    let (mut se, mut rel, mut var_sum, mut var_rel) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut se_dark, mut var_dark, mut n_dark) = (0.0f64, 0.0f64, 0usize);
    let mut sums = [0.0f64; 3];
    let mut ref_sums = [0.0f64; 3];
    for (i, (x, y)) in image.pixels.iter().zip(&r.pixels).enumerate() {
        let lit = lights.is_some_and(|l| l[i]);
        for c in 0..3 {
            let (xv, yv) = (x[c] as f64, y[c] as f64);
            let d = xv - yv;
            let v = match &reference.variance {
                Some(var) => var[i][c],
                None => reference.known_mse,
            };
            se += d * d;
            var_sum += v;
            rel += d * d / (yv * yv + REL_EPS);
            var_rel += v / (yv * yv + REL_EPS);
            sums[c] += xv;
            ref_sums[c] += yv;
            if !lit {
                se_dark += d * d;
                var_dark += v;
            }
        }
        if !lit {
            n_dark += 3;
        }
    }
    let n = (3 * image.pixels.len()).max(1) as f64;
    ErrorMetrics {
        rmse: ((se - var_sum) / n).max(0.0).sqrt(),
        rel_mse: ((rel - var_rel) / n).max(0.0),
        bias: [0, 1, 2].map(|c| {
            if ref_sums[c] > 0.0 {
                sums[c] / ref_sums[c] - 1.0
            } else {
                0.0
            }
        }),
        rmse_without_lights: ((se_dark - var_dark) / n_dark.max(1) as f64)
            .max(0.0)
            .sqrt(),
        rmse_raw: (se / n).sqrt(),
    }
}

/// Time at which an error curve (time, error), in order of time, first reaches
/// `target`, interpolated on log-log axes; before its first point, extrapolated with
/// the Monte Carlo rate error ∝ 1/√t. `None` if it never gets there (a biased setting
/// can plateau above the target).
pub fn time_to_error(curve: &[(f64, f64)], target: f64) -> Option<f64> {
    let valid: Vec<(f64, f64)> = curve
        .iter()
        .copied()
        .filter(|&(t, e)| t > 0.0 && e > 0.0 && t.is_finite() && e.is_finite())
        .collect();
    let &(t0, e0) = valid.first()?;
    if e0 <= target {
        return Some(t0 * (e0 / target).powi(2));
    }
    for w in valid.windows(2) {
        let ((ta, ea), (tb, eb)) = (w[0], w[1]);
        if eb <= target {
            if ea <= eb {
                return Some(tb);
            }
            let s = (target.ln() - ea.ln()) / (eb.ln() - ea.ln());
            return Some((ta.ln() + s * (tb.ln() - ta.ln())).exp());
        }
    }
    None
}

/// Inverse efficiency of a curve: the median of RMSE² x time over its points from a
/// quarter of its last time on. For an unbiased estimator RMSE² falls as 1/t, so this
/// is the time it takes to reach an RMSE of 1 (divide by E² for an RMSE of E): a figure
/// of merit that does not hinge on where one noisy curve crosses a level.
pub fn time_mse_product(curve: &[(f64, f64)]) -> Option<f64> {
    let last = curve.last()?.0;
    let mut k: Vec<f64> = curve
        .iter()
        .filter(|&&(t, e)| t >= 0.25 * last && t > 0.0 && e.is_finite())
        .map(|&(t, e)| e * e * t)
        .collect();
    if k.is_empty() {
        return None;
    }
    k.sort_by(f64::total_cmp);
    Some(k[k.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(w: u32, h: u32, v: f32) -> Image {
        let mut img = Image::new(w, h);
        img.pixels.iter_mut().for_each(|p| *p = [v; 3]);
        img
    }

    #[test]
    fn the_reference_noise_is_removed() {
        // Halves 0.9 and 1.1 around a truth of 1: the mean is exact, and its estimated
        // variance (0.01) is subtracted from a render that is off by 0.1 everywhere.
        let r = Reference::from_halves(&constant(4, 4, 0.9), &constant(4, 4, 1.1)).unwrap();
        let m = measure(&constant(4, 4, 1.1), &r, None);
        assert!((m.rmse_raw - 0.1).abs() < 1e-6);
        assert!(m.rmse < 1e-3, "{}", m.rmse);
        assert!((m.bias[0] - 0.1).abs() < 1e-6);
    }

    #[test]
    fn light_pixels_are_left_out() {
        let r = Reference::single(constant(2, 1, 1.0), 0.0);
        let mut img = constant(2, 1, 1.0);
        img.pixels[0] = [3.0; 3];
        let m = measure(&img, &r, Some(&[true, false]));
        assert!(m.rmse > 1.0);
        assert_eq!(m.rmse_without_lights, 0.0);
    }

    #[test]
    fn downsampling_scales_the_variance() {
        let r = Reference::from_halves(&constant(4, 4, 0.9), &constant(4, 4, 1.1)).unwrap();
        let d = r.at_size(2, 2).unwrap();
        // A mean of 4 independent pixels has a quarter of their variance.
        assert!((d.variance.unwrap()[0][0] - 0.0025).abs() < 1e-7);
        assert!(r.at_size(3, 3).is_none());
    }

    #[test]
    fn time_to_error_interpolates_and_extrapolates() {
        let curve = [(1.0, 0.1), (4.0, 0.05), (16.0, 0.025)];
        assert!((time_to_error(&curve, 0.05).unwrap() - 4.0).abs() < 1e-9);
        assert!((time_to_error(&curve, 0.2).unwrap() - 0.25).abs() < 1e-9);
        let mid = time_to_error(&curve, 0.0707).unwrap();
        assert!((mid - 2.0).abs() < 0.01, "{mid}");
        assert_eq!(time_to_error(&curve, 0.01), None);
        // RMSE 0.1/sqrt(t): RMSE² t = 0.01 at every point.
        let k = time_mse_product(&curve).unwrap();
        assert!((k - 0.01).abs() < 1e-12, "{k}");
    }
}
