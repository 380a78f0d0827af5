//! KHR_lights_punctual lights and the environment against analytic radiance: a
//! one-sided diffuse plane (albedo rho) seen from above by an orthographic camera, with
//! nothing else in the scene, so every path is the plane's direct light:
//! - a point light of intensity I at height h: L = rho/pi I cos / d² (times the spec's
//!   range window, with a range);
//! - a spot light: the same times the spec's cone falloff;
//! - a directional light of illuminance E at theta: L = rho/pi E cos(theta);
//! - a constant background L: L rho (the plane sees the upper hemisphere);
//! - an environment map: rho/pi times the integral of L cos over the upper hemisphere,
//!   summed texel by texel on the host.
//!
//! Direct light from a delta light has no noise but the pixel jitter: blocks of pixels
//! are compared with the formula averaged over the same footprint.

mod common;
use common::Scratch;

use common::gltf::Gltf;
use glam::Vec3;
use pathregen::output::Image;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::{
    load_gltf, Camera, Environment, EnvironmentMap, Projection, PunctualKind, Scene,
};
use serde_json::json;
use std::f64::consts::PI;

const RHO: [f32; 3] = [0.6, 0.4, 0.8];
const SIZE: u32 = 32;

fn dir(name: &str) -> Scratch {
    Scratch::new(&format!("lights-{name}"))
}

/// The plane [-1, 1]² at y = 0 facing +Y, with `lights` (KHR_lights_punctual light
/// objects) on nodes (translation, rotation), as a glTF file.
fn plane_gltf(
    name: &str,
    lights: &[(serde_json::Value, [f32; 3], [f32; 4])],
) -> common::ScratchFile {
    let mut g = Gltf::new();
    let pos = g.vec3(&[
        [-1.0, 0.0, -1.0],
        [-1.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
    ]);
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    // Lambert (no dielectric specular layer), so the plane reflects rho / pi exactly.
    let m = g.material(json!({
        "pbrMetallicRoughness": {"baseColorFactor": [RHO[0], RHO[1], RHO[2], 1.0], "metallicFactor": 0.0},
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}
    }));
    g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "indices": idx, "material": m}),
    ]);
    let mut defs = Vec::new();
    for (i, (light, t, r)) in lights.iter().enumerate() {
        defs.push(light.clone());
        g.node(json!({"translation": t, "rotation": r,
                      "extensions": {"KHR_lights_punctual": {"light": i}}}));
    }
    if !defs.is_empty() {
        g.json["extensionsUsed"]
            .as_array_mut()
            .unwrap()
            .push(json!("KHR_lights_punctual"));
        g.json["extensions"] = json!({"KHR_lights_punctual": {"lights": defs}});
    }
    let d = dir(name);
    let path = g.write(&d, &format!("{name}.gltf"));
    common::ScratchFile::new(d, path)
}

/// Looks straight down at the plane; the image is exactly [-1, 1]² (x right, z down).
fn top_camera() -> Camera {
    Camera {
        position: Vec3::new(0.0, 3.0, 0.0),
        target: Vec3::ZERO,
        up: -Vec3::Z,
        yfov: 1.0,
        aperture_radius: 0.0,
        focus_distance: 3.0,
        projection: Projection::Orthographic {
            xmag: 1.0,
            ymag: 1.0,
        },
    }
}

fn settings(mode: Mode) -> RenderSettings {
    RenderSettings {
        mode,
        width: SIZE,
        height: SIZE,
        c: 0.01,
        tr: 8,
        ..Default::default()
    }
}

/// The plane point of image position (sx, sy) in [0, 1]² from the top left.
fn plane_point(sx: f64, sy: f64) -> (f64, f64) {
    (2.0 * sx - 1.0, 2.0 * sy - 1.0)
}

/// `radiance(x, z)` (per channel) averaged over each 4x4 block of pixels (8x8 points
/// per pixel).
fn expected_blocks(radiance: impl Fn(f64, f64) -> [f64; 3]) -> Vec<[f64; 3]> {
    let b = 4u32;
    let n = SIZE / b;
    let mut out = vec![[0.0; 3]; (n * n) as usize];
    let sub = 8u32;
    for py in 0..SIZE {
        for px in 0..SIZE {
            for j in 0..sub {
                for i in 0..sub {
                    let sx = (px as f64 + (i as f64 + 0.5) / sub as f64) / SIZE as f64;
                    let sy = (py as f64 + (j as f64 + 0.5) / sub as f64) / SIZE as f64;
                    let (x, z) = plane_point(sx, sy);
                    let l = radiance(x, z);
                    let o = &mut out[((py / b) * n + px / b) as usize];
                    for c in 0..3 {
                        o[c] += l[c] / (b * b * sub * sub) as f64;
                    }
                }
            }
        }
    }
    out
}

