//! The kernels read the scene's read-only arrays through storage buffers (as on GPUs) or
//! through uniform texel buffers (as on llvmpipe; `Context::texel_reads`). Both read the
//! same words, so every integrator must trace the same rays and paths either way, and
//! give the same pixels up to float contraction (the two SPIR-V builds are compiled
//! apart). The traversal itself is checked hit for hit in both ways by
//! tests/gpu_traversal.rs.

mod common;

use common::gltf::{png, quad, Gltf};
use pathregen::render::{RenderSettings, Renderer};
use pathregen::scene::Scene;
use serde_json::json;

fn reads_agree(what: &str, scene: &Scene, spp: u32) {
    reads_agree_for(what, scene, spp, common::integrators());
}

fn reads_agree_for(
    what: &str,
    scene: &Scene,
    spp: u32,
    integrators: Vec<(&'static str, RenderSettings)>,
) {
    let storage = common::gpu_with_reads(Some(false));
    let texel = common::gpu_with_reads(Some(true));
    assert!(!storage.texel_reads() && texel.texel_reads());
    let on_storage = Renderer::new(&storage, scene).unwrap();
    let on_texel = Renderer::new(&texel, scene).unwrap();
    for (name, integrator) in integrators {
        let settings = RenderSettings {
            width: 24,
            height: 24,
            seed: 11,
            ..integrator
        };
        let (a, a_stats) = on_storage.render(&settings, &scene.camera, spp).unwrap();
        let (b, b_stats) = on_texel.render(&settings, &scene.camera, spp).unwrap();
        let counts = |s: &pathregen::render::RenderStats| {
            (
                s.camera_rays,
                s.extension_rays,
                s.shadow_rays,
                s.paths_completed,
                s.path_segments,
            )
        };
        assert_eq!(
            counts(&a_stats),
            counts(&b_stats),
            "{what}, {name}: rays and paths, storage against texel reads"
        );
        assert!(a.mean().iter().all(|&m| m > 0.0), "{what}, {name}: black");
        let worst = common::worst_pixel_difference(&b, &a);
        assert!(
            worst <= 1.0,
            "{what}, {name}: a pixel differs by {worst:.2}x the tolerance between the reads"
        );
    }
    drop((on_storage, on_texel));
    common::assert_clean(&storage);
    common::assert_clean(&texel);
}

#[test]
fn texel_and_storage_reads_render_the_cornell_box_alike() {
    reads_agree("Cornell box", &pathregen::scene::cornell_box(), 4);
}

/// Solid glass under a small light: delta refraction, media, caustics for BDPT.
#[test]
fn texel_and_storage_reads_render_solid_glass_alike() {
    reads_agree("caustic", &common::study_scene("caustic"), 4);
}

/// Every texture path of the kernels: a bilinear base colour (repeat) and a normal map on
/// the floor, an alpha-masked quad above it (traversal's alpha test), and a light painted
/// by a nearest emissive texture (clamp), seen from above.
#[test]
fn texel_and_storage_reads_render_textures_alike() {
    let mut g = Gltf::new();
    let checker: Vec<[u8; 4]> = (0..16)
        .map(|i| {
            if (i + i / 4) % 2 == 0 {
                [230, 200, 90, 255]
            } else {
                [30, 60, 200, 255]
            }
        })
        .collect();
    let linear = json!({"magFilter": 9729, "wrapS": 10497, "wrapT": 10497});
    let nearest = json!({"magFilter": 9728, "wrapS": 33071, "wrapT": 33071});
    let base = g.texture("image/png", &png(4, 4, &checker), linear.clone());
    let bumps: Vec<[u8; 4]> = (0..4).map(|i| [100 + 40 * i, 140, 230, 255]).collect();
    let normals = g.texture("image/png", &png(2, 2, &bumps), linear.clone());
    let holes: Vec<[u8; 4]> = (0..4)
        .map(|i| [200, 200, 200, if i % 3 == 0 { 0 } else { 255 }])
        .collect();
    let mask = g.texture("image/png", &png(2, 2, &holes), nearest.clone());
    let paint = [
        [255, 255, 255, 255],
        [255, 120, 40, 255],
        [40, 90, 255, 255],
        [90, 255, 90, 255],
    ];
    let glow = g.texture("image/png", &png(2, 2, &paint), nearest);
    let floor = g.lambert_material(json!({"pbrMetallicRoughness": {
        "baseColorTexture": {"index": base}, "metallicFactor": 0.0},
        "normalTexture": {"index": normals, "scale": 0.8}}));
    let screen = g.lambert_material(json!({"alphaMode": "MASK", "alphaCutoff": 0.5,
        "pbrMetallicRoughness": {"baseColorTexture": {"index": mask}, "metallicFactor": 0.0}}));
    let light = g.lambert_material(json!({"emissiveFactor": [2.0, 2.0, 2.0],
        "emissiveTexture": {"index": glow},
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}));
    // Horizontal quads at height y, x and z in [-s, s], facing up or down.
    let level = |g: &mut Gltf, y: f32, s: f32, up: bool, material: usize| {
        let mut p = [[-s, y, s], [s, y, s], [s, y, -s], [-s, y, -s]];
        if !up {
            p.reverse();
        }
        let uv = p.map(|q| [q[0] + 0.5, q[2] + 0.5]);
        let prim = quad(g, p, uv, None, material);
        g.mesh(vec![prim]);
    };
    level(&mut g, 0.0, 1.0, true, floor);
    level(&mut g, 0.6, 0.5, true, screen);
    level(&mut g, 2.0, 1.0, false, light);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    // A pinhole (BDPT's camera) looking down.
    g.camera(
        "down",
        common::gltf::perspective_90(),
        [0.0, 1.5, 0.0],
        [-h, 0.0, 0.0, h],
    );
    let dir = common::Scratch::new("texel-reads-textures");
    let path = g.write(&dir, "textures.gltf");
    let scene = pathregen::scene::load_gltf(&path).unwrap();
    let features = pathregen::scene::ShadingFeatures::of(&scene);
    assert!(
        features.textures && features.normal_maps && features.alpha,
        "{features:?}"
    );
    reads_agree("textures", &scene, 4);
}

/// The other emitters: a point and a spot light (KHR_lights_punctual) in the Cornell box,
/// its ceiling removed under an environment map with one bright texel (importance
/// sampled through its tables). BDPT does not take these emitters.
#[test]
fn texel_and_storage_reads_render_punctual_lights_and_an_environment_alike() {
    use glam::Vec3;
    use pathregen::scene::{Environment, EnvironmentMap, PunctualKind, PunctualLight};
    let mut scene = common::open_cornell_box();
    let (w, h) = (8u32, 4u32);
    let mut texels: Vec<Vec3> = (0..w * h)
        .map(|i| Vec3::new(0.2, 0.3, 0.4) * (1.0 + (i % 3) as f32))
        .collect();
    texels[(w + 5) as usize] = Vec3::splat(40.0);
    scene.set_environment(Some(Environment::Map(EnvironmentMap {
        source: "generated".into(),
        width: w,
        height: h,
        texels,
    })));
    let light = |kind, position: Vec3, direction: Vec3| PunctualLight {
        name: "test".into(),
        kind,
        position,
        direction,
        color: Vec3::new(1.0, 0.8, 0.6),
        intensity: 0.5,
        range: Some(4.0),
    };
    scene.punctual_lights = vec![
        light(PunctualKind::Point, Vec3::new(-0.4, 0.5, 0.2), Vec3::NEG_Z),
        light(
            PunctualKind::Spot {
                inner_cone: 0.3,
                outer_cone: 0.6,
            },
            Vec3::new(0.4, 0.8, 0.0),
            Vec3::NEG_Y,
        ),
    ];
    let features = pathregen::scene::ShadingFeatures::of(&scene);
    assert!(
        features.punctual_lights && features.environment,
        "{features:?}"
    );
    reads_agree_for(
        "punctual and environment",
        &scene,
        4,
        common::integrators_for_all_emitters(),
    );
}
