//! BDPT strategy by strategy (pbrt-v4's per-strategy images, docs/bdpt.md): for a path
//! length k, every strategy (s, t) that makes paths of k segments, alone and with its
//! MIS weight set to 1, converges to the same image, the light carried by paths of
//! length k; the MIS-weighted sum of those strategies converges to it too, which holds
//! only if the weights of every path sum to 1 (where strategies overlap a weight error
//! shows as a bias). The t = 1 images are light tracing's splats, so their 8x8 blocks
//! agreeing with the eye strategies' says each splat lands on its pixel.
//!
//! Also: a thin-lens or orthographic camera, primary-hit reuse and emitters other than
//! triangles (punctual lights, the environment) are refused clearly.

mod common;

use pathregen::output::Image;
use pathregen::render::{BdptDebug, Mode, RenderSettings, Renderer};

const SIZE: u32 = 32;

fn settings(debug: BdptDebug) -> RenderSettings {
    RenderSettings {
        mode: Mode::Bdpt,
        width: SIZE,
        height: SIZE,
        c: 1e-3,
        tr: 20,
        bdpt_debug: Some(debug),
        ..Default::default()
    }
}

type Batches = (Image, [(f64, f64); 3], Vec<Image>);

/// `a` and `b` agree: channel means within 4 sigma of their joint noise, and every
/// 8x8 block within 5 sigma (from the spread of the independent renders) plus 3%.
fn assert_agree(what: &str, a: &Batches, b: &Batches) {
    for c in 0..3 {
        let (ma, ea) = a.1[c];
        let (mb, eb) = b.1[c];
        let tol = 4.0 * (ea * ea + eb * eb).sqrt() + 1e-4 * mb.abs();
        println!("{what} channel {c}: {ma:.5} vs {mb:.5} (4 sigma {tol:.5})");
        assert!(
            (ma - mb).abs() <= tol,
            "{what} channel {c}: {ma:.5} vs {mb:.5} (tolerance {tol:.5})"
        );
    }
    let blocks = |x: &Batches| -> Vec<Vec<[f64; 3]>> {
        x.2.iter().map(|im| common::block_means(im, 8)).collect()
    };
    let (ba, bb) = (blocks(a), blocks(b));
    for i in 0..ba[0].len() {
        for c in 0..3 {
            let xa: Vec<f64> = ba.iter().map(|p| p[i][c]).collect();
            let xb: Vec<f64> = bb.iter().map(|p| p[i][c]).collect();
            let ((ma, ea), (mb, eb)) = (common::mean_and_error(&xa), common::mean_and_error(&xb));
            let tol = 5.0 * (ea * ea + eb * eb).sqrt() + 0.03 * mb.abs() + 1e-4;
            assert!(
                (ma - mb).abs() <= tol,
                "{what} block {i} channel {c}: {ma:.5} vs {mb:.5} (tolerance {tol:.5})"
            );
        }
    }
}

#[test]
fn every_strategy_of_a_path_length_converges_to_the_same_image() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let render = |debug: BdptDebug, spp: u32| -> Batches {
        common::render_batches(&renderer, &settings(debug), &scene.camera, spp, 6)
    };
    for k in [2u32, 3] {
        let mis = render(
            BdptDebug {
                path_length: Some(k),
                ..Default::default()
            },
            16,
        );
        assert!(mis.1[0].0 > 0.0, "length {k} carries light");
        // Strategies with s + t - 1 = k, t >= 1; (1, 1) exists only for k = 1.
        for s in 0..=k {
            let t = k + 1 - s;
            let alone = render(
                BdptDebug {
                    strategy: Some((s, t)),
                    unweighted: true,
                    ..Default::default()
                },
                // Hitting the small light (s = 0) is the rare event: more samples.
                if s == 0 { 64 } else { 16 },
            );
            assert_agree(
                &format!("k {k}: ({s}, {t}) unweighted vs all MIS-weighted"),
                &alone,
                &mis,
            );
        }
    }
    common::assert_clean(&ctx);
}

/// A closed slot 4 x 4 m wide and 5 cm high, seen from inside, lit by a small patch on
/// its ceiling; the camera looks up at the ceiling beside the patch, so that its
/// length-3 light comes from the lit floor across the slot's height. Every connection
/// across it must find the segment free. Aimed along the direction between the unoffset
/// vertices, the connection's shadow ray passed the light vertex at the origin offset's
/// distance (9e-5 m here) behind the floor, and the tmax margin of 1e-4 of the length
/// did not reach back: every (2, 2) connection between the two faces but the steepest
/// read as occluded, which left BDPT 0.2-0.3% dark on the cove and 1.6% dark where the
/// cove's corner fills the view (docs/bdpt.md).
fn slot() -> pathregen::scene::Scene {
    use glam::Vec3;
    use pathregen::scene::{Camera, Material, Projection, Scene};
    let (w, h) = (2.0, 0.025);
    let wall = Material::diffuse("wall", Vec3::new(0.7, 0.6, 0.5));
    let light = Material {
        emission: Vec3::splat(2.0),
        ..Material::diffuse("light", Vec3::ZERO)
    };
    let (x, y, z) = (Vec3::X * 2.0 * w, Vec3::Y * 2.0 * h, Vec3::Z * 2.0 * w);
    let lo = Vec3::new(-w, -h, -w);
    // (corner, u, v, material): u x v points into the slot.
    let faces = [
        (lo, z, x, 0),     // floor
        (lo + y, x, z, 0), // ceiling
        (lo, x, y, 0),     // back
        (lo + z, y, x, 0), // front
        (lo, y, z, 0),     // left end
        (lo + x, z, y, 0), // right end
        // The light: a 20 cm patch 1 mm under the ceiling, facing down.
        (
            Vec3::new(-0.1, h - 1e-3, -0.1),
            Vec3::X * 0.2,
            Vec3::Z * 0.2,
            1,
        ),
    ];
    let triangles = faces
        .into_iter()
        .flat_map(|(o, u, v, material)| common::parallelogram(o, u, v, material))
        .collect();
    let camera = Camera {
        position: Vec3::new(0.2, 0.0, 0.0),
        target: Vec3::new(0.2, 1.0, 0.0),
        up: Vec3::X,
        yfov: 0.6,
        aperture_radius: 0.0,
        focus_distance: 1.0,
        projection: Projection::Perspective,
    };
    Scene::new("slot", triangles, vec![wall, light], Some(camera))
}

