//! Difftest: the same rays through the GPU traversal (glsl/bvh.glsl) and through
//! obvhs's CPU traversal with the CPU twin of the triangle test (src/scene/bvh.rs), on
//! the Cornell box and on a generated scene of more than 100,000 triangles, coherent
//! and incoherent rays: same triangle (exact ties aside), t within 1e-4 relative. Nested
//! scenes whose traversal needs most of the default stack, and more, are checked against
//! every triangle.

mod common;

use glam::Vec3;
use pathregen::render::layout::Ray;
use pathregen::render::{Renderer, Repetition, TraceLaunch};
use pathregen::scene::{BvhBuild, Lcg, Material, Scene, SceneBvh, SceneTriangle};

/// A displaced grid (terrain) plus a cloud of small random triangles: > 100k triangles.
fn generated_scene() -> Scene {
    scene_of("generated", generated_triangles())
}

fn scene_of(name: &str, tris: Vec<[Vec3; 3]>) -> Scene {
    let triangles: Vec<SceneTriangle> = tris
        .into_iter()
        .map(|p| {
            let mut t = SceneTriangle {
                positions: p,
                normals: [Vec3::ZERO; 3],
                colors: [Vec3::ONE; 3],
                material: 0,
            };
            let n = t.geometric_normal();
            t.normals = [n; 3];
            t
        })
        .collect();
    Scene::new(
        name,
        triangles,
        vec![Material::diffuse("grey", Vec3::splat(0.5))],
        None,
    )
}

/// Clusters of 8 triangles at scales `size` * `ratio`^i about the origin, each beside the
/// next: a BVH as deep as there are scales, in which most nodes have two internal
/// children.
fn nested_clusters(scales: usize, ratio: f32, size: f32) -> Scene {
    let mut tris = Vec::new();
    let mut rng = Lcg(5);
    for i in 0..scales {
        let s = size * ratio.powi(i as i32);
        let angle = i as f32 * 2.4;
        let centre = Vec3::new(angle.cos(), 0.3 * angle.sin(), angle.sin()) * 0.6 * s;
        for _ in 0..8 {
            let c = centre + rng.unit_vector() * 0.08 * s;
            tris.push([
                c,
                c + rng.unit_vector() * 0.05 * s,
                c + rng.unit_vector() * 0.05 * s,
            ]);
        }
    }
    scene_of("nested clusters", tris)
}

fn generated_triangles() -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    let n = 200; // 2 * 200 * 200 = 80,000 grid triangles
    let h =
        |x: f32, z: f32| 0.3 * (3.0 * x).sin() * (2.0 * z).cos() + 0.1 * (11.0 * x + 7.0 * z).sin();
    for i in 0..n {
        for j in 0..n {
            let p = |a: usize, b: usize| {
                let x = a as f32 / n as f32 * 4.0 - 2.0;
                let z = b as f32 / n as f32 * 4.0 - 2.0;
                Vec3::new(x, h(x, z), z)
            };
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            for t in [[a, c, b], [a, d, c]] {
                tris.push(t);
            }
        }
    }
    let mut rng = Lcg(42);
    for _ in 0..30_000 {
        let centre = Vec3::new(
            rng.next_f32() * 4.0 - 2.0,
            rng.next_f32() * 1.5 + 0.2,
            rng.next_f32() * 4.0 - 2.0,
        );
        let s = 0.05;
        tris.push([
            centre,
            centre + rng.unit_vector() * s,
            centre + rng.unit_vector() * s,
        ]);
    }
    assert!(tris.len() >= 100_000);
    tris
}

