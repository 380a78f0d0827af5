//! The glTF BSDF (glsl/bsdf.glsl) through the BSDF probe kernel, as pbrt-v4's and
//! Mitsuba's BSDF tests do: a chi-square goodness-of-fit test of `bsdf_sample` against
//! `bsdf_pdf`, the sampled pdf and weight against `bsdf_pdf` and `bsdf_eval_cos`, a
//! white furnace (the integral of f cos is at most 1, and 1 for a white smooth metal
//! or pane), reciprocity, and Lambert left exactly as it was.

mod common;

use pathregen::gpu::Context;
use pathregen::render::layout::{BsdfProbeParams, SENTINEL};
use pathregen::render::shared::{binding, bsdf_probe, WORKGROUP_SIZE};
use std::f64::consts::PI;

const WORDS: usize = bsdf_probe::WORDS as usize;

type Answer = [f32; WORDS];

/// Runs the probe: `dirs` empty samples `p.count` directions, else evaluates at `dirs`.
fn probe(ctx: &Context, mut p: BsdfProbeParams, dirs: &[[f32; 3]]) -> Vec<Answer> {
    if !dirs.is_empty() {
        p.mode = bsdf_probe::EVALUATE;
        p.count = dirs.len() as u32;
    } else {
        p.mode = bsdf_probe::SAMPLE;
    }
    let mut input: Vec<u32> = bytemuck::cast_slice(bytemuck::bytes_of(&p)).to_vec();
    input.extend_from_slice(bytemuck::cast_slice(dirs));
    input.extend_from_slice(&[0; 3]); // an empty direction array is still bound
    let probe_in = ctx.create_buffer_with("bsdf probe in", &input).unwrap();
    let n = p.count as usize;
    let probe_out = ctx
        .create_buffer("bsdf probe out", (n * WORDS * 4) as u64)
        .unwrap();
    ctx.fill_buffer(&probe_out, SENTINEL).unwrap();
    let kernel = pathregen::render::kernels::bsdf_probe(ctx).unwrap();
    let group = ctx
        .bind_group(
            &kernel,
            &[
                (binding::PROBE_IN, &probe_in),
                (binding::PROBE_OUT, &probe_out),
            ],
        )
        .unwrap();
    ctx.submit(|rec| {
        rec.dispatch(&kernel, &group, &[], (p.count).div_ceil(WORKGROUP_SIZE));
        Ok(())
    })
    .unwrap();
    let out: Vec<f32> = ctx.download(&probe_out).unwrap();
    out.chunks(WORDS)
        .map(|c| {
            let mut a = [0.0; WORDS];
            a.copy_from_slice(c);
            a
        })
        .collect()
}

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// An orthonormal frame (t, b) around unit n.
fn frame(n: V3) -> (V3, V3) {
    let helper = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let t = normalize(cross(helper, n));
    (t, cross(n, t))
}

fn f32x3(v: V3) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// A test surface: normal `n`, wo at `theta_o` degrees from it.
#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    base_color: V3,
    metallic: f32,
    roughness: f32,
    ior: f32,
    specular: f32,
    specular_color: V3,
    transmission: f32,
    theta_o: f64,
    normal: V3,
    /// Histogram around the transmitted direction -wo (else the mirror direction); for
    /// a solid, around the refracted direction (the mirror one under total internal
    /// reflection).
    transmit_axis: bool,
    /// `bsdf_probe::THIN_WALLED`, or a solid dielectric `ENTERING` (wo outside, in
    /// front of the normal) or `LEAVING` (wo inside).
    volume: u32,
}

const BASE: Case = Case {
    name: "",
    base_color: [0.8, 0.8, 0.8],
    metallic: 0.0,
    roughness: 0.5,
    ior: 1.5,
    specular: 1.0,
    specular_color: [1.0, 1.0, 1.0],
    transmission: 0.0,
    theta_o: 30.0,
    normal: [0.0, 0.0, 1.0],
    transmit_axis: false,
    volume: bsdf_probe::THIN_WALLED,
};