/// Each block within `rel` of its value plus `abs` of the brightest block (where the
/// radiance varies steeply across a pixel, the jitter's noise is a larger part of it).
fn assert_blocks(what: &str, img: &Image, want: &[[f64; 3]], rel: f64, abs: f64) {
    let got = common::block_means(img, 4);
    assert_eq!(got.len(), want.len());
    if std::env::var("LIGHTS_DEBUG").is_ok() {
        for (g, w) in got.iter().zip(want) {
            eprintln!("{:.5} {:.5}", g[0], w[0]);
        }
    }
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        for c in 0..3 {
            let peak = want.iter().map(|b| b[c]).fold(0.0, f64::max);
            let tol = rel * w[c] + abs * peak;
            assert!(
                (g[c] - w[c]).abs() <= tol,
                "{what}: block {i} channel {c}: {:.5} vs {:.5} (tolerance {tol:.5})",
                g[c],
                w[c]
            );
        }
    }
}

fn render(scene: &Scene, mode: Mode, spp: u32) -> Image {
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    let (img, stats) = renderer
        .render(&settings(mode), &top_camera(), spp)
        .unwrap();
    assert_eq!(stats.nonfinite_paths, 0);
    common::assert_clean(&ctx);
    img
}

/// Rotation (quaternion x, y, z, w) turning -Z into `d` about the axis -Z x d.
fn rotation_to(d: Vec3) -> [f32; 4] {
    glam::Quat::from_rotation_arc(-Vec3::Z, d.normalize()).to_array()
}

#[test]
fn a_point_light_gives_rho_over_pi_i_cos_over_d2_with_the_range_window() {
    let h = 0.5f64;
    let color = [1.0f64, 0.5, 0.25];
    let intensity = 2.0f64;
    for range in [None, Some(1.0f64)] {
        let mut light = json!({"type": "point", "color": color, "intensity": intensity});
        if let Some(r) = range {
            light["range"] = json!(r);
        }
        let path = plane_gltf(
            "point",
            &[(light, [0.0, h as f32, 0.0], rotation_to(Vec3::Y))],
        );
        let scene = load_gltf(&path).unwrap();
        assert_eq!(scene.punctual_lights.len(), 1);
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
        let want = expected_blocks(|x, z| {
            let d2 = x * x + z * z + h * h;
            let d = d2.sqrt();
            let window = range.map_or(1.0, |r| (1.0 - (d / r).powi(4)).clamp(0.0, 1.0));
            let e = intensity * (h / d) / d2 * window;
            [0, 1, 2].map(|c| RHO[c] as f64 / PI * color[c] * e)
        });
        for mode in [Mode::No, Mode::Pr] {
            let img = render(&scene, mode, 32);
            assert_blocks(
                &format!("point, range {range:?}, {mode:?}"),
                &img,
                &want,
                0.02,
                0.005,
            );
        }
    }
}

/// A point light of 1e38 cd, whose power 4 pi I overflows single precision, lights the
/// plane as a light of 2 cd does, 5e37 times brighter (it was dropped as powerless).
#[test]
fn the_brightest_point_light_single_precision_holds_still_lights() {
    let image = |intensity: f64| {
        let light = json!({"type": "point", "color": [1.0, 1.0, 1.0], "intensity": intensity});
        let path = plane_gltf("bright", &[(light, [0.0, 1.0, 0.0], rotation_to(Vec3::Y))]);
        render(&load_gltf(&path).unwrap(), Mode::Pr, 4)
    };
    let (dim, bright) = (image(2.0), image(1e38));
    let scale = 1e38f32 as f64 / 2.0;
    for (d, b) in dim.pixels.iter().zip(&bright.pixels) {
        for c in 0..3 {
            let want = d[c] as f64 * scale;
            assert!(
                (b[c] as f64 - want).abs() <= 1e-4 * want,
                "{} against {want}",
                b[c]
            );
        }
    }
    assert!(dim.mean()[0] > 0.01, "{:?}", dim.mean());
}