fn rays_for(scene: &Scene, count: usize, seed: u64) -> (Vec<Ray>, Vec<Ray>) {
    let (lo, hi) = scene.bounds();
    let mut rng = Lcg(seed);
    // Coherent: a pinhole grid from the scene's camera.
    let cam = &scene.camera;
    let (f, r, u) = cam.basis(1.0).unwrap();
    let side = (count as f32).sqrt().ceil() as usize;
    let mut coherent = Vec::new();
    for y in 0..side {
        for x in 0..side {
            let sx = (x as f32 + 0.5) / side as f32 * 2.0 - 1.0;
            let sy = 1.0 - (y as f32 + 0.5) / side as f32 * 2.0;
            let d = (f + r * sx + u * sy).normalize();
            coherent.push(Ray {
                origin: cam.position.into(),
                tmin: 0.0,
                direction: d.into(),
                tmax: f32::INFINITY,
            });
        }
    }
    // Incoherent: random origins in the bounds, random directions; some axis-aligned
    // (exactly zero direction components).
    let mut incoherent = Vec::new();
    for i in 0..count {
        let o = lo + (hi - lo) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let mut d = rng.unit_vector();
        if i % 16 == 0 {
            d = [Vec3::X, -Vec3::Y, Vec3::Z, -Vec3::X][i / 16 % 4];
        }
        incoherent.push(Ray {
            origin: o.into(),
            tmin: 0.0,
            direction: d.into(),
            tmax: f32::INFINITY,
        });
    }
    (coherent, incoherent)
}

/// Hit for hit against obvhs, with the scene arrays read through storage buffers (as on
/// GPUs) and through texel buffers (as on llvmpipe), and with each traversal pass (one
/// triangle test a pass, as on GPUs; all of a node's, as on CPU devices).
fn difftest(scene: &Scene, count: usize) {
    difftest_built(scene, &SceneBvh::build(scene), count);
}

fn difftest_built(scene: &Scene, bvh: &SceneBvh, count: usize) {
    let (coherent, incoherent) = rays_for(scene, count, 7);
    for (texel_reads, if_if) in [(false, true), (true, false), (true, true)] {
        let ctx = common::gpu_with(Some(texel_reads), Some(if_if));
        assert_eq!(ctx.texel_reads(), texel_reads);
        assert_eq!(ctx.traversal_if_if(), if_if);
        let renderer = Renderer::with_bvh(&ctx, scene, bvh).unwrap();
        difftest_reads(scene, bvh, &renderer, &coherent, &incoherent);
        drop(renderer);
        common::assert_clean(&ctx);
    }
}