impl Case {
    fn wo(&self) -> V3 {
        let n = normalize(self.normal);
        let (t, _) = frame(n);
        let th = self.theta_o.to_radians();
        normalize([
            n[0] * th.cos() + t[0] * th.sin(),
            n[1] * th.cos() + t[1] * th.sin(),
            n[2] * th.cos() + t[2] * th.sin(),
        ])
    }

    fn params(&self, count: u32, seed: u32) -> BsdfProbeParams {
        BsdfProbeParams {
            base_color: f32x3(self.base_color),
            metallic: self.metallic,
            specular_color: f32x3(self.specular_color),
            roughness: self.roughness,
            normal: f32x3(normalize(self.normal)),
            ior: self.ior,
            wo: f32x3(self.wo()),
            specular: self.specular,
            transmission: self.transmission,
            mode: 0,
            count,
            seed,
            volume: self.volume,
            _pad: [0; 3],
        }
    }

    /// Indices of refraction in front of the normal (wo's side) and behind it: 1 and 1
    /// for thin-walled transmission.
    fn iors(&self) -> (f64, f64) {
        let ior = self.ior as f64;
        match self.volume {
            bsdf_probe::ENTERING => (1.0, ior),
            bsdf_probe::LEAVING => (ior, 1.0),
            _ => (1.0, 1.0),
        }
    }

    /// The ior on the side of `w`.
    fn ior_at(&self, w: V3) -> f64 {
        let (front, back) = self.iors();
        if dot(w, normalize(self.normal)) >= 0.0 {
            front
        } else {
            back
        }
    }

    /// The histogram's axis: the mirror direction of wo, or -wo (refracted for a solid).
    fn axis(&self) -> V3 {
        let wo = self.wo();
        let n = normalize(self.normal);
        if self.transmit_axis && self.volume != bsdf_probe::THIN_WALLED {
            let (front, back) = self.iors();
            let eta = back / front;
            let c = dot(wo, n);
            let sin2_t = (1.0 - c * c) / (eta * eta);
            if sin2_t < 1.0 {
                let k = c / eta - (1.0 - sin2_t).sqrt();
                return normalize([
                    -wo[0] / eta + k * n[0],
                    -wo[1] / eta + k * n[1],
                    -wo[2] / eta + k * n[2],
                ]);
            }
        } else if self.transmit_axis {
            return [-wo[0], -wo[1], -wo[2]];
        }
        let c = 2.0 * dot(wo, n);
        normalize([c * n[0] - wo[0], c * n[1] - wo[1], c * n[2] - wo[2]])
    }
}

