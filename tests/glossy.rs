//! Renders with the glTF BSDF's specular and transmissive lobes: no NaN or Inf, and NO,
//! PR and BDPT agree within their noise (PR renders the same pixel samples as NO, so the
//! means differ by noise and the lm cut, which c = 1e-4 keeps far below it; BDPT is an
//! independent estimator, here through its delta-lobe and solid-dielectric cases).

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

/// NO against each of `others` (spp samples per pixel, 6 seeds each): the image means
/// within 4 sigma of their joint noise plus 0.2%, and every 8x8-pixel block within 5
/// sigma (the spread of its means over the seeds) plus 3%.
fn no_agrees_with(scene: &Scene, spp: u32, others: &[(&str, Mode)]) {
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, scene).unwrap();
    let camera = &scene.camera;
    let blocks = |seeds: &[pathregen::output::Image]| -> Vec<[(f64, f64); 3]> {
        let per_seed: Vec<Vec<[f64; 3]>> =
            seeds.iter().map(|im| common::block_means(im, 8)).collect();
        (0..per_seed[0].len())
            .map(|i| {
                [0, 1, 2].map(|c| {
                    common::mean_and_error(&per_seed.iter().map(|b| b[i][c]).collect::<Vec<_>>())
                })
            })
            .collect()
    };
    let (_, no, no_seeds) = common::render_batches(&renderer, &settings(Mode::No), camera, spp, 6);
    let no_blocks = blocks(&no_seeds);
    for &(name, mode) in others {
        let (_, other, seeds) = common::render_batches(&renderer, &settings(mode), camera, spp, 6);
        for c in 0..3 {
            let ((a, ea), (b, eb)) = (no[c], other[c]);
            let sigma = (ea * ea + eb * eb).sqrt();
            println!(
                "{} channel {c}: NO {a:.5} +- {ea:.5}, {name} {b:.5} +- {eb:.5}",
                scene.name
            );
            assert!(a > 0.0, "{}: channel {c} is black", scene.name);
            assert!(
                (a - b).abs() <= 4.0 * sigma + 2e-3 * a,
                "{} channel {c}: NO {a} vs {name} {b} (4 sigma {})",
                scene.name,
                4.0 * sigma
            );
        }
        for (i, (x, y)) in no_blocks.iter().zip(&blocks(&seeds)).enumerate() {
            for c in 0..3 {
                let ((a, ea), (b, eb)) = (x[c], y[c]);
                let tol = 5.0 * (ea * ea + eb * eb).sqrt() + 0.03 * a.max(b) + 1e-3;
                assert!(
                    (a - b).abs() <= tol,
                    "{} block {i} channel {c}: NO {a:.5} +- {ea:.5} vs {name} {b:.5} +- {eb:.5}",
                    scene.name
                );
            }
        }
    }
    common::assert_clean(&ctx);
}

/// The built-in Cornell box with its two boxes lifted 1 cm off the floor and made of
/// solid glass (KHR_materials_volume, ior 1.3; closed, wound outward, touching
/// nothing): the tall one smooth (Snell's refraction, delta lobes), absorbing and only
/// 60% transmissive, so that its inside also reflects diffusely (BDPT joins subpaths
/// there, inside the medium: the adjoint's refraction scale and the attenuation of
/// joined segments), the short one rough. At ior 1.5 total internal reflection traps
/// much of the light inside the tall box, in paths too long for path tracing to serve
/// as the reference within these samples (docs/bdpt.md).
fn solid_glass_cornell_box() -> Scene {
    let mut scene = pathregen::scene::cornell_box();
    let glass = |name: &str, t: f32, roughness: f32, color: Vec3, distance: f32| Material {
        transmission: t,
        roughness,
        specular: 1.0,
        ior: 1.3,
        thin_walled: false,
        thickness: 1.0,
        attenuation_color: color,
        attenuation_distance: distance,
        ..Material::diffuse(name, Vec3::ONE)
    };
    let first = scene.materials.len() as u32;
    scene.materials.push(glass(
        "smooth glass",
        0.6,
        0.0,
        Vec3::new(0.6, 0.8, 0.95),
        0.3,
    ));
    scene
        .materials
        .push(glass("rough glass", 1.0, 0.25, Vec3::ONE, f32::INFINITY));
    // Quads in builtin order: light, floor, ceiling, back, green, red, then the boxes
    // (short, tall; 12 triangles each).
    // The light quad (the first two triangles) made 2.5 times as wide, so that path
    // tracing finds the caustics of the glass (light seen through delta lobes) often
    // enough to serve as the reference.
    let centre = scene.triangles[0]
        .positions
        .iter()
        .chain(&scene.triangles[1].positions)
        .sum::<Vec3>()
        / 6.0;
    for t in &mut scene.triangles[..2] {
        for p in &mut t.positions {
            *p = centre + (*p - centre) * Vec3::new(2.5, 1.0, 2.5);
        }
    }
    scene.refresh_lights();
    let walls = 12;
    for (i, t) in scene.triangles.iter_mut().enumerate().skip(walls) {
        t.material = if i < walls + 12 { first + 1 } else { first };
        for p in &mut t.positions {
            p.y += 0.02;
        }
    }
    scene
}

#[test]
fn metal_mirror_glossy_and_glass_render_finite_and_no_matches_pr() {
    let scene = glossy_cornell_box();
    let f = pathregen::scene::ShadingFeatures::of(&scene);
    assert!(f.specular && f.transmission, "{f}");
    no_agrees_with(&scene, 32, &[("PR", Mode::Pr), ("BDPT", Mode::Bdpt)]);
}

#[test]
fn solid_glass_renders_finite_and_no_matches_pr_and_bdpt() {
    let scene = solid_glass_cornell_box();
    assert!(scene
        .materials
        .iter()
        .any(|m| m.is_volume() && m.has_delta_lobe()));
    no_agrees_with(&scene, 32, &[("PR", Mode::Pr), ("BDPT", Mode::Bdpt)]);
}

#[test]
fn mcguire_glossy_cornell_box_renders_finite_and_no_matches_pr() {
    let Some(path) = common::shared("scenes/cornell-box-mcguire/CornellBox-Glossy.gltf") else {
        return;
    };
    let scene = pathregen::scene::load_gltf(&path).expect("loading CornellBox-Glossy");
    no_agrees_with(&scene, 32, &[("PR", Mode::Pr), ("BDPT", Mode::Bdpt)]);
}