#[test]
fn a_spot_light_falls_off_between_its_cones_as_the_spec_defines() {
    let h = 0.5f64;
    let (inner, outer) = (0.35f64, 0.9f64);
    let light = json!({"type": "spot", "intensity": 3.0,
                       "spot": {"innerConeAngle": inner, "outerConeAngle": outer}});
    // Pointing down, tilted towards +X by 0.2 rad so the falloff is not symmetric.
    let axis = Vec3::new(0.2f32.sin(), -0.2f32.cos(), 0.0);
    let path = plane_gltf("spot", &[(light, [0.0, h as f32, 0.0], rotation_to(axis))]);
    let scene = load_gltf(&path).unwrap();
    let l = &scene.punctual_lights[0];
    assert!((l.direction - axis).length() < 1e-5, "{}", l.direction);
    assert_eq!(
        l.kind,
        PunctualKind::Spot {
            inner_cone: inner as f32,
            outer_cone: outer as f32
        }
    );
    let axis = axis.as_dvec3();
    let want = expected_blocks(|x, z| {
        let to_point = glam::DVec3::new(x, -h, z);
        let d2 = to_point.length_squared();
        let d = d2.sqrt();
        let cos_axis = axis.dot(to_point / d);
        // KHR_lights_punctual reference code: a squared linear ramp in cos.
        let t = ((cos_axis - outer.cos()) / (inner.cos() - outer.cos())).clamp(0.0, 1.0);
        let e = 3.0 * t * t * (h / d) / d2;
        [0, 1, 2].map(|c| RHO[c] as f64 / PI * e)
    });
    // Some blocks are fully lit, some dark, some in the falloff.
    assert!(want.iter().any(|w| w[0] == 0.0));
    let img = render(&scene, Mode::Pr, 32);
    assert_blocks("spot", &img, &want, 0.02, 0.005);
}

#[test]
fn a_directional_light_gives_rho_over_pi_e_cos() {
    let theta = 1.0f64;
    let e = 1.5f64;
    let down = Vec3::new(theta.sin() as f32, -theta.cos() as f32, 0.0);
    let path = plane_gltf(
        "directional",
        &[(
            json!({"type": "directional", "intensity": e}),
            [5.0, 5.0, 5.0],
            rotation_to(down),
        )],
    );
    let scene = load_gltf(&path).unwrap();
    let want = expected_blocks(|_, _| [0, 1, 2].map(|c| RHO[c] as f64 / PI * e * theta.cos()));
    for mode in [Mode::No, Mode::Pr] {
        let img = render(&scene, mode, 8);
        assert_blocks(&format!("directional, {mode:?}"), &img, &want, 0.01, 0.0);
    }
}