/// The chi-square cases: dielectric, metal, mixtures and transmission, smooth to rough,
/// normal to grazing wo.
fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "dielectric r0.5",
            ..BASE
        },
        Case {
            name: "metal r0.5 60deg",
            base_color: [0.9, 0.6, 0.3],
            metallic: 1.0,
            theta_o: 60.0,
            ..BASE
        },
        Case {
            name: "metal r0.05 45deg",
            base_color: [0.95, 0.9, 0.8],
            metallic: 1.0,
            roughness: 0.05,
            theta_o: 45.0,
            ..BASE
        },
        Case {
            name: "dielectric r0.05 grazing 80deg",
            base_color: [0.5, 0.5, 0.5],
            roughness: 0.05,
            theta_o: 80.0,
            ..BASE
        },
        Case {
            name: "metal r0.3 grazing 85deg",
            metallic: 1.0,
            roughness: 0.3,
            theta_o: 85.0,
            ..BASE
        },
        Case {
            name: "half metal r0.2 tilted normal",
            base_color: [0.2, 0.7, 0.4],
            metallic: 0.5,
            roughness: 0.2,
            theta_o: 20.0,
            normal: [0.3, -0.5, 0.8],
            ..BASE
        },
        Case {
            name: "ior 2.5 specular colour r0.1 88deg",
            ior: 2.5,
            specular: 0.7,
            specular_color: [1.0, 0.5, 0.2],
            roughness: 0.1,
            theta_o: 88.0,
            ..BASE
        },
        Case {
            name: "rough glass r0.3 (thin) 40deg",
            base_color: [0.9, 0.9, 0.9],
            transmission: 1.0,
            roughness: 0.3,
            theta_o: 40.0,
            transmit_axis: true,
            ..BASE
        },
        Case {
            name: "transmission only r0.05 70deg",
            base_color: [0.9, 0.8, 0.7],
            transmission: 1.0,
            specular: 0.0,
            roughness: 0.05,
            theta_o: 70.0,
            transmit_axis: true,
            ..BASE
        },
        Case {
            name: "half transmission r0.6 ior 1.33",
            transmission: 0.5,
            roughness: 0.6,
            ior: 1.33,
            theta_o: 50.0,
            ..BASE
        },
        Case {
            name: "solid half transmission r0.4 entering tilted",
            transmission: 0.5,
            roughness: 0.4,
            theta_o: 40.0,
            normal: [0.3, -0.5, 0.8],
            transmit_axis: true,
            volume: bsdf_probe::ENTERING,
            ..BASE
        },
    ]
    .into_iter()
    .chain(solid_dielectric_cases())
    .collect()
}

/// The rough dielectric (KHR_materials_volume): entering and leaving, roughness 0.1 and
/// 0.5, ior 1.5 and 1.33, wo at 30 and 75 degrees (beyond the critical angle leaving).
fn solid_dielectric_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for (volume, side) in [
        (bsdf_probe::ENTERING, "entering"),
        (bsdf_probe::LEAVING, "leaving"),
    ] {
        for (roughness, r) in [(0.1, "r0.1"), (0.5, "r0.5")] {
            for (ior, i) in [(1.5, "ior 1.5"), (1.33, "ior 1.33")] {
                for (theta_o, t) in [(30.0, "30deg"), (75.0, "75deg")] {
                    let name = format!("solid glass {side} {r} {i} {t}");
                    cases.push(Case {
                        name: Box::leak(name.into_boxed_str()),
                        base_color: [1.0, 1.0, 1.0],
                        transmission: 1.0,
                        roughness,
                        ior,
                        theta_o,
                        transmit_axis: true,
                        volume,
                        ..BASE
                    });
                }
            }
        }
    }
    cases
}

// Histogram: x in [0, 1) with the angle from the axis theta = pi x^4 (bins crowd the
// axis, where narrow lobes are), phi in [0, 2 pi).
const NX: usize = 40;
const NPHI: usize = 64;
/// Midpoints per bin side for integrating the pdf.
const SUB: usize = 12;

fn bin_direction(axis: V3, x: f64, phi: f64) -> (V3, f64) {
    let (t, b) = frame(axis);
    let theta = PI * x.powi(4);
    let (st, ct) = theta.sin_cos();
    let d = [
        axis[0] * ct + st * (t[0] * phi.cos() + b[0] * phi.sin()),
        axis[1] * ct + st * (t[1] * phi.cos() + b[1] * phi.sin()),
        axis[2] * ct + st * (t[2] * phi.cos() + b[2] * phi.sin()),
    ];
    // Solid angle per dx dphi: sin(theta) dtheta/dx.
    (d, st * 4.0 * PI * x.powi(3))
}

fn bin_of(axis: V3, d: V3) -> usize {
    let (t, b) = frame(axis);
    // Unit in f64 first, and the angle by atan2: near the axis of a narrow lobe, acos
    // of a float direction's dot product loses the angle.
    let d = normalize(d);
    let theta = dot(cross(d, axis), cross(d, axis))
        .sqrt()
        .atan2(dot(d, axis));
    let x = (theta / PI).powf(0.25);
    let mut phi = dot(d, b).atan2(dot(d, t));
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let ix = ((x * NX as f64) as usize).min(NX - 1);
    let ip = ((phi / (2.0 * PI) * NPHI as f64) as usize).min(NPHI - 1);
    ix * NPHI + ip
}

