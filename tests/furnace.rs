//! White furnace: a closed box of uniform albedo rho and emission Le has radiance
//! Le / (1 - rho) everywhere; with the lm cut (lm segments) it is Le (1 - rho^lm)/(1 - rho).
//! Also: the energy the cut loses is about c, same seed gives the same image, no NaN.

mod common;

use pathregen::render::{Mode, RenderSettings, Renderer};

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
        for mode in [Mode::No, Mode::Pr] {
            let s = settings(mode, 0.01);
            let lm = renderer.cut_depth(s.c).unwrap().lm;
            let (_, channels, _) = common::render_batches(&renderer, &s, &scene.camera, 64, 4);
            let want = expected(rho as f64, 1.0, lm);
            for (c, (mean, err)) in channels.iter().enumerate() {
                let tol = 4.0 * err + 1e-3 * want;
                assert!(
                    (mean - want).abs() <= tol,
                    "rho {rho} {mode:?} channel {c}: {mean:.5} vs {want:.5} (lm {lm}, tolerance {tol:.5}, stderr {err:.5})"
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
    for mode in [Mode::No, Mode::Pr] {
        let s = RenderSettings {
            mode,
            width: 24,
            height: 24,
            tr: 20,
            seed: 7,
            ..Default::default()
        };
        let (a, _) = renderer.render(&s, &scene.camera, 2).unwrap();
        let (b, _) = renderer.render(&s, &scene.camera, 2).unwrap();
        assert!(a.all_finite());
        assert_eq!(a, b, "{mode:?}: same seed gave different images");
        let other = RenderSettings { seed: 8, ..s };
        let (c, _) = renderer.render(&other, &scene.camera, 2).unwrap();
        assert_ne!(a, c, "{mode:?}: a different seed gave the same image");
    }
    common::assert_clean(&ctx);
}