/// The mean of `k` renders per integrator with their standard errors, against `want`.
fn assert_integrators_agree(what: &str, scene: &Scene, want: [f64; 3], spp: u32) {
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    for (name, integrator) in common::integrators_for_all_emitters() {
        let s = common::with_integrator(&settings(Mode::No), &integrator);
        let (_, channels, _) = common::render_batches(&renderer, &s, &top_camera(), spp, 4);
        for (c, (mean, err)) in channels.iter().enumerate() {
            let tol = 4.0 * err + 2e-3 * want[c];
            assert!(
                (mean - want[c]).abs() <= tol,
                "{what}, {name}, channel {c}: {mean:.5} vs {:.5} (tolerance {tol:.5}, stderr {err:.5})",
                want[c]
            );
            assert!(
                *err < 0.02 * want[c],
                "{what}: noise too large to test: {err}"
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn a_constant_background_gives_l_rho_for_every_integrator() {
    let mut scene = load_gltf(&plane_gltf("background", &[])).unwrap();
    assert!(scene.warnings.iter().any(|w| w.contains("black")));
    let l = [2.0f32, 1.0, 0.5];
    scene.set_environment(Some(Environment::Constant(Vec3::from(l))));
    assert!(
        scene.warnings.is_empty(),
        "the no-light warning stays with an environment: {:?}",
        scene.warnings
    );
    let want = [0, 1, 2].map(|c| (l[c] * RHO[c]) as f64);
    assert_integrators_agree("constant background", &scene, want, 16);
}

/// A 16x8 map: a colour gradient, a bright "sun" texel above the horizon and one below
/// (which the plane must not see), written as EXR.
fn write_map(path: &std::path::Path) -> Image {
    let (w, h) = (16u32, 8u32);
    let mut img = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            img.pixels[(y * w + x) as usize] = [
                0.2 + 0.1 * y as f32,
                0.5 + 0.05 * x as f32,
                0.3 + 0.02 * (x * y) as f32,
            ];
        }
    }
    img.pixels[(w + 5) as usize] = [200.0, 180.0, 150.0];
    img.pixels[(6 * w + 9) as usize] = [500.0, 500.0, 500.0];
    img.write_exr(path).unwrap();
    img
}

#[test]
fn an_environment_map_is_importance_sampled_without_bias() {
    let d = dir("env");
    let exr = d.join("sky.exr");
    let map = write_map(&exr);
    let mut scene = load_gltf(&plane_gltf("env-plane", &[])).unwrap();
    let env = EnvironmentMap::load(&exr).unwrap();
    assert_eq!((env.width, env.height), (16, 8));
    scene.set_environment(Some(Environment::Map(env)));
    // rho/pi sum over texels above the horizon of L dphi (sin² theta1 - sin² theta0) / 2.
    let (w, h) = (map.width as usize, map.height as usize);
    let mut e = [0.0f64; 3];
    for y in 0..h / 2 {
        let t0 = PI * y as f64 / h as f64;
        let t1 = PI * (y + 1) as f64 / h as f64;
        let cos_weight = (2.0 * PI / w as f64) * (t1.sin().powi(2) - t0.sin().powi(2)) / 2.0;
        for px in &map.pixels[y * w..(y + 1) * w] {
            for (e, l) in e.iter_mut().zip(px) {
                *e += *l as f64 * cos_weight;
            }
        }
    }
    let want = [0, 1, 2].map(|c| RHO[c] as f64 / PI * e[c]);
    assert_integrators_agree("environment map", &scene, want, 32);
}

#[test]
fn lights_load_with_their_node_transforms_and_bad_values_are_left_out() {
    let path = plane_gltf(
        "load",
        &[
            (
                json!({"type": "point", "name": "bulb", "intensity": 4.0, "range": 2.5}),
                [0.1, 0.7, -0.2],
                rotation_to(Vec3::X),
            ),
            (
                json!({"type": "point", "name": "negative", "intensity": -1.0}),
                [0.0, 1.0, 0.0],
                rotation_to(Vec3::X),
            ),
            (
                json!({"type": "directional", "name": "sun", "range": 3.0}),
                [0.0, 1.0, 0.0],
                rotation_to(-Vec3::Y),
            ),
        ],
    );
    let scene = load_gltf(&path).unwrap();
    assert_eq!(
        scene.punctual_lights.len(),
        2,
        "{:?}",
        scene.punctual_lights
    );
    let bulb = &scene.punctual_lights[0];
    assert_eq!(bulb.name, "bulb");
    assert!((bulb.position - Vec3::new(0.1, 0.7, -0.2)).length() < 1e-6);
    assert_eq!(bulb.range, Some(2.5));
    let sun = &scene.punctual_lights[1];
    assert!((sun.direction + Vec3::Y).length() < 1e-6);
    assert_eq!(
        sun.range, None,
        "range applies to point and spot lights only"
    );
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("'negative'") && w.contains("left out")),
        "{:?}",
        scene.warnings
    );
    assert!(!scene.unmodelled.0.contains("KHR_lights_punctual"));
}

#[test]
fn the_no_light_warning_goes_with_a_background_and_stays_without() {
    let path = plane_gltf("warning", &[]);
    let d = path.parent().unwrap();
    let run = |extra: &[&str]| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_pathregen"));
        c.arg("render").arg(&*path);
        c.args(["--width", "8", "--height", "8", "--spp", "1", "-o"]);
        c.arg(d.join("out.exr"));
        c.args(extra);
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = run(&[]);
    assert!(e.contains("warning.gltf") && e.contains("black"), "{e}");
    let e = run(&["--background", "0.5,0.5,0.5"]);
    assert!(!e.contains("black"), "{e}");
    assert!(
        e.contains("environment"),
        "the shading features name it: {e}"
    );
}
