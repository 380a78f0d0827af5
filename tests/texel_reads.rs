//! The kernels read the scene's read-only arrays through storage buffers (as on GPUs) or
//! through uniform texel buffers (as on llvmpipe; `Context::texel_reads`). Both read the
//! same words, so every integrator must trace the same rays and paths either way, and
//! give the same pixels up to float contraction (the two SPIR-V builds are compiled
//! apart). The traversal itself is checked hit for hit in both ways by
//! tests/gpu_traversal.rs.

mod common;

use pathregen::render::{RenderSettings, Renderer};
use pathregen::scene::Scene;

fn reads_agree(what: &str, scene: &Scene, spp: u32) {
    let storage = common::gpu_with_reads(Some(false));
    let texel = common::gpu_with_reads(Some(true));
    assert!(!storage.texel_reads() && texel.texel_reads());
    let on_storage = Renderer::new(&storage, scene).unwrap();
    let on_texel = Renderer::new(&texel, scene).unwrap();
    for (name, integrator) in common::integrators() {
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
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/study/caustic.gltf");
    let scene = pathregen::scene::load_gltf(&path).unwrap();
    reads_agree("caustic", &scene, 4);
}
