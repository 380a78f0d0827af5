//! NO and PR renders of the Cornell box against Mitsuba 3's converged reference
//! (../shared/reference/cornell-box): per-channel mean bias within 1% and within 3 sigma
//! of its noise (sigma from independent renders), 16x16-block errors within the noise;
//! and NO against PR likewise. c is 1e-4 so the lm cut (below c) is far under the noise.
//!
//! PR (the default, restarts take the next sample of the pool) renders exactly the
//! samples NO does. PR reusing the primary hit (the paper's §3.2 variant, opt-in) weights
//! each primary sample by its number of paths, a bias measured at -0.1% to -0.4% on this
//! scene, concentrated at the light's edges (docs/estimator.md), below the noise of this
//! test; its 16x16 blocks get a 3% allowance for it.
//!
//! BDPT, with and without regeneration, against the same reference and against PR,
//! and BDPT against the Mitsuba references of the study scenes (scenes/study).

mod common;

use pathregen::output::Image;
use pathregen::render::{Mode, RenderSettings, Renderer};

const SIZE: u32 = 64; // the 256x256 reference box-filtered 4x4, exact for a box pixel filter

fn settings(mode: Mode) -> RenderSettings {
    RenderSettings {
        mode,
        width: SIZE,
        height: SIZE,
        c: 1e-4,
        tr: 30,
        ..Default::default()
    }
}

fn check_against(
    name: &str,
    mean_img: &Image,
    channels: &[(f64, f64); 3],
    images: &[Image],
    reference: &Image,
    three_sigma: bool,
) {
    let reference = reference.downsample(reference.width / mean_img.width);
    let ref_mean = reference.mean();
    for c in 0..3 {
        let (m, err) = channels[c];
        let bias = m - ref_mean[c];
        let rel = bias / ref_mean[c];
        println!(
            "{name} channel {c}: mean {m:.5}, reference {:.5}, bias {:+.3}% (sigma {:.3}%)",
            ref_mean[c],
            100.0 * rel,
            100.0 * err / ref_mean[c]
        );
        assert!(
            rel.abs() < 0.01 && (!three_sigma || bias.abs() < 3.0 * err.max(1e-4 * ref_mean[c])),
            "{name} channel {c}: mean {m:.5} vs reference {:.5} ({:+.3}%, 3 sigma = {:.3}%)",
            ref_mean[c],
            rel * 100.0,
            300.0 * err / ref_mean[c]
        );
        let max_noise = if three_sigma { 0.004 } else { 0.006 };
        assert!(
            err / ref_mean[c] < max_noise,
            "{name}: noise {:.3}% too large for a 1% test",
            100.0 * err / ref_mean[c]
        );
    }
    // 16x16-pixel blocks: the relative error of each block mean stays within 4 sigma of
    // that block's noise (from the spread of the independent renders) plus 1.5% (3% for
    // the primary-reuse weighting bias).
    let blocks_ref = common::block_means(&reference, 16);
    let blocks_mean = common::block_means(mean_img, 16);
    let per_image: Vec<Vec<[f64; 3]>> = images
        .iter()
        .map(|im| common::block_means(im, 16))
        .collect();
    for (i, (b, r)) in blocks_mean.iter().zip(&blocks_ref).enumerate() {
        for c in 0..3 {
            let xs: Vec<f64> = per_image.iter().map(|p| p[i][c]).collect();
            let (_, err) = common::mean_and_error(&xs);
            let allowance = if three_sigma { 0.015 } else { 0.03 };
            let tol = 4.0 * err + allowance * r[c];
            assert!(
                (b[c] - r[c]).abs() <= tol,
                "{name} block {i} channel {c}: {:.5} vs reference {:.5} (tolerance {tol:.5})",
                b[c],
                r[c]
            );
        }
    }
}

/// The Mitsuba reference of the built-in Cornell box (None, with the notice of
/// `common::shared`, where ../shared is missing).
fn cornell_reference() -> Option<Image> {
    let path = common::shared("reference/cornell-box/cornell-box-16k.exr")?;
    Some(Image::read_exr(&path).expect("reading the reference EXR"))
}

