//! glTF/GLB bytes -> `load_gltf_bytes` -> (small scenes) `SceneBvh::build`.
//! A panic, hang or huge allocation anywhere is a finding; so is an `Ok` scene that breaks
//! the loader's promises (non-finite positions, bad material index, non-finite camera)
//! or an error that does not name the file.

#![no_main]

use libfuzzer_sys::fuzz_target;
use pathregen::scene::{load_gltf_bytes, SceneBvh};
use std::path::Path;

/// Scenes above this many triangles load but skip the BVH, to keep executions fast.
const MAX_BVH_TRIANGLES: usize = 20_000;
/// Scenes reaching beyond this |coordinate| skip the BVH: fuzz builds have debug
/// assertions, under which obvhs validates each CWBVH with an absolute 1e-5 tolerance,
/// and its f32 quantization (child min - node origin) is only accurate to about
/// ulp(|origin|), above 1e-5 past |x| = 128. The finding (a box off by up to that ulp,
/// which can drop small geometry in scenes of extreme extent) is kept as
/// tests/fuzz_regressions.rs `a_scene_of_extreme_extent_*`.
const MAX_BVH_COORDINATE: f32 = 64.0;

fuzz_target!(|data: &[u8]| {
    // A directory that does not exist: relative URIs resolve to nothing on disk.
    let path = Path::new("/nonexistent-pathregen-fuzz/fuzz-input.glb");
    let scene = match load_gltf_bytes(path, data) {
        Ok(scene) => scene,
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains("fuzz-input.glb"),
                "error does not name the file: {msg}"
            );
            return;
        }
    };
    for t in &scene.triangles {
        assert!(
            t.positions.iter().all(|p| p.is_finite()),
            "non-finite position"
        );
        assert!(t.normals.iter().all(|n| n.is_finite()), "non-finite normal");
        assert!(
            (t.material as usize) < scene.materials.len(),
            "material index out of range"
        );
    }
    let c = &scene.camera;
    assert!(
        c.position.is_finite() && c.target.is_finite() && c.up.is_finite(),
        "non-finite camera {c:?}"
    );
    assert!(
        c.focus_distance.is_finite(),
        "non-finite focus distance {c:?}"
    );
    let _ = scene.summary();
    let (lo, hi) = scene.bounds();
    if scene.triangles.len() > MAX_BVH_TRIANGLES
        || lo.abs().max(hi.abs()).max_element() > MAX_BVH_COORDINATE
    {
        return;
    }
    let bvh = SceneBvh::build(&scene);
    assert_eq!(bvh.order.len(), scene.triangles.len());
    let mut seen = vec![false; scene.triangles.len()];
    for &i in &bvh.order {
        assert!(
            !std::mem::replace(&mut seen[i as usize], true),
            "triangle {i} twice in the BVH"
        );
    }
    // One ray from the camera through the scene centre must not panic.
    let dir = ((lo + hi) * 0.5 - c.position).normalize_or_zero();
    if dir != glam::Vec3::ZERO {
        let _ = bvh.trace_closest(c.position, dir, 0.0, f32::INFINITY);
    }
});