/// Midpoints per bin side where a narrow lobe peaks inside a bin (a lobe away from the
/// histogram's axis, as the reflection of a rough solid dielectric about a refracted
/// axis), and the most bins so refined.
const SUB_FINE: usize = 64;
const MAX_FINE_BINS: usize = 256;

/// Probability of each bin under `bsdf_pdf` (midpoint rule, SUB x SUB per bin; bins
/// whose midpoints vary by more than a factor 4 about their mean again with SUB_FINE).
fn integrate_pdf(ctx: &Context, case: &Case) -> Vec<f64> {
    let axis = case.axis();
    let (dx, dphi) = (1.0 / NX as f64, 2.0 * PI / NPHI as f64);
    // pdf x Jacobian at sub x sub midpoints of each bin in `bins`.
    let sample = |bins: &[usize], sub: usize| -> Vec<f64> {
        if bins.is_empty() {
            return Vec::new();
        }
        let mut dirs = Vec::with_capacity(bins.len() * sub * sub);
        let mut jac = Vec::with_capacity(dirs.capacity());
        for &bin in bins {
            let (ix, ip) = (bin / NPHI, bin % NPHI);
            for sx in 0..sub {
                for sp in 0..sub {
                    let x = (ix as f64 + (sx as f64 + 0.5) / sub as f64) * dx;
                    let phi = (ip as f64 + (sp as f64 + 0.5) / sub as f64) * dphi;
                    let (d, j) = bin_direction(axis, x, phi);
                    dirs.push(f32x3(d));
                    jac.push(j);
                }
            }
        }
        let answers = probe(ctx, case.params(0, 0), &dirs);
        answers
            .iter()
            .zip(&jac)
            .map(|(a, j)| a[0] as f64 * j)
            .collect()
    };
    let all: Vec<usize> = (0..NX * NPHI).collect();
    let values = sample(&all, SUB);
    let cell = dx * dphi / (SUB * SUB) as f64;
    let mut bins = vec![0.0; NX * NPHI];
    let mut peaked = Vec::new();
    for (bin, v) in values.chunks(SUB * SUB).enumerate() {
        let sum: f64 = v.iter().sum();
        bins[bin] = sum * cell;
        let max = v.iter().cloned().fold(0.0, f64::max);
        if bins[bin] > 1e-5 && max > 4.0 * sum / (SUB * SUB) as f64 {
            peaked.push(bin);
        }
    }
    peaked.sort_by(|a, b| bins[*b].partial_cmp(&bins[*a]).unwrap());
    peaked.truncate(MAX_FINE_BINS);
    let fine = sample(&peaked, SUB_FINE);
    let fine_cell = dx * dphi / (SUB_FINE * SUB_FINE) as f64;
    for (&bin, v) in peaked.iter().zip(fine.chunks(SUB_FINE * SUB_FINE)) {
        bins[bin] = v.iter().sum::<f64>() * fine_cell;
    }
    bins
}

/// Q(a, x), the regularized upper incomplete gamma function (Numerical Recipes gammq).
fn gamma_q(a: f64, x: f64) -> f64 {
    fn ln_gamma(x: f64) -> f64 {
        let c = [
            76.18009172947146,
            -86.50532032941677,
            24.01409824083091,
            -1.231739572450155,
            0.1208650973866179e-2,
            -0.5395239384953e-5,
        ];
        let mut y = x;
        let tmp = x + 5.5;
        let tmp = tmp - (x + 0.5) * tmp.ln();
        let mut ser = 1.000000000190015;
        for cj in c {
            y += 1.0;
            ser += cj / y;
        }
        -tmp + (2.5066282746310005 * ser / x).ln()
    }
    if x < a + 1.0 {
        let (mut ap, mut sum) = (a, 1.0 / a);
        let mut del = sum;
        for _ in 0..10000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-14 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - ln_gamma(a)).exp()
    } else {
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / 1e-300;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < 1e-300 {
                d = 1e-300;
            }
            c = b + an / c;
            if c.abs() < 1e-300 {
                c = 1e-300;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-14 {
                break;
            }
        }
        (-x + a * x.ln() - ln_gamma(a)).exp() * h
    }
}

