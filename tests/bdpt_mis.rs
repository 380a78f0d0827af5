//! BDPT's MIS weights path by path (issue #11, pbrt-v4's debug check; docs/bdpt.md
//! "Checking the weights"): for a full path x_0 .. x_k, the weights that the kernels'
//! formulas give every strategy (s, t) with s + t = k + 1 that can make it sum to 1.
//!
//! `common::bdpt_mis` holds the CPU reference: the power heuristic written out from
//! explicit per-vertex area pdfs, and a port of the kernels' recursion (d_vcm, d_vc).

mod common;

use common::bdpt_mis::{light_pdf_areas, surface_vertex, FullPath, Pinhole};

/// splitmix64: a deterministic stream for the random paths.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random path of k segments in the Cornell box: x_0 uniform on the light, the
/// others uniform points on random triangles, each pair of neighbours on each other's
/// front side and x_{k-1} inside the image (visibility does not enter the weights).
fn random_path(scene: &pathregen::scene::Scene, rng: &mut Rng, k: usize) -> FullPath {
    let pdfs = light_pdf_areas(scene);
    let camera = Pinhole::of(&scene.camera, 1.0);
    let lights: Vec<usize> = scene.lights.iter().map(|l| l.triangle as usize).collect();
    let point = |rng: &mut Rng, index: usize| {
        let (u, v) = (rng.next(), rng.next());
        let su = u.sqrt();
        let b1 = su * (1.0 - v);
        let b2 = su * v;
        surface_vertex(scene, &pdfs, index, b1, b2)
    };
    'retry: loop {
        let light = lights[(rng.next() * lights.len() as f64) as usize % lights.len()];
        let mut vertices = vec![point(rng, light)];
        for i in 1..k {
            let mut tries = 0;
            loop {
                tries += 1;
                if tries > 1000 {
                    continue 'retry;
                }
                let index =
                    (rng.next() * scene.triangles.len() as f64) as usize % scene.triangles.len();
                if scene.materials[scene.triangles[index].material as usize]
                    .emission
                    .max_element()
                    > 0.0
                {
                    continue;
                }
                let v = point(rng, index);
                let prev = vertices[i - 1];
                let d = v.position - prev.position;
                if prev.geometric_normal.dot(d) <= 1e-3 * d.length()
                    || v.geometric_normal.dot(-d) <= 1e-3 * d.length()
                {
                    continue;
                }
                if i == k - 1 {
                    let c = camera.origin - v.position;
                    if !camera.sees(v.position) || v.geometric_normal.dot(c) <= 1e-3 * c.length() {
                        continue;
                    }
                }
                vertices.push(v);
                break;
            }
        }
        if k == 1 {
            let c = camera.origin - vertices[0].position;
            if !camera.sees(vertices[0].position) || vertices[0].geometric_normal.dot(c) <= 0.0 {
                continue 'retry;
            }
        }
        return FullPath { vertices, camera };
    }
}

/// On random paths of 1 to 8 segments: the explicit power heuristic's weights sum to 1,
/// and the kernels' recursive formulas (ported to f64) give the same weight for every
/// strategy.
#[test]
fn recursive_weights_equal_the_explicit_power_heuristic_and_sum_to_one() {
    let scene = pathregen::scene::cornell_box();
    let mut rng = Rng(11);
    let (mut paths, mut max_sum_error, mut max_mismatch) = (0, 0f64, 0f64);
    for k in 1..=8 {
        for _ in 0..500 {
            let path = random_path(&scene, &mut rng, k);
            let explicit = path.explicit_weights();
            let sum: f64 = explicit.iter().map(|w| w.1).sum();
            let recursive: Vec<f64> = explicit
                .iter()
                .map(|&(s, _)| path.recursive_weight(s))
                .collect();
            let recursive_sum: f64 = recursive.iter().sum();
            max_sum_error = max_sum_error
                .max((sum - 1.0).abs())
                .max((recursive_sum - 1.0).abs());
            for (&(s, w), r) in explicit.iter().zip(&recursive) {
                // Relative, or absolute for weights near 0.
                let mismatch = (w - r).abs() / w.max(1e-3);
                assert!(
                    mismatch <= 1e-9,
                    "k {k} s {s}: explicit {w:e}, recursive {r:e} ({path:?})"
                );
                max_mismatch = max_mismatch.max(mismatch);
            }
            assert!(
                (recursive_sum - 1.0).abs() <= 1e-9,
                "k {k}: recursive weights sum to {recursive_sum} ({recursive:?})"
            );
            paths += 1;
        }
    }
    println!(
        "{paths} paths: max |sum - 1| {max_sum_error:e}, max relative recursive vs explicit {max_mismatch:e}"
    );
}