fn difftest_reads(
    scene: &Scene,
    bvh: &SceneBvh,
    renderer: &Renderer,
    coherent: &[Ray],
    incoherent: &[Ray],
) {
    for (kind, rays) in [("coherent", coherent), ("incoherent", incoherent)] {
        let (gpu, _) = renderer.trace_rays(rays, false).unwrap();
        let (gpu_any, _) = renderer.trace_rays(rays, true).unwrap();
        // Persistent lanes that take a new ray whenever theirs ends (trace_rays.comp's
        // REFILL): 96 lanes (two workgroups) for all the rays, so every lane refills
        // many times, at every step of a traversal. Each ray's traversal is the same
        // code in the same order, so its hit is the same to the bit.
        for any_hit in [false, true] {
            let (refilled, _) = renderer
                .trace_rays_repeated(
                    rays,
                    any_hit,
                    Repetition::cold(1),
                    TraceLaunch::Persistent { lanes: 96 },
                )
                .unwrap();
            let one_lane_per_ray = if any_hit { &gpu_any } else { &gpu };
            for (i, (a, b)) in refilled.iter().zip(one_lane_per_ray).enumerate() {
                assert!(
                    a.triangle == b.triangle && a.t.to_bits() == b.t.to_bits(),
                    "{kind} ray {i} (any hit {any_hit}): refilling lanes found {} at {}, one lane per ray {} at {}",
                    a.triangle, a.t, b.triangle, b.t
                );
            }
        }
        let mut hits = 0;
        let mut ties = 0;
        for (i, (r, g)) in rays.iter().zip(&gpu).enumerate() {
            let cpu = bvh.trace_closest(r.origin.into(), r.direction.into(), r.tmin, r.tmax);
            match cpu {
                None => assert_eq!(
                    g.triangle,
                    u32::MAX,
                    "{kind} ray {i}: GPU hit {} where the CPU missed",
                    g.triangle
                ),
                Some((t, tri)) => {
                    hits += 1;
                    assert_ne!(
                        g.triangle,
                        u32::MAX,
                        "{kind} ray {i}: GPU missed where the CPU hit {tri} at {t}"
                    );
                    assert!(
                        (g.t - t).abs() <= 1e-4 * t.abs().max(1e-30),
                        "{kind} ray {i}: t {} on the GPU, {t} on the CPU",
                        g.t
                    );
                    if g.triangle != tri {
                        // An exact tie: the GPU's triangle is hit at the same distance.
                        ties += 1;
                        let tri_pos = scene.triangles[g.triangle as usize].positions;
                        let w = pathregen::scene::bvh::WatertightRay::new(
                            r.origin.into(),
                            r.direction.into(),
                        );
                        let tg = pathregen::scene::bvh::intersect_triangle(
                            &w,
                            &tri_pos,
                            0.0,
                            f32::INFINITY,
                        );
                        assert_eq!(
                            tg,
                            Some(t),
                            "{kind} ray {i}: triangle {} vs {tri} is not a tie",
                            g.triangle
                        );
                    }
                }
            }
            let any = gpu_any[i].triangle != u32::MAX;
            assert_eq!(
                any,
                cpu.is_some(),
                "{kind} ray {i}: any-hit disagrees with closest hit"
            );
        }
        assert!(
            hits > rays.len() / 10,
            "{kind}: only {hits} of {} rays hit: a weak test",
            rays.len()
        );
        assert!(ties * 100 <= hits, "{kind}: {ties} ties in {hits} hits");
    }
}

#[test]
fn gpu_traversal_matches_obvhs_on_the_cornell_box() {
    difftest(&pathregen::scene::cornell_box(), 10_000);
}

/// A split build (BvhPreset::Slow) puts a triangle in several leaves, each bounding a
/// part of it: the kernels must still find its closest hits and map every reference
/// back to its triangle.
#[test]
fn gpu_traversal_matches_obvhs_on_a_bvh_with_split_triangles() {
    // Small triangles, and long slivers that a split build splits: the split is
    // judged against the mean triangle's bounds.
    let mut rng = Lcg(5);
    let mut tris = Vec::new();
    for _ in 0..20_000 {
        let c = rng.unit_vector() * rng.next_f32();
        tris.push([
            c,
            c + rng.unit_vector() * 0.08,
            c + rng.unit_vector() * 0.08,
        ]);
    }
    for _ in 0..40 {
        let (a, b) = (rng.unit_vector() * 0.9, rng.unit_vector() * 0.9);
        tris.push([a, b, b + rng.unit_vector() * 0.02]);
    }
    let scene = scene_of("slivers", tris);
    let bvh = SceneBvh::build_with(&scene, BvhBuild::SLOW);
    assert!(
        bvh.order.len() > scene.triangles.len(),
        "nothing was split: a weak test"
    );
    // Some of difftest's rays must end on a triangle with several references.
    let mut references = vec![0u32; scene.triangles.len()];
    for &t in &bvh.order {
        references[t as usize] += 1;
    }
    let (coherent, incoherent) = rays_for(&scene, 10_000, 7);
    let on_split = coherent
        .iter()
        .chain(&incoherent)
        .filter_map(|r| bvh.trace_closest(r.origin.into(), r.direction.into(), r.tmin, r.tmax))
        .filter(|&(_, t)| references[t as usize] > 1)
        .count();
    assert!(
        on_split >= 20,
        "{on_split} rays hit a split triangle: a weak test"
    );
    difftest_built(&scene, &bvh, 10_000);
}

#[test]
fn gpu_traversal_matches_obvhs_on_a_generated_scene_of_100k_triangles() {
    difftest(&generated_scene(), 12_000);
}

