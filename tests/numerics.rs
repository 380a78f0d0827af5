//! Numerical stability at the extremes: the Cornell box scaled from 1e-4 to 1e6 and moved
//! 1e5 away (through a glTF parent node, camera included), grazing and axis-aligned
//! rays, degenerate and needle triangles, emission from 1e-6 to 1e6, albedo 0 and 0.999,
//! c and Tr at their extremes, 1x1 and oversized images, and f64 accumulation.

mod common;

use glam::Vec3;
use pathregen::output::Image;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::{Scene, SceneTriangle};

fn small(mode: Mode) -> RenderSettings {
    RenderSettings {
        mode,
        width: 32,
        height: 32,
        tr: 20,
        ..Default::default()
    }
}

/// The shared Cornell box glTF with all its nodes under a parent of the given uniform
/// scale and translation, loaded through a temporary file (removed again).
fn wrapped_cornell(scale: f64, translation: [f64; 3]) -> Option<pathregen::scene::Scene> {
    let src = common::shared("scenes/cornell-box/cornell-box.gltf")?;
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    let nodes = v["scenes"][0]["nodes"].clone();
    let parent = v["nodes"].as_array().unwrap().len();
    v["nodes"].as_array_mut().unwrap().push(serde_json::json!({
        "name": "wrapper", "children": nodes, "scale": [scale, scale, scale], "translation": translation,
    }));
    v["scenes"][0]["nodes"] = serde_json::json!([parent]);
    let path = std::env::temp_dir().join(format!(
        "pathregen-wrapped-{}-{scale}-{}.gltf",
        std::process::id(),
        translation[0]
    ));
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let scene = pathregen::scene::load_gltf(&path);
    let _ = std::fs::remove_file(&path);
    Some(scene.unwrap())
}

/// Compares two renders made with the same seeds: channel means agree within 4 sigma of
/// the batch noise plus 0.5%, and no pixel is an outlier (beyond 1% of the pixels, no
/// pixel differs by more than half the brightest unit-scale pixel).
fn assert_same_statistics(what: &str, a: &(Image, [(f64, f64); 3]), b: &(Image, [(f64, f64); 3])) {
    assert!(b.0.all_finite(), "{what}: NaN or Inf");
    for c in 0..3 {
        let (ma, ea) = a.1[c];
        let (mb, eb) = b.1[c];
        let tol = 4.0 * (ea * ea + eb * eb).sqrt() + 0.005 * ma;
        assert!(
            (ma - mb).abs() <= tol,
            "{what} channel {c}: {mb:.5} vs unit scale {ma:.5} (tolerance {tol:.5})"
        );
    }
    let peak =
        a.0.pixels
            .iter()
            .map(|p| p[0].max(p[1]).max(p[2]))
            .fold(0f32, f32::max);
    let outliers =
        a.0.pixels
            .iter()
            .zip(&b.0.pixels)
            .filter(|(p, q)| (0..3).any(|c| (p[c] - q[c]).abs() > 0.5 * peak))
            .count();
    assert!(
        outliers * 100 <= a.0.pixels.len(),
        "{what}: {outliers} outlier pixels"
    );
}

fn batches(renderer: &Renderer, scene: &Scene, s: &RenderSettings) -> (Image, [(f64, f64); 3]) {
    let (img, ch, _) = common::render_batches(renderer, s, &scene.camera, 4, 4);
    (img, ch)
}