/// The GPU's weights and contributions path by path: for each strategy (s, t) of path
/// lengths 2 to 5, the kernels record, per pixel sample, the path that strategy made
/// with the MIS weight and the weighted contribution they gave it
/// (`BdptDebug::record_paths`; one sample per pixel, so every contribution of the
/// strategy is recorded). From the path's vertices alone, in f64, the explicit power
/// heuristic must give the same weight, and f / p_{s,t} the same unweighted
/// contribution (float rounding aside: f32 positions, weights summed in f32).
fn check_gpu_weights(name: &str, scene: &pathregen::scene::Scene) {
    use pathregen::render::{BdptDebug, Mode, RenderSettings, Renderer};
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    let pdfs = light_pdf_areas(scene);
    let camera = Pinhole::of(&scene.camera, 1.0);
    let mut checked = 0;
    for k in 2u32..=5 {
        for s in 0..=k {
            let t = k + 1 - s;
            let settings = RenderSettings {
                mode: Mode::BdptNo,
                width: 32,
                height: 32,
                c: 1e-3,
                seed: 5 + k * 10 + s,
                bdpt_debug: Some(BdptDebug {
                    strategy: Some((s, t)),
                    record_paths: true,
                    ..Default::default()
                }),
                ..Default::default()
            };
            let mut session = renderer.session(&settings, &scene.camera).unwrap();
            session.run_until(1).unwrap();
            let records = session.bdpt_path_records().unwrap();
            let (mut signed, mut worst_weight, mut worst_contribution) = (0.0, 0f64, 0f64);
            for r in &records {
                assert_eq!((r.s, r.t, r.vertices.len()), (s, t, k as usize));
                let vertices = r
                    .vertices
                    .iter()
                    .map(|v| {
                        let [b1, b2] = v.barycentrics.map(f64::from);
                        surface_vertex(scene, &pdfs, v.triangle as usize, b1, b2)
                    })
                    .collect();
                let path = FullPath { vertices, camera };
                let explicit = path.explicit_weights()[s as usize].1;
                let gpu = r.weight as f64;
                assert!(
                    (gpu - explicit).abs() <= 2e-3 + 1e-2 * explicit,
                    "{name} ({s}, {t}): the kernel's weight {gpu} is not the power heuristic's \
                     {explicit} ({path:?})"
                );
                signed += gpu - explicit;
                worst_weight = worst_weight.max((gpu - explicit).abs());
                // The unweighted contribution, red channel, where the path carries light
                // and grazes no surface (there the kernels' offset ray origins change the
                // cosines, by up to a few percent at |cos| 1e-3).
                let cpu = path.contribution(s as usize).x;
                if gpu > 1e-3 && cpu > 0.0 && path.min_cos() > 0.02 {
                    let ratio = r.contribution[0] as f64 / gpu / cpu;
                    assert!(
                        (ratio - 1.0).abs() <= 1e-2,
                        "{name} ({s}, {t}): the kernel's contribution / weight is {ratio} times \
                         f / p ({path:?})"
                    );
                    worst_contribution = worst_contribution.max((ratio - 1.0).abs());
                }
            }
            let mean = signed / records.len().max(1) as f64;
            println!(
                "{name} ({s}, {t}): {} paths, weight gpu - explicit: mean {mean:+.1e}, worst \
                 {worst_weight:.1e}; contribution worst relative {worst_contribution:.1e}",
                records.len()
            );
            // Rounding is unbiased: no drift of the weights of many paths.
            assert!(
                mean.abs() <= 1e-4,
                "{name} ({s}, {t}): weights off by {mean} on average"
            );
            checked += records.len();
        }
    }
    assert!(checked > 2_000, "{name}: only {checked} paths recorded");
}

/// The Cornell box (one-sided Lambert).
#[test]
fn gpu_weights_and_contributions_match_the_cpu_reference_cornell_box() {
    check_gpu_weights("cornell-box", &pathregen::scene::cornell_box());
}

/// The cove study scene: a light hidden in a cove, most paths long and indirect.
#[test]
fn gpu_weights_and_contributions_match_the_cpu_reference_cove() {
    check_gpu_weights("cove", &common::study_scene("cove"));
}
