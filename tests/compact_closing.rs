//! PR's closing phase compacted (`RenderSettings::compact_closing`, §3.3): every few
//! bounces a closing dispatch queues its live paths densely for the next. A path's random
//! stream and its sample slot belong to its job, not its lane, so the image is the
//! uncompacted one to the bit; the closing phase's subgroups run with more of their lanes
//! busy.

mod common;

use pathregen::render::{Mode, RenderSettings, Renderer};

/// PR on the Cornell box at 32x32, 256 lanes (lavapipe would hold more at once than a
/// render this small needs), the closing phase compacted or not.
fn pr(seed: u32, compact: bool, profile: bool) -> RenderSettings {
    RenderSettings {
        mode: Mode::Pr,
        width: 32,
        height: 32,
        seed,
        tr: 30,
        lanes: Some(256),
        profile,
        compact_closing: Some(compact),
        ..Default::default()
    }
}

/// A bright Cornell box (ρS 0.8): long paths, lm 31 at the default c, so the closing phase
/// runs several compacted dispatches.
fn bright_box() -> pathregen::scene::Scene {
    let mut scene = pathregen::scene::cornell_box();
    scene.scale_reflectance((0.8 / scene.mean_reflectance()) as f32, 0.99);
    scene
}

#[test]
fn a_compacted_closing_phase_gives_the_same_image_to_the_bit() {
    let ctx = common::gpu();
    let scene = bright_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for seed in [1, 7] {
        let (a, sa) = renderer
            .render(&pr(seed, false, false), &scene.camera, 12)
            .unwrap();
        let (b, sb) = renderer
            .render(&pr(seed, true, false), &scene.camera, 12)
            .unwrap();
        common::assert_clean(&ctx);
        assert_eq!(sb.samples_per_pixel, 12);
        assert!(
            sb.dispatches > sa.dispatches,
            "compacting runs the closing phase as several dispatches: {} against {}",
            sb.dispatches,
            sa.dispatches
        );
        common::assert_same_samples(&format!("seed {seed}"), (&a, &sa), (&b, &sb));
    }
}

#[test]
fn compaction_keeps_more_of_the_closing_phase_s_lanes_busy() {
    let ctx = common::gpu();
    let scene = bright_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let closing = |compact: bool| {
        let mut session = renderer
            .session(&pr(3, compact, true), &scene.camera)
            .unwrap();
        session.run_pass(u32::MAX).unwrap();
        session.run_pass(u32::MAX).unwrap();
        let [active, total] = session.profile().phase_lanes[1];
        (active, total)
    };
    let (active_plain, total_plain) = closing(false);
    let (active_compact, total_compact) = closing(true);
    common::assert_clean(&ctx);
    // The same paths, but which of their bounces fall in the closing phase depends on
    // when each subgroup found the pool empty, which lavapipe's schedule decides: over
    // four seeds and two runs each, the busy lanes moved by up to 12%, and compaction
    // raised the utilization 1.43-1.75x.
    assert!(active_plain > 0 && total_compact > 0);
    let moved = active_compact as f64 / active_plain as f64;
    assert!(
        (0.75..1.33).contains(&moved),
        "busy closing lanes {active_compact} compacted against {active_plain}"
    );
    let (u_plain, u_compact) = (
        active_plain as f64 / total_plain as f64,
        active_compact as f64 / total_compact as f64,
    );
    assert!(
        u_compact > 1.25 * u_plain,
        "closing-phase utilization {u_compact:.3} compacted against {u_plain:.3}"
    );
}
