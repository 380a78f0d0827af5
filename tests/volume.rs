//! Solid dielectrics (KHR_materials_volume) in the path tracer: a closed, clear glass
//! cube in front of a uniform background leaves the radiance seen through it unchanged
//! (refraction with its eta^2 radiance scaling and total internal reflection conserve
//! energy), and an absorbing slab at normal incidence shows the analytic Beer-Lambert
//! and Fresnel series.

mod common;

use glam::Vec3;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::{Camera, Environment, Material, Projection, Scene, SceneTriangle};

/// The box [lo, hi] as 12 triangles wound outward (KHR_materials_volume: closed meshes,
/// normals outward).
fn box_triangles(lo: Vec3, hi: Vec3, material: u32) -> Vec<SceneTriangle> {
    let s = hi - lo;
    let (x, y, z) = (Vec3::X * s.x, Vec3::Y * s.y, Vec3::Z * s.z);
    // (corner, u, v) with u x v pointing out of the box.
    let faces = [
        (lo, x, z),     // -y
        (lo + y, z, x), // +y
        (lo, y, x),     // -z
        (lo + z, x, y), // +z
        (lo, z, y),     // -x
        (lo + x, y, z), // +x
    ];
    let centre = (lo + hi) * 0.5;
    let mut tris = Vec::new();
    for (o, u, v) in faces {
        for t in common::parallelogram(o, u, v, material) {
            let [a, b, c] = t.positions;
            assert!(t.geometric_normal().dot((a + b + c) / 3.0 - centre) > 0.0);
            tris.push(t);
        }
    }
    tris
}

fn glass(attenuation_color: Vec3, attenuation_distance: f32) -> Material {
    Material {
        transmission: 1.0,
        roughness: 0.0,
        specular: 1.0,
        ior: 1.5,
        thin_walled: false,
        thickness: 1.0,
        attenuation_color,
        attenuation_distance,
        ..Material::diffuse("glass", Vec3::ONE)
    }
}

fn camera(position: Vec3, yfov: f32) -> Camera {
    Camera {
        position,
        target: Vec3::ZERO,
        up: Vec3::Y,
        yfov,
        aperture_radius: 0.0,
        focus_distance: 1.0,
        projection: Projection::Perspective,
    }
}

