//! `pathregen info SCENE`: triangles, materials, lights, cameras, bounds, the glTF
//! features used and what is not modelled, without opening a device.

mod common;

use common::cli::*;
use common::gltf::*;
use serde_json::json;

#[test]
fn info_lists_what_the_scene_holds() {
    let d = tmp("info");
    let mut g = Gltf::new();
    g.json["extensionsUsed"] = json!([
        "KHR_materials_emissive_strength",
        "KHR_materials_transmission"
    ]);
    let lamp = g.material(emitter(2.0));
    let glass = g.material(json!({
        "name": "glass",
        "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.6, 0.7, 1.0], "metallicFactor": 0.0},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}},
    }));
    let strip = g.vec3(&[
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [1.0, 1.0, -1.0],
    ]);
    let colors = g.vec3(&[[1.0, 0.5, 0.5]; 4]);
    g.mesh(vec![
        json!({"attributes": {"POSITION": strip}, "mode": 5, "material": lamp}),
        json!({"attributes": {"POSITION": strip, "COLOR_0": colors}, "mode": 0, "material": glass}),
    ]);
    g.camera("persp", perspective_90(), [0.0, 0.0, 1.0], NO_ROTATION);
    g.camera(
        "top",
        json!({"type": "orthographic", "orthographic": {"xmag": 2.0, "ymag": 1.5, "znear": 0.1, "zfar": 9.0}}),
        [0.0, 0.0, 5.0],
        NO_ROTATION,
    );
    let p = g.write(&d, "info.gltf");
    let o = run_in(&d, &["info", p.to_str().unwrap()]);
    let e = assert_ok(&o, "info");
    assert!(!e.contains("device:"), "info opened a device: {e}");
    let out = stdout(&o);
    for needle in [
        "scene: info.gltf",
        "triangles: 2",
        "materials: 2 (1 emissive)",
        "1 'glass': base colour (0.500, 0.600, 0.700)",
        "lights: 2 emissive triangles",
        "cameras: 2",
        "0 'persp': perspective, yfov 90.0 degrees",
        "1 'top': orthographic, xmag 2, ymag 1.5",
        "bounds: (-1.00, -1.00, -1.00) to (1.00, 1.00, -1.00)",
        "triangle strips",
        "points",
        "vertex colours (COLOR_0)",
        "perspective cameras",
        "orthographic cameras",
        "extension KHR_materials_transmission",
        "skipped 1 point or line primitive",
    ] {
        assert!(out.contains(needle), "info lacks '{needle}':\n{out}");
    }
    assert!(
        !out.contains("not modelled: KHR_materials_transmission"),
        "transmission is modelled:\n{out}"
    );
    assert!(files(&d) == ["info.gltf"], "{:?}", files(&d));
}

#[test]
fn info_says_where_an_automatic_camera_goes_and_fails_on_a_missing_file() {
    let d = tmp("info-auto");
    let mut g = Gltf::new();
    let m = g.material(emitter(1.0));
    let pos = g.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    g.mesh(vec![
        json!({"attributes": {"POSITION": pos}, "material": m}),
    ]);
    let p = g.write(&d, "tri.gltf");
    let o = run_in(&d, &["info", p.to_str().unwrap()]);
    assert_ok(&o, "info tri");
    let out = stdout(&o);
    assert!(out.contains("cameras: none"), "{out}");
    assert!(
        out.contains("automatic camera: tri.gltf has no camera and is not enclosed"),
        "{out}"
    );
    let o = run_in(&d, &["info", "/nonexistent/s.gltf"]);
    assert_fails(&o, "missing", "/nonexistent/s.gltf: cannot read");
    let o = run_in(&d, &["info"]);
    assert!(stdout(&o).contains("cornell-box (built-in)"));
}
