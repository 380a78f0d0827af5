//! Regression tests of the gltf_load fuzz target (fuzz/fuzz_targets/gltf_load.rs): each
//! input under tests/fuzz-inputs/ once panicked, hung or broke a promise of the loader; now
//! it loads or fails with a message naming the file, and nothing panics, not even inside
//! the loader's unwind guard. Generated inputs cover what the fuzzer's small inputs cannot
//! reach (deep chains, heavy instancing).

use base64::Engine as _;
use pathregen::scene::{load_gltf, load_gltf_bytes, Scene, SceneBvh, SceneError};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::sync::Once;

thread_local! {
    static PANICKED: Cell<bool> = const { Cell::new(false) };
}

/// Records panics of this thread, caught ones included.
fn watch_panics() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICKED.with(|p| p.set(true));
            default(info);
        }));
    });
    PANICKED.with(|p| p.set(false));
}

fn input(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-inputs")
        .join(name)
}

/// Loads without any panic; checks an `Ok` scene the way the fuzz target does.
fn load_checked(path: &Path, bytes: Option<&[u8]>) -> Result<Scene, SceneError> {
    watch_panics();
    let result = match bytes {
        Some(b) => load_gltf_bytes(path, b),
        None => load_gltf(path),
    };
    assert!(
        !PANICKED.with(|p| p.get()),
        "{}: the loader panicked",
        path.display()
    );
    if let Ok(scene) = &result {
        let c = &scene.camera;
        assert!(
            c.position.is_finite()
                && c.target.is_finite()
                && c.up.is_finite()
                && c.focus_distance.is_finite(),
            "{}: non-finite camera {c:?}",
            path.display()
        );
        assert!(scene
            .triangles
            .iter()
            .all(|t| t.positions.iter().all(|p| p.is_finite())));
        if scene.triangles.len() <= 20_000 {
            let bvh = SceneBvh::build(scene);
            assert_eq!(bvh.order.len(), scene.triangles.len());
        }
    }
    result
}

/// The file must be rejected with a message naming it and containing `needle`.
fn assert_rejected(path: &Path, bytes: Option<&[u8]>, needle: &str) {
    match load_checked(path, bytes) {
        Ok(_) => panic!("{}: accepted", path.display()),
        Err(e) => {
            let msg = e.to_string();
            let file = path.file_name().unwrap().to_string_lossy();
            assert!(msg.contains(&*file), "message does not name {file}: {msg}");
            assert!(
                msg.to_lowercase().contains(&needle.to_lowercase()),
                "message lacks '{needle}': {msg}"
            );
        }
    }
}

#[test]
fn glb_length_below_its_header_is_a_parse_error() {
    // Fuzzer: "glTF", version 0x1d00, length 0: the gltf crate computed `length - 12`
    // (overflow panic in checked builds); now the GLB header is checked first.
    assert_rejected(&input("glb-length-below-header.glb"), None, "GLB");
}

#[test]
fn position_accessor_that_does_not_exist_is_a_parse_error() {
    // Fuzzer: POSITION names accessor 3 of none; gltf-json's validation indexed it
    // unchecked (index out of bounds panic, caught by the unwind guard).
    assert_rejected(
        &input("position-accessor-missing.gltf"),
        None,
        "refers to accessor 3",
    );
}

#[test]
fn vertices_too_far_for_single_precision_tracing_are_rejected() {
    // Fuzzer: finite f32 vertices near 1e30 and no camera: the framing camera and the
    // focus distance overflowed to infinity.
    assert_rejected(&input("far-vertices-no-camera.gltf"), None, "beyond");
}

#[test]
fn a_camera_in_a_scene_without_triangles_stays_finite() {
    // Review: the focus distance came from empty bounds (inf - inf = NaN).
    let scene = load_checked(&input("camera-without-triangles.gltf"), None).unwrap();
    assert!(scene.camera_from_scene);
    assert!(scene.triangles.is_empty());
}