/// Pearson's chi-square of observed against expected counts, cells of expected < 5
/// merged into one (Mitsuba's chi2 test): (statistic, degrees of freedom, p-value).
fn chi_square(observed: &[f64], expected: &[f64]) -> (f64, usize, f64) {
    let (mut chi2, mut cells) = (0.0, 0usize);
    let (mut pooled_o, mut pooled_e) = (0.0, 0.0);
    for (&o, &e) in observed.iter().zip(expected) {
        if e < 5.0 {
            pooled_o += o;
            pooled_e += e;
            continue;
        }
        chi2 += (o - e) * (o - e) / e;
        cells += 1;
    }
    if pooled_e >= 5.0 {
        chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
        cells += 1;
    } else if pooled_o > 10.0 + 10.0 * pooled_e {
        // Samples where the pdf says there are almost none.
        chi2 += 1e9;
    }
    let dof = cells.saturating_sub(1).max(1);
    (chi2, dof, gamma_q(dof as f64 / 2.0, chi2 / 2.0))
}

#[test]
fn gamma_q_matches_known_values() {
    // Chi-square survival: dof 2 -> exp(-x/2); dof 10 at 18.307 -> 0.05.
    assert!((gamma_q(1.0, 3.0) - (-3.0f64).exp()).abs() < 1e-10);
    assert!((gamma_q(5.0, 18.307 / 2.0) - 0.05).abs() < 1e-4);
    assert!((gamma_q(50.0, 124.342 / 2.0) - 0.05).abs() < 1e-3);
}

const SAMPLES: u32 = 1 << 20;

