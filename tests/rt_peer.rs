//! The driver-rt benchmark peer (`render::rt_peer`): on a device without the driver's
//! ray tracing (lavapipe) asking for it opens the device as before, says what is
//! missing, and gives no peer; on one with it (PATHREGEN_TEST_DEVICE naming a GPU that
//! offers VK_KHR_ray_tracing_pipeline) the peer traces the Cornell box's rays and
//! agrees with our traversal, validation clean.

mod common;

use glam::Vec3;
use pathregen::gpu::{Context, GpuOptions, RayTracingSupport};
use pathregen::render::layout::Ray;
use pathregen::render::{HitAgreement, Renderer, Repetition, RtPeer};
use pathregen::scene::{cornell_box, Lcg, SceneBvh};

fn gpu_with_ray_tracing() -> Context {
    Context::new(&GpuOptions {
        device: std::env::var("PATHREGEN_TEST_DEVICE").ok(),
        validation: Some(true),
        ray_tracing: true,
        ..Default::default()
    })
    .expect("cannot open a Vulkan device with validation; run scripts/install-deps.sh")
}

/// A pinhole grid from the scene's camera and random rays inside its bounds.
fn rays(scene: &pathregen::scene::Scene, side: usize) -> Vec<Ray> {
    let (f, r, u) = scene.camera.basis(1.0).unwrap();
    let mut out = Vec::new();
    for y in 0..side {
        for x in 0..side {
            let sx = (x as f32 + 0.5) / side as f32 * 2.0 - 1.0;
            let sy = 1.0 - (y as f32 + 0.5) / side as f32 * 2.0;
            out.push(Ray {
                origin: scene.camera.position.into(),
                tmin: 0.0,
                direction: (f + r * sx + u * sy).normalize().into(),
                tmax: f32::INFINITY,
            });
        }
    }
    let (lo, hi) = scene.bounds();
    let mut rng = Lcg(1);
    let mut next = || rng.next_f32();
    for _ in 0..side * side {
        let o = lo + (hi - lo) * Vec3::new(next(), next(), next());
        let z = 2.0 * next() - 1.0;
        let phi = std::f32::consts::TAU * next();
        let sr = (1.0 - z * z).max(0.0).sqrt();
        out.push(Ray {
            origin: o.into(),
            tmin: 0.0,
            direction: [sr * phi.cos(), sr * phi.sin(), z],
            tmax: f32::INFINITY,
        });
    }
    out
}

#[test]
fn the_driver_rt_peer_is_absent_where_not_offered_and_agrees_where_it_is() {
    let ctx = gpu_with_ray_tracing();
    let scene = cornell_box();
    let bvh = SceneBvh::build(&scene);
    let peer = RtPeer::new(&ctx, &bvh).unwrap();
    match ctx.ray_tracing_support() {
        RayTracingSupport::NotOffered { missing } => {
            assert!(peer.is_none());
            assert!(!missing.is_empty());
            eprintln!(
                "notice: {} offers no driver ray tracing (missing {missing}); \
                 the peer is absent, as it should be",
                ctx.info().name
            );
        }
        RayTracingSupport::Enabled => {
            let peer = peer.expect("ray tracing is enabled, so the peer exists");
            let build = peer.build();
            assert_eq!(build.triangles, scene.triangles.len());
            assert!(
                build.blas_bytes > 0 && build.blas_build_ms >= 0.0,
                "{build:?}"
            );
            let renderer = Renderer::with_bvh(&ctx, &scene, &bvh).unwrap();
            let rays = rays(&scene, 64);
            let (ours, _) = renderer.trace_rays(&rays, false).unwrap();
            let (theirs, times) = peer.trace(&rays, Repetition::cold(2)).unwrap();
            assert_eq!(times.ms.len(), 2);
            let a = HitAgreement::of(&ours, &theirs);
            assert_eq!(a.unwritten, 0, "{a:?}");
            assert!(a.both_hit > rays.len() / 2, "a weak test: {a:?}");
            assert!(a.hit_miss_fraction() >= 0.999, "{a:?}");
            assert!(a.same_triangle_fraction() >= 0.99, "{a:?}");
            assert!(a.same_distance_fraction() >= 0.99, "{a:?}");
        }
        RayTracingSupport::NotRequested => panic!("GpuOptions::ray_tracing was set"),
    }
    // The rest of the context works as ever.
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let (hits, _) = renderer.trace_rays(&rays(&scene, 8), false).unwrap();
    assert!(hits.iter().any(|h| h.triangle != u32::MAX));
    common::assert_clean(&ctx);
}

#[test]
fn without_asking_there_is_no_peer() {
    let ctx = common::gpu();
    assert_eq!(*ctx.ray_tracing_support(), RayTracingSupport::NotRequested);
    let bvh = SceneBvh::build(&cornell_box());
    assert!(RtPeer::new(&ctx, &bvh).unwrap().is_none());
    common::assert_clean(&ctx);
}