/// A one-triangle glTF with the buffer embedded; `edit` changes the JSON.
fn triangle(edit: impl FnOnce(&mut serde_json::Value, &mut Vec<u8>)) -> Vec<u8> {
    let mut bin = Vec::new();
    for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    let mut json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36}]
    });
    edit(&mut json, &mut bin);
    if json["buffers"][0].get("uri").is_none() {
        json["buffers"][0]["byteLength"] = bin.len().into();
        json["buffers"][0]["uri"] = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        )
        .into();
    }
    serde_json::to_vec(&json).unwrap()
}

#[test]
fn the_generated_triangle_loads() {
    let scene = load_checked(Path::new("ok.gltf"), Some(&triangle(|_, _| {}))).unwrap();
    assert_eq!(scene.triangles.len(), 1);
}

#[test]
fn a_node_chain_deeper_than_the_limit_is_rejected_without_recursion() {
    // 200 000 nested nodes overflowed the stack of the recursive visit.
    let bytes = triangle(|j, _| {
        let n = 200_000;
        let mut nodes: Vec<serde_json::Value> = (0..n - 1)
            .map(|i| serde_json::json!({"children": [i + 1]}))
            .collect();
        nodes.push(serde_json::json!({"mesh": 0}));
        j["nodes"] = nodes.into();
    });
    assert_rejected(Path::new("deep.gltf"), Some(&bytes), "levels deep");
}

#[test]
fn a_node_chain_within_the_limit_loads() {
    let bytes = triangle(|j, _| {
        let n = 1000;
        let mut nodes: Vec<serde_json::Value> = (0..n - 1)
            .map(|i| serde_json::json!({"children": [i + 1], "translation": [0.001, 0, 0]}))
            .collect();
        nodes.push(serde_json::json!({"mesh": 0}));
        j["nodes"] = nodes.into();
    });
    let scene = load_checked(Path::new("chain.gltf"), Some(&bytes)).unwrap();
    assert_eq!(scene.triangles.len(), 1);
}

#[test]
fn a_node_cycle_is_rejected() {
    let bytes = triangle(|j, _| {
        j["nodes"] = serde_json::json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    });
    assert_rejected(Path::new("cycle.gltf"), Some(&bytes), "reached twice");
}

#[test]
fn instancing_past_the_triangle_limit_is_rejected_before_reading() {
    // 2^16 triangles (u8 indices, all 0) instanced by 1025 nodes: 2^26 + 2^16 triangles,
    // over the limit, from about 300 KB; rejected before any geometry is read.
    let bytes = triangle(|j, bin| {
        let count = 3 << 16;
        bin.resize(36 + count, 0);
        j["accessors"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"bufferView": 1, "componentType": 5121, "count": count, "type": "SCALAR"}));
        j["bufferViews"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"buffer": 0, "byteOffset": 36, "byteLength": count}));
        j["meshes"][0]["primitives"][0]["indices"] = 1.into();
        let n = 1025;
        j["nodes"] = (0..n).map(|_| serde_json::json!({"mesh": 0})).collect();
        j["scenes"][0]["nodes"] = (0..n).collect();
    });
    assert_rejected(Path::new("instanced.gltf"), Some(&bytes), "more than");
}

#[test]
fn an_accessor_count_of_2_pow_31_is_rejected_before_allocating() {
    let bytes = triangle(|j, _| j["accessors"][0]["count"] = (1u64 << 31).into());
    assert_rejected(Path::new("count.gltf"), Some(&bytes), "past the end");
}

#[test]
fn a_nan_transform_is_rejected() {
    let bytes = triangle(|j, _| {
        j["nodes"][0]["rotation"] = serde_json::json!([0.0, 0.0, 0.0, 0.0]);
        j["nodes"][0]["scale"] = serde_json::json!([1e300, 1, 1]);
    });
    assert_rejected(Path::new("nan.gltf"), Some(&bytes), "non-finite transform");
}

#[test]
fn a_uri_that_decodes_to_invalid_utf8_is_rejected() {
    // The gltf crate's importer unwraps the percent-decoding of relative URIs.
    let bytes = triangle(|j, _| j["buffers"][0]["uri"] = "%FF%FE.bin".into());
    assert_rejected(Path::new("uri.gltf"), Some(&bytes), "percent-encoded");
}

