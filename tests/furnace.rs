//! White furnace: a closed box of uniform albedo rho and emission Le has radiance
//! Le / (1 - rho) everywhere; with the lm cut (lm segments) it is Le (1 - rho^lm)/(1 - rho).
//! Also: the energy the cut loses is about c, same seed gives the same image, no NaN.

mod common;

use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::load_gltf;

fn settings(mode: Mode, c: f64) -> RenderSettings {
    RenderSettings {
        mode,
        width: 8,
        height: 8,
        c,
        tr: 40,
        ..Default::default()
    }
}

fn expected(rho: f64, le: f64, lm: u32) -> f64 {
    le * (1.0 - rho.powi(lm as i32)) / (1.0 - rho)
}

#[test]
fn furnace_radiance_matches_le_over_one_minus_rho_with_the_cut() {
    let ctx = common::gpu();
    for rho in [0.3f32, 0.8, 0.95] {
        let scene = common::furnace(rho, 1.0);
        let renderer = Renderer::new(&ctx, &scene).unwrap();
        for (name, integrator) in common::integrators() {
            let s = common::with_integrator(&settings(Mode::No, 0.01), &integrator);
            let lm = renderer.cut_depth(s.c).unwrap().lm;
            let (_, channels, _) = common::render_batches(&renderer, &s, &scene.camera, 64, 4);
            let want = expected(rho as f64, 1.0, lm);
            for (c, (mean, err)) in channels.iter().enumerate() {
                let tol = 4.0 * err + 1e-3 * want;
                assert!(
                    (mean - want).abs() <= tol,
                    "rho {rho} {name} channel {c}: {mean:.5} vs {want:.5} (lm {lm}, tolerance {tol:.5}, stderr {err:.5})"
                );
                assert!(*err < 0.02 * want, "noise too large to test: stderr {err}");
            }
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn the_cut_loses_about_c_of_the_energy() {
    let ctx = common::gpu();
    let rho = 0.8f64;
    let scene = common::furnace(rho as f32, 1.0);
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let c = 0.05;
    let s = settings(Mode::No, c);
    let lm = renderer.cut_depth(c).unwrap().lm;
    let (_, channels, _) = common::render_batches(&renderer, &s, &scene.camera, 64, 4);
    let uncut = 1.0 / (1.0 - rho);
    let (mean, err) = channels[0];
    let lost = 1.0 - mean / uncut;
    // Analytically rho^lm of the energy is cut, which lies in (rho c, c].
    let predicted = rho.powi(lm as i32);
    assert!(
        predicted <= c && predicted > rho * c,
        "lm {lm}: rho^lm = {predicted}"
    );
    assert!(
        (lost - predicted).abs() <= 4.0 * err / uncut + 1e-3,
        "lost {lost:.4} of the energy, predicted {predicted:.4} (c = {c}, lm {lm}, stderr {:.4})",
        err / uncut
    );
    common::assert_clean(&ctx);
}

#[test]
fn same_seed_same_image_and_no_nan() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for (name, integrator) in common::integrators() {
        let base = RenderSettings {
            width: 24,
            height: 24,
            tr: 20,
            seed: 7,
            ..Default::default()
        };
        let s = common::with_integrator(&base, &integrator);
        let (a, sa) = renderer.render(&s, &scene.camera, 2).unwrap();
        let (b, _) = renderer.render(&s, &scene.camera, 2).unwrap();
        assert!(a.all_finite() && sa.nonfinite_paths == 0, "{name}");
        assert_eq!(a, b, "{name}: same seed gave different images");
        let other = RenderSettings { seed: 8, ..s };
        let (c, _) = renderer.render(&other, &scene.camera, 2).unwrap();
        assert_ne!(a, c, "{name}: a different seed gave the same image");
    }
    common::assert_clean(&ctx);
}

/// The sample pool makes PR's pixel estimate exact: the same samples as NO, whatever
/// the path lengths, so NO and PR give the same image bit for bit (same seed), and
/// the image does not depend on how samples are cut into passes or batches.
#[test]
fn pr_renders_exactly_the_samples_of_no() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let base = RenderSettings {
        width: 40,
        height: 24,
        tr: 30,
        seed: 3,
        ..Default::default()
    };
    let no = RenderSettings {
        mode: Mode::No,
        ..base.clone()
    };
    let (img_no, st_no) = renderer.render(&no, &scene.camera, 7).unwrap();
    for (tr, budget) in [(30, None), (5, Some(4096)), (300, Some(1 << 12))] {
        let pr = RenderSettings {
            mode: Mode::Pr,
            tr,
            dispatch_budget: budget,
            ..base.clone()
        };
        let (img_pr, st_pr) = renderer.render(&pr, &scene.camera, 7).unwrap();
        assert_eq!(st_pr.samples_per_pixel, 7);
        assert_eq!(st_pr.paths_completed, 40 * 24 * 7, "one path per sample");
        assert_eq!(st_no.paths_completed, st_pr.paths_completed);
        // The same paths: the same rays, and each path's segments are the rays it traced
        // (the megakernel sums its counts over a subgroup each bounce).
        for st in [&st_no, &st_pr] {
            assert_eq!(
                st.camera_rays, st.paths_completed,
                "Tr {tr}: a camera ray a path"
            );
            assert_eq!(
                st.path_segments,
                st.camera_rays + st.extension_rays,
                "Tr {tr}"
            );
        }
        assert_eq!(
            (st_pr.extension_rays, st_pr.shadow_rays),
            (st_no.extension_rays, st_no.shadow_rays),
            "Tr {tr}"
        );
        assert_eq!(img_no, img_pr, "Tr {tr}: PR and NO differ");
    }
    // Passes of 3 + 4 samples equal one of 7.
    let pr = RenderSettings {
        mode: Mode::Pr,
        ..base.clone()
    };
    let mut session = renderer.session(&pr, &scene.camera).unwrap();
    session.run_pass(3).unwrap();
    assert_eq!(session.samples_per_pixel(), 3);
    session.run_pass(4).unwrap();
    assert_eq!(session.samples_per_pixel(), 7);
    assert_eq!(session.image().unwrap(), img_no);
    common::assert_clean(&ctx);
}

/// As above, in the longest dispatches a render makes: a 4x4 image has few lanes, so
/// each takes many jobs and bounces a dispatch, and a scene of 100k triangles makes each
/// bounce's traversals long. On llvmpipe, where every loop of an invocation ends after
/// 65 535 iterations in all, dispatches of 2^20 lane-bounces cut traversals short and PR
/// came out 0.3% off NO (Sibenik); the CPU cap on a dispatch's bounces keeps them whole.
#[test]
fn pr_renders_exactly_the_samples_of_no_in_long_dispatches() {
    let ctx = common::gpu();
    let scene = pathregen::scene::sphere_lattice(100_000);
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let base = RenderSettings {
        width: 4,
        height: 4,
        seed: 5,
        ..Default::default()
    };
    let spp = 2048;
    let no = RenderSettings {
        mode: Mode::No,
        ..base.clone()
    };
    let (img_no, _) = renderer.render(&no, &scene.camera, spp).unwrap();
    let pr = RenderSettings {
        mode: Mode::Pr,
        ..base.clone()
    };
    let (img_pr, st) = renderer.render(&pr, &scene.camera, spp).unwrap();
    assert_eq!(st.paths_completed, 16 * spp as u64);
    assert_eq!(img_no, img_pr, "PR and NO differ in long dispatches");
    common::assert_clean(&ctx);
}

/// The furnace of scenes/furnace-box.gltf (albedo 0.8, emission 1, radiance
/// 5 (1 - 0.8^lm) = 4.954 at c = 0.01) at few samples per pixel, where the per-lane
/// ratio estimator was biased by +3% to +17%: within noise at spp 1, 2 and 16, Tr 10
/// and 100, for every integrator but primary reuse (its own test bounds its bias).
#[test]
fn the_furnace_box_is_unbiased_at_any_spp() {
    let ctx = common::gpu();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/furnace-box.gltf");
    let scene = load_gltf(&path).unwrap();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for (name, integrator) in common::integrators() {
        if integrator.reuse_primary {
            continue;
        }
        for tr in [10, 100] {
            for spp in [1, 2, 16] {
                let base = RenderSettings {
                    width: 32,
                    height: 32,
                    tr,
                    c: 0.01,
                    ..Default::default()
                };
                let s = common::with_integrator(&base, &integrator);
                let lm = renderer.cut_depth(s.c).unwrap().lm;
                let want = expected(0.8, 1.0, lm);
                let k = 64 / spp;
                let (_, channels, _) = common::render_batches(&renderer, &s, &scene.camera, spp, k);
                let (mean, err) = channels[0];
                assert!(
                    (mean - want).abs() <= 4.0 * err + 1e-4 * want,
                    "{name} Tr {tr} spp {spp}: {mean:.4} vs {want:.4} ({:+.2}%, stderr {:.2}%)",
                    100.0 * (mean / want - 1.0),
                    100.0 * err / want
                );
                assert!(err < 0.005 * want, "noise too large to test: {err}");
            }
        }
    }
    common::assert_clean(&ctx);
}