#[test]
fn bsdf_sample_follows_bsdf_pdf_chi_square() {
    let ctx = common::gpu();
    let mut failures = Vec::new();
    for (k, case) in cases().iter().enumerate() {
        let samples = probe(&ctx, case.params(SAMPLES, 17 + k as u32), &[]);
        let axis = case.axis();
        let mut observed = vec![0.0; NX * NPHI + 1];
        let mut worst_pdf = 0.0f64;
        let mut worst_weight = 0.0f64;
        for a in &samples {
            let (pdf, delta) = (a[3], a[7]);
            assert_eq!(
                delta, 0.0,
                "{}: a delta sample at roughness {}",
                case.name, case.roughness
            );
            if pdf.is_nan() || pdf <= 0.0 {
                observed[NX * NPHI] += 1.0; // no direction: the failure cell
                continue;
            }
            let wi = [a[0] as f64, a[1] as f64, a[2] as f64];
            observed[bin_of(axis, wi)] += 1.0;
            // The sample's pdf is bsdf_pdf's, and its weight bsdf_eval_cos / pdf.
            worst_pdf = worst_pdf.max(((a[8] - pdf) / pdf).abs() as f64);
            for c in 0..3 {
                let w = a[9 + c] as f64 / pdf as f64;
                worst_weight = worst_weight.max((w - a[4 + c] as f64).abs() / w.abs().max(1e-3));
            }
        }
        assert!(
            worst_pdf < 1e-3,
            "{}: sample pdf vs bsdf_pdf off by {worst_pdf}",
            case.name
        );
        assert!(
            worst_weight < 1e-3,
            "{}: weight vs eval/pdf off by {worst_weight}",
            case.name
        );
        let probabilities = integrate_pdf(&ctx, case);
        let total: f64 = probabilities.iter().sum();
        let n = SAMPLES as f64;
        let mut expected: Vec<f64> = probabilities.iter().map(|p| p * n).collect();
        expected.push((1.0 - total).max(0.0) * n);
        let (chi2, dof, p) = chi_square(&observed, &expected);
        if std::env::var("BSDF_DEBUG").is_ok() {
            let mut worst: Vec<(f64, usize)> = observed
                .iter()
                .zip(&expected)
                .enumerate()
                .filter(|(_, (_, &e))| e >= 5.0)
                .map(|(i, (&o, &e))| ((o - e) * (o - e) / e, i))
                .collect();
            worst.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            for (c, i) in worst.iter().take(12) {
                eprintln!(
                    "  bin ix {} ip {}: observed {} expected {:.1} chi2 {c:.1}",
                    i / NPHI,
                    i % NPHI,
                    observed[*i],
                    expected[*i]
                );
            }
        }
        eprintln!(
            "{}: pdf integral {total:.5}, failures {}, chi2 {chi2:.1} dof {dof} p {p:.3e}",
            case.name,
            observed[NX * NPHI]
        );
        assert!(
            total <= 1.0 + 2e-3,
            "{}: pdf integrates to {total}",
            case.name
        );
        if p < 1e-4 {
            failures.push(format!(
                "{}: chi2 {chi2:.1}, dof {dof}, p {p:.2e}",
                case.name
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "chi-square rejects:\n{}",
        failures.join("\n")
    );
    common::assert_clean(&ctx);
}

/// Mean and standard error of the sampled f cos / pdf per channel: the directional
/// albedo, the integral of f cos over the sphere. For a solid dielectric, of the
/// energy: the radiance form's transmitted weight times (n_i / n_o)^2.
fn albedo(ctx: &Context, case: &Case, n: u32) -> [(f64, f64); 3] {
    let samples = probe(ctx, case.params(n, 5), &[]);
    let n_o = case.ior_at(case.wo());
    [0, 1, 2].map(|c| {
        let xs: Vec<f64> = samples
            .iter()
            .map(|a| {
                if a[3] > 0.0 {
                    let n_i = case.ior_at([a[0] as f64, a[1] as f64, a[2] as f64]);
                    a[4 + c] as f64 * (n_i / n_o).powi(2)
                } else {
                    0.0
                }
            })
            .collect();
        common::mean_and_error(&xs)
    })
}

#[test]
fn white_furnace_integral_of_f_cos_is_at_most_one() {
    let ctx = common::gpu();
    let white = [1.0, 1.0, 1.0];
    let mut furnace: Vec<Case> = cases()
        .into_iter()
        .map(|c| Case {
            base_color: white,
            specular_color: white,
            ..c
        })
        .collect();
    for r in [0.0, 0.01, 0.2, 1.0] {
        for theta_o in [0.0, 45.0, 85.0] {
            furnace.push(Case {
                name: "white",
                base_color: white,
                roughness: r,
                theta_o,
                ..BASE
            });
            furnace.push(Case {
                name: "white glass",
                base_color: white,
                roughness: r,
                transmission: 1.0,
                theta_o,
                ..BASE
            });
        }
    }
    for case in &furnace {
        let a = albedo(&ctx, case, 1 << 18);
        eprintln!(
            "{} r{} theta_o {}: directional albedo {:.4} {:.4} {:.4}",
            case.name, case.roughness, case.theta_o, a[0].0, a[1].0, a[2].0
        );
        // The glTF fresnel_mix weighs the diffuse base by 1 - F(V.H) with H between V
        // and each L, so at grazing wo, where the specular layer's F is large and the
        // diffuse H are not grazing, a dielectric with an opaque diffuse base reflects
        // more than it receives (measured 1.0004 at 45, 1.35 at 80 and 1.58 at 85 degrees for a
        // white smooth one): a property of the spec's approximation, kept. Everything
        // else conserves energy.
        let spec_gain = case.specular > 0.0
            && case.metallic < 1.0
            && case.transmission < 1.0
            && case.theta_o > 30.0;
        if spec_gain {
            continue;
        }
        for (c, (mean, err)) in a.iter().enumerate() {
            assert!(
                *mean <= 1.0 + 4.0 * err + 1e-4,
                "{} r{} theta_o {}: channel {c} reflects {mean} +- {err} > 1",
                case.name,
                case.roughness,
                case.theta_o
            );
        }
    }
    // A white smooth metal (a perfect mirror, F = 1) and a white smooth pane with no
    // specular layer reflect or pass everything.
    for (name, case) in [
        (
            "mirror",
            Case {
                base_color: white,
                metallic: 1.0,
                roughness: 0.0,
                theta_o: 50.0,
                ..BASE
            },
        ),
        (
            "pane",
            Case {
                base_color: white,
                transmission: 1.0,
                specular: 0.0,
                roughness: 0.0,
                theta_o: 50.0,
                ..BASE
            },
        ),
        (
            "glass (reflected + passed)",
            Case {
                base_color: white,
                transmission: 1.0,
                roughness: 0.0,
                theta_o: 70.0,
                ..BASE
            },
        ),
        (
            "solid glass entering (reflected + refracted)",
            Case {
                base_color: white,
                transmission: 1.0,
                roughness: 0.0,
                theta_o: 70.0,
                volume: bsdf_probe::ENTERING,
                ..BASE
            },
        ),
        (
            "solid glass leaving (reflected + refracted)",
            Case {
                base_color: white,
                transmission: 1.0,
                roughness: 0.0,
                theta_o: 30.0,
                volume: bsdf_probe::LEAVING,
                ..BASE
            },
        ),
        (
            "solid glass leaving (total internal reflection)",
            Case {
                base_color: white,
                transmission: 1.0,
                roughness: 0.0,
                theta_o: 60.0,
                volume: bsdf_probe::LEAVING,
                ..BASE
            },
        ),
    ] {
        let samples = probe(&ctx, case.params(1 << 16, 9), &[]);
        assert!(
            samples.iter().all(|a| a[7] == 1.0),
            "{name}: roughness 0 must sample its delta lobes only"
        );
        for (c, (mean, err)) in albedo(&ctx, &case, 1 << 16).iter().enumerate() {
            assert!(
                (mean - 1.0).abs() <= 4.0 * err + 1e-5,
                "{name}: channel {c} albedo {mean} +- {err}, expected 1"
            );
        }
    }
    common::assert_clean(&ctx);
}

/// Uniform directions on the sphere (a fixed low-discrepancy-free hash: reproducible).
fn sphere_directions(n: usize) -> Vec<[f32; 3]> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let z = 2.0 * next() - 1.0;
            let phi = 2.0 * PI * next();
            let r = (1.0 - z * z).max(0.0).sqrt();
            f32x3([r * phi.cos(), r * phi.sin(), z])
        })
        .collect()
}

