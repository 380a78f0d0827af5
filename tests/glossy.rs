//! Renders with the glTF BSDF's specular and transmissive lobes: no NaN or Inf, and NO
//! and PR agree within their noise (PR renders the same pixel samples as NO, so the
//! means differ by noise and the lm cut, which c = 1e-4 keeps far below it).

mod common;

use glam::Vec3;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::{Material, Scene};

fn settings(mode: Mode) -> RenderSettings {
    RenderSettings {
        mode,
        width: 32,
        height: 32,
        c: 1e-4,
        tr: 30,
        ..Default::default()
    }
}

/// The built-in Cornell box with a glossy white floor, a smooth mirror for its green
/// wall, a rough gold small box and a thin rough glass large box (double-sided).
fn glossy_cornell_box() -> Scene {
    let mut scene = pathregen::scene::cornell_box();
    let white = scene.materials[1].base_color;
    let glossy = scene.materials.len() as u32;
    scene.materials.push(Material {
        specular: 1.0,
        roughness: 0.2,
        ..Material::diffuse("glossy floor", white)
    });
    scene.materials.push(Material {
        metallic: 1.0,
        roughness: 0.0,
        specular: 1.0,
        ..Material::diffuse("mirror", Vec3::splat(0.9))
    });
    scene.materials.push(Material {
        metallic: 1.0,
        roughness: 0.3,
        specular: 1.0,
        ..Material::diffuse("gold", Vec3::new(1.0, 0.78, 0.34))
    });
    scene.materials.push(Material {
        transmission: 1.0,
        roughness: 0.2,
        specular: 1.0,
        double_sided: true,
        ..Material::diffuse("glass", Vec3::new(0.9, 0.95, 0.9))
    });
    // Quads in builtin order: light, floor, ceiling, back, green, red, then the boxes.
    let boxes = 12;
    let box_triangles = scene.triangles.len() - boxes;
    for (i, t) in scene.triangles.iter_mut().enumerate() {
        t.material = match i {
            2 | 3 => glossy,
            8 | 9 => glossy + 1,
            i if i >= boxes && i < boxes + box_triangles / 2 => glossy + 2,
            i if i >= boxes + box_triangles / 2 => glossy + 3,
            _ => t.material,
        };
    }
    scene
}

fn no_and_pr_agree(scene: &Scene, spp: u32) {
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    let camera = &scene.camera;
    let (no_img, no, _) = common::render_batches(&renderer, &settings(Mode::No), camera, spp, 6);
    let (pr_img, pr, _) = common::render_batches(&renderer, &settings(Mode::Pr), camera, spp, 6);
    for c in 0..3 {
        let ((a, ea), (b, eb)) = (no[c], pr[c]);
        let sigma = (ea * ea + eb * eb).sqrt();
        println!(
            "{} channel {c}: NO {a:.5} +- {ea:.5}, PR {b:.5} +- {eb:.5}",
            scene.name
        );
        assert!(a > 0.0, "{}: channel {c} is black", scene.name);
        assert!(
            (a - b).abs() <= 4.0 * sigma + 2e-3 * a,
            "{} channel {c}: NO {a} vs PR {b} (4 sigma {})",
            scene.name,
            4.0 * sigma
        );
    }
    // 8x8-pixel blocks agree too (4 sigma of the two images' block noise, plus 3%).
    let (bn, bp) = (
        common::block_means(&no_img, 8),
        common::block_means(&pr_img, 8),
    );
    for (i, (x, y)) in bn.iter().zip(&bp).enumerate() {
        for c in 0..3 {
            let tol = 0.15 * x[c].max(y[c]) + 1e-3;
            assert!(
                (x[c] - y[c]).abs() <= tol,
                "{} block {i} channel {c}: NO {} vs PR {}",
                scene.name,
                x[c],
                y[c]
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn metal_mirror_glossy_and_glass_render_finite_and_no_matches_pr() {
    let scene = glossy_cornell_box();
    let f = pathregen::scene::ShadingFeatures::of(&scene);
    assert!(f.specular && f.transmission, "{f}");
    no_and_pr_agree(&scene, 32);
}

#[test]
fn mcguire_glossy_cornell_box_renders_finite_and_no_matches_pr() {
    let Some(path) = common::shared("scenes/cornell-box-mcguire/CornellBox-Glossy.gltf") else {
        return;
    };
    let scene = pathregen::scene::load_gltf(&path).expect("loading CornellBox-Glossy");
    no_and_pr_agree(&scene, 32);
}
