//! PR where only the lanes the device runs at once start paths
//! (`RenderSettings::resident_lanes`, dispatch_flag::RESIDENT_LANES). Each job's random
//! stream depends on its pixel and sample alone, and the film sums the sample slots in
//! sample order, so the image is PR's to the bit whichever lanes ran which jobs; the
//! subgroups that began after another had left the first dispatch stay idle.

mod common;

use pathregen::render::{Mode, RenderSettings, Renderer, ResidentLanes};

/// Lanes of every test's batches: lavapipe holds fewer at once.
const LANES: u32 = 256;

/// PR on the Cornell box at 32x32 with `LANES` lanes and the given lanes starting paths.
fn pr(seed: u32, tr: u32, resident_lanes: ResidentLanes) -> RenderSettings {
    RenderSettings {
        mode: Mode::Pr,
        width: 32,
        height: 32,
        seed,
        tr,
        lanes: Some(LANES as u64),
        resident_lanes: Some(resident_lanes),
        ..Default::default()
    }
}

#[test]
fn only_resident_lanes_start_paths_and_the_image_is_pr_s_to_the_bit() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let lanes = LANES;
    // A pool of many jobs a lane (Tr 1000), so that a late lane, were it to draw from
    // the pool, would find jobs in it.
    let every_lane = pr(3, 1000, ResidentLanes::Off);
    let resident = pr(3, 1000, ResidentLanes::EveryBatch);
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
        sb.camera_rays,
        32 * 32 * 24,
        "one camera ray per pixel sample"
    );
    common::assert_same_samples("resident lanes", (&a, &sa), (&b, &sb));
}

/// `FirstBatch`: the first batch measures the resident lanes, and later batches have
/// that many lanes (in whole workgroups). Batches of fewer lanes take other jobs in
/// other lanes, so the image is still PR's to the bit.
#[test]
fn later_batches_have_as_many_lanes_as_the_first_batch_found_resident() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let lanes = LANES;
    // Tr 12: a pass of about one sample per pixel, so the 8 samples take several batches.
    let every_lane = pr(5, 12, ResidentLanes::Off);
    let first_batch = pr(5, 12, ResidentLanes::FirstBatch);
    let (a, sa) = renderer.render(&every_lane, &scene.camera, 8).unwrap();
    let (b, sb) = renderer.render(&first_batch, &scene.camera, 8).unwrap();
    common::assert_clean(&ctx);
    assert!(
        sa.passes > 1 && sb.passes > 1,
        "{} and {} passes",
        sa.passes,
        sb.passes
    );
    assert_eq!(sa.lane_cap, lanes, "every lane: the lanes stay");
    let r = sb
        .resident_lanes
        .expect("some lanes of the first batch were late, so the rest were measured");
    assert!(r < lanes, "{r} resident lanes of {lanes}");
    let group = pathregen::render::shared::WORKGROUP_SIZE;
    assert!(
        sb.lane_cap < lanes && sb.lane_cap % group == 0 && sb.lane_cap >= r.min(group),
        "later batches: {} lanes, {r} resident",
        sb.lane_cap
    );
    assert_eq!(
        sb.camera_rays,
        32 * 32 * 8,
        "one camera ray per pixel sample"
    );
    common::assert_same_samples("later batches", (&a, &sa), (&b, &sb));
}

/// A renderer measures the resident lanes once per kernel: its later `FirstBatch`
/// sessions start with the lanes the first one found, with no short batch, and render
/// PR's image to the bit. A new renderer, or the profiled kernel, measures anew.
#[test]
fn later_sessions_of_a_renderer_start_with_the_lanes_it_measured() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let lanes = LANES;
    let every_lane = pr(9, 12, ResidentLanes::Off);
    let first_batch = pr(9, 12, ResidentLanes::FirstBatch);
    let (a, sa) = renderer.render(&every_lane, &scene.camera, 8).unwrap();
    let fresh = renderer.session(&first_batch, &scene.camera).unwrap();
    assert_eq!(fresh.stats().lane_cap, lanes, "nothing measured yet");
    drop(fresh);
    let (_, s1) = renderer.render(&first_batch, &scene.camera, 8).unwrap();
    let r = s1.resident_lanes.expect("the first batch measured");
    let later = s1.lane_cap;
    assert!(later < lanes, "{later} lanes after {r} resident of {lanes}");

    let mut second = renderer.session(&first_batch, &scene.camera).unwrap();
    assert_eq!(
        (second.stats().lane_cap, second.stats().resident_lanes),
        (later, Some(r)),
        "a later session starts with the measured lanes"
    );
    second.run_until(8).unwrap();
    let (b, sb) = (second.image().unwrap(), second.stats().clone());
    assert_eq!(sb.lane_cap, later);
    common::assert_same_samples("a later session", (&a, &sa), (&b, &sb));

    let profiled = RenderSettings {
        profile: true,
        ..first_batch.clone()
    };
    let s = renderer.session(&profiled, &scene.camera).unwrap();
    assert_eq!(
        s.stats().lane_cap,
        lanes,
        "the profiled kernel: not measured"
    );
    drop(s);
    let other = Renderer::new(&ctx, &scene).unwrap();
    let s = other.session(&first_batch, &scene.camera).unwrap();
    assert_eq!(s.stats().lane_cap, lanes, "a new renderer: not measured");
    drop(s);
    common::assert_clean(&ctx);
}