#[test]
fn scaled_and_translated_cornell_boxes_render_like_the_unit_one() {
    let Some(unit) = wrapped_cornell(1.0, [0.0; 3]) else {
        return;
    };
    let ctx = common::gpu();
    let unit_renderer = Renderer::new(&ctx, &unit).unwrap();
    for mode in [Mode::No, Mode::Pr] {
        let reference = batches(&unit_renderer, &unit, &small(mode));
        let cases: [(f64, [f64; 3]); 6] = [
            (1e-4, [0.0; 3]),
            (1e-2, [0.0; 3]),
            (1e2, [0.0; 3]),
            (1e4, [0.0; 3]),
            (1e6, [0.0; 3]),
            (1.0, [1e5, -1e5, 1e5]),
        ];
        for (scale, t) in cases {
            let scene = wrapped_cornell(scale, t).unwrap();
            let renderer = Renderer::new(&ctx, &scene).unwrap();
            let got = batches(&renderer, &scene, &small(mode));
            assert_same_statistics(
                &format!("{mode:?} scale {scale} translation {t:?}"),
                &reference,
                &got,
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn grazing_cameras_and_axis_aligned_rays_stay_finite() {
    let ctx = common::gpu();
    let mut scene = pathregen::scene::cornell_box();
    // Eye 1e-3 above the floor, looking along it.
    scene.camera.position = Vec3::new(0.0, -1.0 + 1e-3, 0.9);
    scene.camera.target = Vec3::new(0.0, -1.0 + 1e-3, -1.0);
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for mode in [Mode::No, Mode::Pr] {
        let (img, stats) = renderer.render(&small(mode), &scene.camera, 2).unwrap();
        assert!(img.all_finite() && stats.nonfinite_paths == 0, "{mode:?}");
        assert!(img.mean()[0] > 0.0);
    }
    // Exactly axis-aligned: the centre pixel of an odd-sized image looks down -z with
    // zero x and y components and hits the back wall at 3.9 + 1.
    let mut scene = pathregen::scene::cornell_box();
    scene.camera.position = Vec3::new(0.0, 0.5, 3.9);
    scene.camera.target = Vec3::new(0.0, 0.5, -1.0);
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let hits = renderer.primary_aov(&scene.camera, 33, 33).unwrap();
    let centre = hits[16 * 33 + 16];
    assert!((centre.t - 4.9).abs() < 1e-5, "centre ray t = {}", centre.t);
    assert_eq!(centre.normal, [0.0, 0.0, 1.0]);
    common::assert_clean(&ctx);
}

#[test]
fn degenerate_and_needle_triangles_are_ignored() {
    let ctx = common::gpu();
    let clean = pathregen::scene::cornell_box();
    let mut dirty = clean.clone();
    let mut extra = Vec::new();
    let p = Vec3::new(0.1, 0.2, 0.3);
    for k in 0..50 {
        let o = p + Vec3::splat(k as f32 * 0.01);
        // zero area: repeated vertex, collinear vertices
        extra.push([o, o, o + Vec3::X * 0.3]);
        extra.push([o, o + Vec3::Y * 0.1, o + Vec3::Y * 0.2]);
        // needle: 1 long, 1e-7 wide
        extra.push([
            o,
            o + Vec3::new(1.0, 0.0, 0.0),
            o + Vec3::new(0.5, 1e-7, 0.0),
        ]);
    }
    for positions in extra {
        let mut t = SceneTriangle {
            positions,
            normals: [Vec3::ZERO; 3],
            colors: [Vec3::ONE; 3],
            material: 1,
        };
        t.normals = [t.geometric_normal(); 3];
        dirty.triangles.push(t);
    }
    let dirty = Scene::new(
        "dirty",
        dirty.triangles,
        dirty.materials,
        Some(dirty.camera),
    );
    let a = Renderer::new(&ctx, &clean).unwrap();
    let b = Renderer::new(&ctx, &dirty).unwrap();
    for mode in [Mode::No, Mode::Pr] {
        let ra = batches(&a, &clean, &small(mode));
        let rb = batches(&b, &dirty, &small(mode));
        assert_same_statistics(&format!("{mode:?} with degenerate triangles"), &ra, &rb);
    }
    common::assert_clean(&ctx);
}

#[test]
fn the_image_scales_linearly_with_emission_from_1e_minus_6_to_1e6() {
    let ctx = common::gpu();
    let base = pathregen::scene::cornell_box();
    let r0 = Renderer::new(&ctx, &base).unwrap();
    for mode in [Mode::No, Mode::Pr] {
        let s = small(mode);
        let (img0, _) = r0.render(&s, &base.camera, 2).unwrap();
        for k in [1e-6f32, 1e-3, 1e3, 1e6] {
            let mut scene = base.clone();
            for m in &mut scene.materials {
                m.emission *= k;
            }
            let scene = Scene::new(
                "scaled emission",
                scene.triangles,
                scene.materials,
                Some(scene.camera),
            );
            let r = Renderer::new(&ctx, &scene).unwrap();
            let (img, _) = r.render(&s, &scene.camera, 2).unwrap();
            assert!(img.all_finite());
            // Same seed, same paths: the image is the base image times k to f32 precision.
            for (p, q) in img0.pixels.iter().zip(&img.pixels) {
                for c in 0..3 {
                    let want = p[c] * k;
                    assert!(
                        (q[c] - want).abs() <= 1e-4 * want.abs() + 1e-30,
                        "{mode:?} emission x{k}: {} vs {want}",
                        q[c]
                    );
                }
            }
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn furnace_albedo_zero_and_0_999() {
    let ctx = common::gpu();
    for rho in [0.0f32, 0.999] {
        let scene = common::furnace(rho, 1.0);
        let renderer = Renderer::new(&ctx, &scene).unwrap();
        for mode in [Mode::No, Mode::Pr] {
            let s = RenderSettings {
                width: 8,
                height: 8,
                ..small(mode)
            };
            let lm = renderer.cut_depth(s.c).unwrap().lm;
            // Path lengths at albedo 0.999 spread over hundreds of bounces: take the
            // noise from independent renders.
            let (_, ch, images) = common::render_batches(&renderer, &s, &scene.camera, 8, 4);
            assert!(images.iter().all(|i| i.all_finite()));
            let want = if rho == 0.0 {
                1.0
            } else {
                (1.0 - (rho as f64).powi(lm as i32)) / (1.0 - rho as f64)
            };
            let (got, err) = ch[0];
            assert!(
                (got - want).abs() <= 4.0 * err + 1e-3 * want,
                "{mode:?} albedo {rho}: {got} vs {want} (lm {lm}, stderr {err})"
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn c_and_tr_at_their_extremes() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for (c, tr) in [
        (1e-6, 1),
        (1e-6, 100),
        (0.5, 1),
        (0.5, 10_000),
        (0.01, 10_000),
    ] {
        let cut = renderer.cut_depth(c).unwrap();
        assert!(
            (pathregen::render::cut::LM_MIN..=pathregen::render::cut::LM_MAX).contains(&cut.lm)
        );
        let s = RenderSettings {
            mode: Mode::Pr,
            width: 4,
            height: 4,
            c,
            tr,
            ..Default::default()
        };
        let (img, stats) = renderer.render(&s, &scene.camera, 1).unwrap();
        assert!(
            img.all_finite() && stats.paths_completed >= 16,
            "c {c} tr {tr}"
        );
    }
    common::assert_clean(&ctx);
}

#[test]
fn one_pixel_and_oversized_images() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for mode in [Mode::No, Mode::Pr] {
        let s = RenderSettings {
            width: 1,
            height: 1,
            ..small(mode)
        };
        let (img, _) = renderer.render(&s, &scene.camera, 3).unwrap();
        assert_eq!(img.pixels.len(), 1);
        assert!(img.all_finite() && img.mean()[0] > 0.0);
        let huge = RenderSettings {
            width: 200_000,
            height: 200_000,
            ..small(mode)
        };
        let e = renderer
            .session(&huge, &scene.camera)
            .err()
            .expect("oversized image must fail");
        let msg = e.to_string();
        assert!(msg.contains("200000x200000"), "{msg}");
    }
    common::assert_clean(&ctx);
}

#[test]
fn f64_film_does_not_drift_over_a_million_samples() {
    use pathregen::render::layout::{DispatchParams, FilmPixel, SampleResult};
    use pathregen::render::shared::binding;
    let ctx = common::gpu();
    // A pixel that already holds 1e6 samples of 0.1, then 1000 passes add 0.2 each. In
    // f32 the sum 1e5 has an ulp of 0.0078 and each 0.2 would be rounded by ~2%.
    let lanes = 64u32;
    let film0 = vec![
        FilmPixel {
            radiance_sum: [1e5, 1e5, 1e5],
            paths: 1e6
        };
        lanes as usize
    ];
    let results = vec![
        SampleResult {
            radiance_sum: [0.2, 0.2, 0.2],
            paths: 1
        };
        lanes as usize
    ];
    let film = ctx.create_buffer_with("film", &film0).unwrap();
    let lane_results = ctx.create_buffer_with("lane results", &results).unwrap();
    let kernel = pathregen::render::kernels::accumulate_film(&ctx).unwrap();
    let group = ctx
        .bind_group(
            &kernel,
            &[
                (binding::SAMPLE_RESULTS, &lane_results),
                (binding::FILM, &film),
            ],
        )
        .unwrap();
    let push = DispatchParams {
        pixel_count: lanes,
        sample_count: 1,
        ..Default::default()
    };
    ctx.submit(|rec| {
        for _ in 0..1000 {
            rec.dispatch(&kernel, &group, bytemuck::bytes_of(&push), 1);
        }
        Ok(())
    })
    .unwrap();
    let out: Vec<FilmPixel> = ctx.download(&film).unwrap();
    let want = (1e5 + 1000.0 * 0.2f32 as f64) / (1e6 + 1000.0);
    for p in &out {
        let got = p.radiance_sum[0] / p.paths;
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        assert_eq!(p.paths, 1e6 + 1000.0);
    }
    common::assert_clean(&ctx);
}

/// Timestamps never silently stop: a submission with more timed scopes than the query
/// pool holds fails with an error instead of reporting some of them.
#[test]
fn timed_scopes_past_the_query_pool_fail_loudly() {
    let ctx = common::gpu();
    let buf = ctx.create_buffer("scratch", 256).unwrap();
    let timed = |n: usize| {
        ctx.submit(|rec| {
            for _ in 0..n {
                rec.timed("fill", |rec| rec.fill(&buf, 0));
            }
            Ok(())
        })
    };
    let t = timed(100).expect("100 scopes fit");
    assert_eq!(t.scopes.len(), 100);
    let e = timed(200).expect_err("200 scopes do not fit");
    assert!(e.to_string().contains("timed scopes"), "{e}");
    common::assert_clean(&ctx);
}