#[test]
fn no_and_pr_match_the_mitsuba_reference_and_each_other() {
    let Some(reference) = cornell_reference() else {
        return;
    };
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();

    let (no_img, no_ch, no_images) =
        common::render_batches(&renderer, &settings(Mode::No), &scene.camera, 96, 8);
    check_against("NO", &no_img, &no_ch, &no_images, &reference, true);
    let (pr_img, pr_ch, pr_images) =
        common::render_batches(&renderer, &settings(Mode::Pr), &scene.camera, 96, 8);
    check_against("PR", &pr_img, &pr_ch, &pr_images, &reference, true);
    // Paths that share a primary hit are correlated: at Tr 30 about 12 share one, so
    // 600 paths per pixel are some 50 pixel samples.
    let reuse = RenderSettings {
        tr: 30,
        reuse_primary: true,
        ..settings(Mode::Pr)
    };
    let (re_img, re_ch, re_images) =
        common::render_batches(&renderer, &reuse, &scene.camera, 600, 8);
    check_against(
        "PR (primary reuse)",
        &re_img,
        &re_ch,
        &re_images,
        &reference,
        false,
    );
    let ref_mean = reference.mean();
    for (c, (mean, err)) in re_ch.iter().enumerate() {
        let bias = mean - ref_mean[c];
        assert!(
            bias.abs() < 3.0 * err,
            "PR (primary reuse) channel {c}: bias {bias:.5} beyond 3 sigma ({:.5})",
            3.0 * err
        );
    }

    assert_means_agree("PR vs NO", &pr_ch, &no_ch);
    common::assert_clean(&ctx);
}

/// Channel means (mean, standard error) of two independent estimators agree within 3
/// sigma of their difference and 1%.
fn assert_means_agree(what: &str, a: &[(f64, f64)], b: &[(f64, f64)]) {
    for c in 0..3 {
        let d = a[c].0 - b[c].0;
        let err = (a[c].1.powi(2) + b[c].1.powi(2)).sqrt();
        assert!(
            d.abs() < 3.0 * err && (d / b[c].0).abs() < 0.01,
            "{what} channel {c}: {:.5} vs {:.5} (3 sigma {:.5})",
            a[c].0,
            b[c].0,
            3.0 * err
        );
    }
}

/// Both BDPT modes against the Mitsuba reference (mean bias, 16x16 blocks) and against
/// path tracing (NO), each within the noise of independent renders.
#[test]
fn bdpt_matches_the_mitsuba_reference_and_path_tracing() {
    let Some(reference) = cornell_reference() else {
        return;
    };
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let (_, pt_ch, _) =
        common::render_batches(&renderer, &settings(Mode::No), &scene.camera, 64, 8);
    for (name, mode) in [("BDPT NO", Mode::BdptNo), ("BDPT", Mode::Bdpt)] {
        let (img, ch, images) =
            common::render_batches(&renderer, &settings(mode), &scene.camera, 64, 8);
        check_against(name, &img, &ch, &images, &reference, true);
        assert_means_agree(&format!("{name} vs PT"), &ch, &pt_ch);
    }
    common::assert_clean(&ctx);
}

/// BDPT (with regeneration) against the Mitsuba references of the study scenes
/// (scenes/study/reference, the mean of two independent halves): a light in a ceiling,
/// a bright room of long paths, and the cove lit only indirectly, whose connections
/// cross narrow gaps (docs/bdpt.md). Mean bias within 3 sigma and 1%, 16x16 blocks
/// within the noise.
#[test]
fn bdpt_matches_the_study_scenes_mitsuba_references() {
    let ctx = common::gpu();
    let study = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/study");
    for (name, spp) in [("bright-room", 64), ("cove", 32), ("ceiling-lamp", 160)] {
        let scene = pathregen::scene::load_gltf(&study.join(format!("{name}.gltf"))).unwrap();
        assert!(
            scene.camera_from_scene,
            "{name}: the study scenes have a camera"
        );
        let halves = ["a", "b"].map(|h| {
            Image::read_exr(&study.join(format!("reference/{name}-{h}.exr")))
                .expect("reading a study reference")
        });
        let reference = pathregen::study::Reference::from_halves(&halves[0], &halves[1])
            .expect("the halves of a study reference have one size")
            .image;
        let renderer = Renderer::new(&ctx, &scene).unwrap();
        let settings = RenderSettings {
            width: 32,
            height: 32,
            ..settings(Mode::Bdpt)
        };
        let (img, ch, images) = common::render_batches(&renderer, &settings, &scene.camera, spp, 8);
        check_against(
            &format!("BDPT, {name}"),
            &img,
            &ch,
            &images,
            &reference,
            true,
        );
    }
    common::assert_clean(&ctx);
}