/// The image mean per channel of NO and PR (BDPT refuses environments) against `want`,
/// within 4 standard errors of 4 renders. Primary-hit reuse is left out: its Σ S / Σ N
/// leans toward primary samples with shorter paths (docs/estimator.md), here the
/// reflected ones (measured +2.4% on the cube, +3.5% red on the slab).
fn assert_mean(what: &str, scene: &Scene, want: [f64; 3], spp: u32) {
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    let base = RenderSettings {
        mode: Mode::No,
        width: 32,
        height: 32,
        c: 1e-4,
        tr: 30,
        ..Default::default()
    };
    for (name, integrator) in common::integrators_for_all_emitters()
        .into_iter()
        .filter(|(_, s)| !s.reuse_primary)
    {
        let s = common::with_integrator(&base, &integrator);
        let (_, channels, _) = common::render_batches(&renderer, &s, &scene.camera, spp, 4);
        for (c, (mean, err)) in channels.iter().enumerate() {
            eprintln!(
                "{what}, {name}, channel {c}: {mean:.5} +- {err:.5}, expected {:.5}",
                want[c]
            );
            let tol = 4.0 * err + 2e-3 * want[c];
            assert!(
                (mean - want[c]).abs() <= tol,
                "{what}, {name}, channel {c}: {mean:.5} vs {:.5} (tolerance {tol:.5})",
                want[c]
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn a_clear_glass_cube_leaves_a_uniform_background_unchanged() {
    let l = [1.0f32, 0.5, 0.25];
    let tris = box_triangles(Vec3::splat(-1.0), Vec3::splat(1.0), 0);
    // Off-axis, so paths refract and reflect (totally, too) at every angle.
    let cam = camera(Vec3::new(1.7, 2.1, 3.9), 0.6);
    let mut scene = Scene::new(
        "glass cube",
        tris,
        vec![glass(Vec3::ONE, f32::INFINITY)],
        Some(cam),
    );
    scene.set_environment(Some(Environment::Constant(Vec3::from(l))));
    let f = pathregen::scene::ShadingFeatures::of(&scene);
    assert!(f.transmission, "{f}");
    assert_mean("glass cube", &scene, l.map(f64::from), 16);
}

#[test]
fn an_absorbing_slab_transmits_the_beer_lambert_and_fresnel_series() {
    let l = [1.0f32, 1.0, 1.0];
    let (d, distance) = (0.5f32, 0.25f32);
    let color = Vec3::new(0.5, 0.7, 0.9);
    // A wide slab seen along its normal through a narrow field of view (within 0.6
    // degrees of normal incidence).
    let tris = box_triangles(
        Vec3::new(-5.0, -5.0, -d / 2.0),
        Vec3::new(5.0, 5.0, d / 2.0),
        0,
    );
    let cam = camera(Vec3::new(0.0, 0.0, 10.0), 0.02);
    let mut scene = Scene::new(
        "absorbing slab",
        tris,
        vec![glass(color, distance)],
        Some(cam),
    );
    scene.set_environment(Some(Environment::Constant(Vec3::from(l))));
    // Normal incidence, n = 1.5: F = ((n - 1) / (n + 1))^2, tau = c^(d / D); the slab
    // transmits T = (1 - F)^2 tau / (1 - F^2 tau^2) and reflects
    // R = F + (1 - F)^2 F tau^2 / (1 - F^2 tau^2), and the camera sees the background
    // through both.
    let f = ((1.5f64 - 1.0) / (1.5 + 1.0)).powi(2);
    let want = [0, 1, 2].map(|c| {
        let tau = (color[c] as f64).powf((d / distance) as f64);
        let t = (1.0 - f).powi(2) * tau / (1.0 - f * f * tau * tau);
        let r = f + (1.0 - f).powi(2) * f * tau * tau / (1.0 - f * f * tau * tau);
        (t + r) * l[c] as f64
    });
    assert_mean("absorbing slab", &scene, want, 16);
}

#[test]
fn khr_materials_volume_is_loaded_and_thickness_zero_is_thin_walled() {
    use common::gltf::Gltf;
    use serde_json::json;
    let d = common::Scratch::new("volume");
    let mut g = Gltf::new();
    let pos = g.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let idx = g.indices(&[0, 1, 2]);
    let mut materials = Vec::new();
    for thickness in [0.5, 0.0] {
        materials.push(g.material(json!({
            "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_volume": {"thicknessFactor": thickness,
                    "attenuationDistance": 2.0, "attenuationColor": [0.5, 0.25, 1.0]}
            }
        })));
    }
    for m in &materials {
        g.mesh(vec![
            json!({"attributes": {"POSITION": pos}, "indices": idx, "material": m}),
        ]);
    }
    let used = g.json["extensionsUsed"].as_array_mut().unwrap();
    used.push(json!("KHR_materials_transmission"));
    used.push(json!("KHR_materials_volume"));
    let scene = pathregen::scene::load_gltf(&g.write(&d, "volume.gltf")).unwrap();
    let solid = &scene.materials[0];
    assert!(!solid.thin_walled && solid.is_volume());
    assert_eq!(solid.attenuation_color, Vec3::new(0.5, 0.25, 1.0));
    assert_eq!(solid.attenuation_distance, 2.0);
    let sigma = solid.absorption();
    assert!((sigma.x - 2f32.ln() / 2.0).abs() < 1e-6 && sigma.z == 0.0);
    assert!(scene.materials[1].thin_walled && !scene.materials[1].is_volume());
    assert_eq!(scene.materials[1].absorption(), Vec3::ZERO);
    let _ = std::fs::remove_dir_all(&d);
}
