//! The wavefront (Laine, Karras and Aila 2013) renders path tracing's estimator under
//! another schedule: each job's random stream is seeded by its pixel and sample alone
//! and consumed in the same order as in the megakernel, so PR (restarts from the pool)
//! and the wavefront give every pixel the same samples whichever slot and wave ran
//! them. Their ray counts agree exactly and their images to float rounding (the stage
//! kernels are compiled apart from the megakernel, so contraction may differ). The
//! generic tests (furnace, references, NaN, determinism) run it too, through
//! `common::integrators()`.

mod common;

use glam::Vec3;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::{Environment, Scene};

fn settings(mode: Mode) -> RenderSettings {
    RenderSettings {
        mode,
        width: 32,
        height: 32,
        c: 1e-4,
        seed: 7,
        ..Default::default()
    }
}

/// PR and the wavefront on `scene`: the same rays and paths, and every pixel within
/// 1e-4 relative (plus 1e-6 absolute) of the other.
fn wavefront_matches_pr(what: &str, scene: &Scene, spp: u32) {
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    let (pr, pr_stats) = renderer
        .render(&settings(Mode::Pr), &scene.camera, spp)
        .unwrap();
    let (wf, wf_stats) = renderer
        .render(&settings(Mode::Wavefront), &scene.camera, spp)
        .unwrap();
    common::assert_clean(&ctx);
    assert_eq!(wf_stats.samples_per_pixel, spp, "{what}: spp");
    assert_eq!(
        (
            wf_stats.camera_rays,
            wf_stats.extension_rays,
            wf_stats.shadow_rays,
            wf_stats.paths_completed,
            wf_stats.path_segments
        ),
        (
            pr_stats.camera_rays,
            pr_stats.extension_rays,
            pr_stats.shadow_rays,
            pr_stats.paths_completed,
            pr_stats.path_segments
        ),
        "{what}: rays and paths of the wavefront against PR"
    );
    assert!(pr.mean().iter().all(|&m| m > 0.0), "{what}: a black image");
    let worst = common::worst_pixel_difference(&wf, &pr);
    assert!(
        worst <= 1.0,
        "{what}: a pixel differs by {worst:.2}x the tolerance"
    );
}

#[test]
fn the_wavefront_renders_path_tracing_s_samples_on_the_cornell_box() {
    wavefront_matches_pr("Cornell box", &pathregen::scene::cornell_box(), 16);
}

/// Solid glass (delta refraction, Beer-Lambert inside: the medium rides in the path
/// flags through the queues) under a small light.
#[test]
fn the_wavefront_renders_path_tracing_s_samples_through_solid_glass() {
    wavefront_matches_pr("caustic", &common::study_scene("caustic"), 16);
}

/// NEE toward a constant environment (MIS-weighted, its shadow rays unbounded) and
/// escaped paths.
#[test]
fn the_wavefront_renders_path_tracing_s_samples_under_an_environment() {
    // The box open toward the camera's back, so the sky lights it.
    let mut scene = common::open_cornell_box();
    scene.set_environment(Some(Environment::Constant(Vec3::new(0.3, 0.4, 0.5))));
    wavefront_matches_pr("open box under a sky", &scene, 16);
}

/// Every stage's dispatch is sized by the GPU to its queue (indirect dispatch of the
/// ballot-compacted queue): past the 63-lane tail of each dispatch no lane idles. A
/// dispatch sized for all slots would leave most lanes idle once paths thin out. The
/// extend and shadow stages' persistent lanes count lanes tracing per traversal step:
/// they refill, so they idle only in each dispatch's tail, while its last rays finish.
/// On lavapipe that tail is 4-5% of their steps (shadow 94.9-95.3% over nine runs,
/// extend 95.5-95.8% over five, alike at b54f1c0 and after it), and which workgroup
/// claims which rays varies from run to run: a CI run fell to 94.9% against the 95% all
/// stages were held to. They are held to 90%, the others to 95%.
#[test]
fn every_stage_runs_only_as_many_lanes_as_its_queue_holds() {
    let scene = pathregen::scene::cornell_box();
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let s = RenderSettings {
        width: 64,
        height: 64,
        ..settings(Mode::Wavefront)
    };
    let (_, stats) = renderer.render(&s, &scene.camera, 8).unwrap();
    common::assert_clean(&ctx);
    assert!(stats.waves > 0);
    let stages = stats.stage_utilizations();
    assert_eq!(stages.len(), 5, "{stages:?}");
    for (name, u) in stages {
        let least = if name == "extend" || name == "shadow" {
            0.90
        } else {
            0.95
        };
        assert!(
            u > least && u <= 1.0,
            "{name}: {:.1}% of lanes active (at least {:.0}% expected)",
            100.0 * u,
            100.0 * least
        );
    }
}