#[test]
fn bsdf_is_reciprocal_and_lambert_is_unchanged() {
    let ctx = common::gpu();
    let dirs = sphere_directions(4096);
    for case in cases() {
        let n = normalize(case.normal);
        let wo = case.wo();
        let answers = probe(&ctx, case.params(0, 0), &dirs);
        let mut nonzero = 0;
        for (d, a) in dirs.iter().zip(&answers) {
            let wi = [d[0] as f64, d[1] as f64, d[2] as f64];
            let (ci, co) = (dot(wi, n).abs(), dot(wo, n).abs());
            if ci < 1e-3 {
                continue;
            }
            // Solid dielectrics in radiance form: f(wo, wi) / n_o^2 = f(wi, wo) / n_i^2
            // (Veach 1997 eq. 5.14); 1 and 1 elsewhere.
            let (n_o, n_i) = (case.ior_at(wo), case.ior_at(wi));
            for c in 0..3 {
                // f(wo, wi) = eval(wo, wi) / |cos_i| = eval(wi, wo) / |cos_o|.
                let f = a[1 + c] as f64 / ci / (n_o * n_o);
                let g = a[5 + c] as f64 / co / (n_i * n_i);
                assert!(
                    (f - g).abs() <= 2e-3 * f.abs().max(g.abs()) + 1e-6,
                    "{}: f(wo, wi) {f} != f(wi, wo) {g} at wi {wi:?}",
                    case.name
                );
                nonzero += (f > 0.0) as usize;
            }
            assert!(a[0] >= 0.0 && a[4] >= 0.0, "{}: negative pdf", case.name);
        }
        assert!(
            nonzero > 100,
            "{}: the BSDF is zero almost everywhere",
            case.name
        );
    }
    // metallic 0, specular 0, transmission 0: Lambert, base colour / pi, sampled by
    // cos / pi with weight the albedo, whatever the roughness and ior.
    let lambert = Case {
        name: "lambert",
        base_color: [0.7, 0.2, 0.05],
        specular: 0.0,
        roughness: 0.3,
        ior: 2.0,
        theta_o: 60.0,
        ..BASE
    };
    let n = normalize(lambert.normal);
    let answers = probe(&ctx, lambert.params(0, 0), &dirs);
    for (d, a) in dirs.iter().zip(&answers) {
        let ci = dot([d[0] as f64, d[1] as f64, d[2] as f64], n);
        let cos_i = ci as f32;
        let pdf = if cos_i > 0.0 {
            cos_i * std::f32::consts::FRAC_1_PI
        } else {
            0.0
        };
        assert!((a[0] - pdf).abs() <= 1e-6, "lambert pdf {} != {pdf}", a[0]);
        for c in 0..3 {
            let f = if cos_i > 0.0 {
                lambert.base_color[c] as f32 * (std::f32::consts::FRAC_1_PI * cos_i)
            } else {
                0.0
            };
            assert!(
                (a[1 + c] - f).abs() <= 1e-6,
                "lambert f cos {} != {f}",
                a[1 + c]
            );
        }
    }
    let samples = probe(&ctx, lambert.params(4096, 3), &[]);
    for a in &samples {
        assert_eq!(a[7], 0.0);
        if a[3] > 0.0 {
            for c in 0..3 {
                assert_eq!(
                    a[4 + c],
                    lambert.base_color[c] as f32,
                    "Lambert weight is the albedo"
                );
            }
        }
    }
    common::assert_clean(&ctx);
}

