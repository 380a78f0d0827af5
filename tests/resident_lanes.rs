//! PR where only the lanes the device runs at once start paths
//! (`RenderSettings::resident_lanes`, dispatch_flag::RESIDENT_LANES). Each job's random
//! stream depends on its pixel and sample alone, and the film sums the sample slots in
//! sample order, so the image is PR's to the bit whichever lanes ran which jobs; the
//! subgroups that began after another had left the first dispatch stay idle.

mod common;

use pathregen::render::{Mode, RenderSettings, Renderer};

#[test]
fn only_resident_lanes_start_paths_and_the_image_is_pr_s_to_the_bit() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    // A pool of many jobs a lane (Tr 1000), so that a late lane, were it to draw from
    // the pool, would find jobs in it.
    let lanes = 256u32;
    let every_lane = RenderSettings {
        mode: Mode::Pr,
        width: 32,
        height: 32,
        seed: 3,
        tr: 1000,
        lanes: Some(lanes as u64),
        resident_lanes: Some(false),
        ..Default::default()
    };
    let resident = RenderSettings {
        resident_lanes: Some(true),
        ..every_lane.clone()
    };
    let (a, sa) = renderer.render(&every_lane, &scene.camera, 24).unwrap();
    let (b, sb) = renderer.render(&resident, &scene.camera, 24).unwrap();
    common::assert_clean(&ctx);
    assert_eq!(sa.resident_lanes, None, "every lane: nothing measured");
    // lavapipe runs a dispatch's workgroups a few at a time, each to its end: most of
    // its subgroups begin after one has left.
    let r = sb
        .resident_lanes
        .expect("some lanes were late, so the rest were measured");
    assert!(r > 0 && r < lanes, "{r} resident lanes of {lanes}");
    assert_eq!(sb.samples_per_pixel, 24);
    assert_eq!(
        (
            sb.camera_rays,
            sb.extension_rays,
            sb.shadow_rays,
            sb.paths_completed,
            sb.path_segments
        ),
        (
            sa.camera_rays,
            sa.extension_rays,
            sa.shadow_rays,
            sa.paths_completed,
            sa.path_segments
        ),
        "rays and paths"
    );
    assert_eq!(
        sb.camera_rays,
        32 * 32 * 24,
        "one camera ray per pixel sample"
    );
    assert!(a.mean().iter().all(|&m| m > 0.0), "a black image");
    assert!(
        a.pixels == b.pixels,
        "the images differ: each sample must be the same whichever lane ran it"
    );
}