/// Rays from a triangle of a cluster at a scale in `from` toward one of a larger
/// scale, as their traversal descends through most of the nested BVH.
fn rays_out_of_the_nest(scene: &Scene, from: std::ops::Range<usize>, count: usize) -> Vec<Ray> {
    let mut rng = Lcg(11);
    let centroid = |t: usize| scene.triangles[t].positions.iter().sum::<Vec3>() / 3.0;
    (0..count)
        .map(|_| {
            let pick = |r: f32| (r * 8.0) as usize % 8;
            let i = from.start + (rng.next_f32() * from.len() as f32) as usize % from.len();
            let j = (rng.next_f32() * i as f32) as usize;
            let origin = centroid(i * 8 + pick(rng.next_f32()));
            let direction = (centroid(j * 8 + pick(rng.next_f32())) - origin).normalize();
            Ray {
                origin: origin.into(),
                tmin: 0.0,
                direction: direction.into(),
                tmax: f32::INFINITY,
            }
        })
        .collect()
}

/// Nested BVHs whose traversal needs most of the GPU's default stack, and more than it,
/// trace as testing every triangle does: the kernels are built with the stack the BVH
/// needs (BVH_STACK_ENTRIES), where a fixed stack dropped node groups once full.
#[test]
fn deep_bvhs_trace_right_with_a_stack_sized_to_them() {
    let stack = pathregen::render::shared::BVH_STACK_SIZE;
    let ctx = common::gpu();
    // The watertight test's t is a cubic in the coordinates, so f32 keeps it exact from
    // about 1e-13 to 1e12 (beyond, denormals and overflow): each nest is sized to lie
    // within that.
    for (scales, ratio, size, from, within) in [
        (100, 0.75, 1.0, 1..100, stack / 2 - 4..stack / 2 + 4),
        (300, 0.85, 2f32.powi(36), 1..300, stack + 1..2 * stack),
    ] {
        let scene = nested_clusters(scales, ratio, size);
        let bvh = SceneBvh::build(&scene);
        assert!(within.contains(&bvh.stats.stack_entries), "{:?}", bvh.stats);
        let rays = rays_out_of_the_nest(&scene, from, 4000);
        let renderer = Renderer::with_bvh(&ctx, &scene, &bvh).unwrap();
        let (gpu, _) = renderer.trace_rays(&rays, false).unwrap();
        let (gpu_any, _) = renderer.trace_rays(&rays, true).unwrap();
        // obvhs's own traversal misses triangles this small (1e-18 m and up), so the
        // reference is every triangle tested.
        let mut hits = 0;
        for (i, r) in rays.iter().enumerate() {
            let w = pathregen::scene::bvh::WatertightRay::new(r.origin.into(), r.direction.into());
            let closest = scene
                .triangles
                .iter()
                .filter_map(|t| {
                    pathregen::scene::bvh::intersect_triangle(&w, &t.positions, 0.0, f32::INFINITY)
                })
                .reduce(f32::min);
            let g = &gpu[i];
            match closest {
                None => assert_eq!(
                    g.triangle,
                    u32::MAX,
                    "{scales} scales, ray {i}: the GPU hit {} where no triangle is",
                    g.triangle
                ),
                Some(t) => {
                    hits += 1;
                    assert!(
                        g.triangle != u32::MAX && (g.t - t).abs() <= 1e-4 * t,
                        "{scales} scales, ray {i}: the GPU found {} at {}, the nearest triangle is at {t}",
                        g.triangle,
                        g.t
                    );
                }
            }
            assert_eq!(
                gpu_any[i].triangle != u32::MAX,
                closest.is_some(),
                "{scales} scales, ray {i}: any hit"
            );
        }
        assert!(
            hits > rays.len() / 2,
            "{scales} scales: only {hits} of {} rays hit: a weak test",
            rays.len()
        );
    }
    common::assert_clean(&ctx);
}