/// BSDF sampling reaches every direction that carries light: wherever
/// f(wo, wi) |cos| > 0 the pdf of sampling wi is > 0 (else path tracing, which finds
/// those directions by sampling alone where light sampling is blocked, loses their
/// light: inside a solid beyond the critical angle, where F(wo) = 1 but the diffuse
/// base's 1 - F, taken at the half vector, is not 0 for every wi). Every case of the
/// chi-square test, and partly transmissive solids, smooth and rough, seen from inside
/// at 75 degrees.
#[test]
fn the_pdf_is_positive_wherever_the_bsdf_is() {
    let ctx = common::gpu();
    let dirs = sphere_directions(4096);
    let mut all = cases();
    for roughness in [0.0, 0.3] {
        all.push(Case {
            name: if roughness == 0.0 {
                "partly transmissive smooth solid, leaving at 75deg"
            } else {
                "partly transmissive rough solid, leaving at 75deg"
            },
            base_color: [1.0, 1.0, 1.0],
            transmission: 0.6,
            roughness,
            theta_o: 75.0,
            transmit_axis: true,
            volume: bsdf_probe::LEAVING,
            ..BASE
        });
    }
    for case in all {
        let answers = probe(&ctx, case.params(0, 0), &dirs);
        let mut carrying = 0;
        for (d, a) in dirs.iter().zip(&answers) {
            let f = a[1].max(a[2]).max(a[3]);
            if f > 1e-6 {
                carrying += 1;
                assert!(
                    a[0] > 0.0,
                    "{}: f cos {f} but pdf 0 toward {d:?}",
                    case.name
                );
            }
        }
        assert!(carrying > 0, "{}: f is 0 everywhere", case.name);
    }
}