#[test]
fn truncated_glb_chunks_are_parse_errors() {
    let json = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}]} "#;
    assert_eq!(json.len() % 4, 0);
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    let total = 12 + 8 + json.len() + 8 + 16;
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(json);
    glb.extend_from_slice(&16u32.to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&[0; 16]);
    load_checked(Path::new("whole.glb"), Some(&glb)).unwrap();
    // Every cut: in the header, the JSON chunk, the BIN chunk header or its data.
    for cut in 0..glb.len() {
        let bytes = &glb[..cut];
        match load_checked(Path::new("cut.glb"), Some(bytes)) {
            Ok(_) => panic!("cut at {cut}: accepted"),
            Err(e) => assert!(e.to_string().contains("cut.glb"), "{e}"),
        }
    }
}

#[test]
fn a_camera_without_the_object_its_type_names_is_rejected() {
    // Review: "type": "perspective" with only "orthographic" passes gltf-json's
    // validation; gltf's Camera::projection then unwrapped the missing object.
    assert_rejected(
        &input("camera-type-without-its-object.gltf"),
        None,
        "camera 0",
    );
}

#[test]
fn an_embedded_image_without_a_mime_type_is_rejected() {
    // Review: gltf's Image::source unwraps mimeType when bufferView is set.
    assert_rejected(&input("image-view-without-mime-type.gltf"), None, "image 0");
}

#[test]
fn an_image_without_uri_or_buffer_view_is_rejected() {
    // Review: gltf's Image::source unwraps the uri when there is no bufferView.
    assert_rejected(&input("image-without-source.gltf"), None, "image 0");
}

#[test]
fn an_accessor_with_count_zero_is_rejected() {
    // Fuzzer: a Cornell box GLB whose index accessor had "count": 0; the gltf crate's
    // reader computed `count - 1` (overflow panic in checked builds; in release the
    // indices silently read as absent).
    assert_rejected(
        &input("index-accessor-count-zero.gltf"),
        None,
        "has count 0",
    );
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "obvhs validates its CWBVH in debug builds and asserts on this scene"
)]
fn a_scene_of_extreme_extent_builds_a_bvh() {
    // Fuzzer: unit-scale boxes plus one sliver reaching z = -204 * 2^21. obvhs's
    // debug-only validator asserts (a child origin outside its parent's quantized box);
    // release builds must still load it and build a BVH over every triangle.
    let scene = load_checked(&input("bvh-extreme-extent.glb"), None).unwrap();
    assert_eq!(scene.triangles.len(), 11);
}

/// Scene triangles (of at most `max_area`) that a ray aimed at their centroid misses.
fn missed_triangles(scene: &Scene, max_area: f32) -> Vec<usize> {
    let bvh = SceneBvh::build(scene);
    let mut missed = Vec::new();
    for (i, t) in scene.triangles.iter().enumerate() {
        let n = t.geometric_normal();
        if n == glam::Vec3::ZERO || t.area() > max_area {
            continue;
        }
        let c = (t.positions[0] + t.positions[1] + t.positions[2]) / 3.0;
        if bvh.trace_closest(c + n * 0.5, -n, 0.0, 1.0).is_none() {
            missed.push(i);
        }
    }
    missed
}

#[test]
#[ignore = "known issue: obvhs 0.4 quantizes child boxes relative to an f32 origin; in a \
            scene of extent 4e8 the rounding of (child min - origin) drops unit-scale geometry"]
fn a_scene_of_extreme_extent_keeps_its_small_triangles_traceable() {
    // Every ray toward the 10 unit-scale triangles misses (they all hit without the
    // sliver). Fix belongs in the BVH (src/scene/bvh.rs or obvhs), not the loader.
    let scene = load_checked(&input("bvh-extreme-extent.glb"), None).unwrap();
    assert_eq!(missed_triangles(&scene, 1e3), Vec::<usize>::new());
}