#[test]
fn connections_across_a_narrow_gap_are_not_occluded() {
    let ctx = common::gpu();
    let scene = slot();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let render = |debug: BdptDebug| -> Batches {
        common::render_batches(&renderer, &settings(debug), &scene.camera, 16, 6)
    };
    let nee = render(BdptDebug {
        strategy: Some((1, 3)),
        unweighted: true,
        ..Default::default()
    });
    assert!(nee.1[0].0 > 0.0, "length 3 carries light");
    for (what, debug) in [
        (
            "(2, 2) unweighted",
            BdptDebug {
                strategy: Some((2, 2)),
                unweighted: true,
                ..Default::default()
            },
        ),
        (
            "all MIS-weighted",
            BdptDebug {
                path_length: Some(3),
                ..Default::default()
            },
        ),
    ] {
        assert_agree(
            &format!("slot, k 3: {what} vs (1, 3) unweighted"),
            &render(debug),
            &nee,
        );
    }
    common::assert_clean(&ctx);
}

/// The MIS-weighted strategies of each length add up to the full render, and strategy
/// images are never NaN (a weight of 0/0 would be).
#[test]
fn weighted_strategies_add_up_to_the_full_image() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    // c 0.1: lm 9, so some 50 strategies.
    let small = |debug: Option<BdptDebug>| RenderSettings {
        width: 16,
        height: 16,
        c: 0.1,
        seed: 5,
        bdpt_debug: debug,
        ..settings(BdptDebug::default())
    };
    let lm = renderer.cut_depth(0.1).unwrap().lm;
    let full = {
        let s = small(None);
        renderer.render(&s, &scene.camera, 4).unwrap().0
    };
    let mut sum = Image::new(16, 16);
    for k in 1..=lm {
        for s in 0..=k {
            let t = k + 1 - s;
            let st = small(Some(BdptDebug {
                strategy: Some((s, t)),
                ..Default::default()
            }));
            let (img, stats) = renderer.render(&st, &scene.camera, 4).unwrap();
            assert!(img.all_finite() && stats.nonfinite_paths == 0, "({s}, {t})");
            for (a, b) in sum.pixels.iter_mut().zip(&img.pixels) {
                for c in 0..3 {
                    a[c] += b[c];
                }
            }
        }
    }
    // Same seed, same paths: the sum equals the full image to float rounding.
    let (fm, sm) = (full.mean(), sum.mean());
    for c in 0..3 {
        assert!(
            (fm[c] - sm[c]).abs() <= 1e-4 * fm[c],
            "channel {c}: full {:.6} vs sum of strategies {:.6}",
            fm[c],
            sm[c]
        );
    }
    common::assert_clean(&ctx);
}

#[test]
fn cameras_and_settings_bdpt_cannot_render_are_refused() {
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let base = RenderSettings {
        mode: Mode::Bdpt,
        width: 8,
        height: 8,
        ..Default::default()
    };
    let mut lens = scene.camera;
    lens.aperture_radius = 0.05;
    let err = renderer
        .session(&base, &lens)
        .err()
        .expect("thin lens refused");
    assert!(err.to_string().contains("pinhole"), "{err}");
    let mut ortho = scene.camera;
    ortho.projection = pathregen::scene::Projection::Orthographic {
        xmag: 1.0,
        ymag: 1.0,
    };
    let err = renderer
        .session(&base, &ortho)
        .err()
        .expect("orthographic refused");
    assert!(err.to_string().contains("orthographic"), "{err}");
    let reuse = RenderSettings {
        reuse_primary: true,
        ..base.clone()
    };
    let err = renderer
        .session(&reuse, &scene.camera)
        .err()
        .expect("reuse refused");
    assert!(err.to_string().contains("primary-hit reuse"), "{err}");
    let t0 = RenderSettings {
        bdpt_debug: Some(BdptDebug {
            strategy: Some((2, 0)),
            ..Default::default()
        }),
        ..base
    };
    let err = renderer
        .session(&t0, &scene.camera)
        .err()
        .expect("t = 0 refused");
    assert!(err.to_string().contains("t is at least 1"), "{err}");
    // Light subpaths start on emissive triangles only: an environment is refused.
    let mut lit = pathregen::scene::cornell_box();
    lit.set_environment(Some(pathregen::scene::Environment::Constant(
        glam::Vec3::ONE,
    )));
    let env_renderer = Renderer::new(&ctx, &lit).unwrap();
    let err = env_renderer
        .session(&base, &lit.camera)
        .err()
        .expect("environment refused");
    assert!(err.to_string().contains("emissive triangles only"), "{err}");
    common::assert_clean(&ctx);
}
