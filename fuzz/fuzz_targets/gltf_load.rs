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
    if scene.triangles.len() > MAX_BVH_TRIANGLES {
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
    let (lo, hi) = scene.bounds();
    let dir = ((lo + hi) * 0.5 - c.position).normalize_or_zero();
    if dir != glam::Vec3::ZERO {
        let _ = bvh.trace_closest(c.position, dir, 0.0, f32::INFINITY);
    }
});
