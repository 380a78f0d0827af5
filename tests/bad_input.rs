//! Bad input, each its own test: the message names the file or flag and the problem, the
//! exit code is non-zero, nothing panics, and no output file appears.

mod common;

use base64::Engine as _;
use common::Scratch;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dir(name: &str) -> Scratch {
    Scratch::new(&format!("bad-{name}"))
}

fn render(scene: &Path, out_dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .arg("render")
        .arg(scene)
        .args([
            "--width", "8", "--height", "8", "--spp", "1", "--tr", "4", "-o",
        ])
        .arg(out_dir.join("out.exr"))
        .output()
        .unwrap()
}

fn assert_rejected(name: &str, scene: &Path, needle: &str) {
    let d = scene.parent().unwrap();
    let o = render(scene, d);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{name}: accepted");
    assert_eq!(o.status.code(), Some(1), "{name}: exit code");
    assert!(!stderr.contains("panicked"), "{name}: panicked: {stderr}");
    let file = scene.file_name().unwrap().to_string_lossy();
    assert!(
        stderr.contains(&*file),
        "{name}: message does not name {file}: {stderr}"
    );
    assert!(
        stderr.to_lowercase().contains(&needle.to_lowercase()),
        "{name}: message lacks '{needle}': {stderr}"
    );
    assert!(
        !d.join("out.exr").exists() && !d.join("out.png").exists(),
        "{name}: an output was written"
    );
}

/// A one-triangle emissive glTF; `edit` may change the JSON and the buffer bytes.
fn triangle_gltf(
    edit: impl FnOnce(&mut serde_json::Value, &mut Vec<u8>),
) -> (serde_json::Value, Vec<u8>) {
    let mut bin = Vec::new();
    for v in [[-1.0f32, -1.0, -3.0], [1.0, -1.0, -3.0], [0.0, 1.0, -3.0]] {
        for c in v {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let mut json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"emissiveFactor": [1.0, 1.0, 1.0], "pbrMetallicRoughness": {"metallicFactor": 0.0}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [-1.0, -1.0, -3.0], "max": [1.0, 1.0, -3.0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "buffers": [{"byteLength": 44}]
    });
    edit(&mut json, &mut bin);
    (json, bin)
}

fn write_gltf(d: &Path, name: &str, (mut json, bin): (serde_json::Value, Vec<u8>)) -> PathBuf {
    if json["buffers"][0].get("uri").is_none() {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        );
        json["buffers"][0]["uri"] = serde_json::Value::String(uri);
    }
    let p = d.join(name);
    std::fs::write(&p, serde_json::to_string(&json).unwrap()).unwrap();
    p
}

fn write_glb(d: &Path, name: &str, (json, mut bin): (serde_json::Value, Vec<u8>)) -> PathBuf {
    let mut js = serde_json::to_vec(&json).unwrap();
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    let p = d.join(name);
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn the_valid_triangle_renders() {
    // The base case of the mutations below is accepted, as glTF and as GLB.
    let d = dir("valid");
    let gltf = write_gltf(&d, "ok.gltf", triangle_gltf(|_, _| {}));
    let o = render(&gltf, &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let glb = write_glb(
        &d,
        "ok.glb",
        triangle_gltf(|j, _| j["buffers"][0]["byteLength"] = 44.into()),
    );
    let o = render(&glb, &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn missing_file() {
    let d = dir("missing");
    assert_rejected("missing file", &d.join("nothing-here.gltf"), "cannot read");
}

#[test]
fn not_a_gltf() {
    let d = dir("notgltf");
    let p = d.join("notes.gltf");
    std::fs::write(&p, "this is not a scene").unwrap();
    assert_rejected("not a glTF", &p, "not a valid glTF");
}

#[test]
fn truncated_glb() {
    let d = dir("truncated");
    let full = write_glb(&d, "full.glb", triangle_gltf(|_, _| {}));
    let bytes = std::fs::read(&full).unwrap();
    let p = d.join("cut.glb");
    std::fs::write(&p, &bytes[..bytes.len() - 20]).unwrap();
    std::fs::remove_file(full).unwrap();
    assert_rejected("truncated GLB", &p, "cut.glb");
}

#[test]
fn accessor_out_of_range() {
    let d = dir("accessor");
    let p = write_gltf(
        &d,
        "acc.gltf",
        triangle_gltf(|j, _| j["accessors"][0]["count"] = 30.into()),
    );
    assert_rejected("accessor out of range", &p, "past the end");
}

#[test]
fn buffer_view_out_of_range() {
    let d = dir("view");
    let p = write_gltf(
        &d,
        "view.gltf",
        triangle_gltf(|j, _| {
            j["bufferViews"][0]["byteLength"] = 400.into();
            j["accessors"][0]["count"] = 30.into();
        }),
    );
    assert_rejected("buffer view out of range", &p, "past the end");
}

#[test]
fn indices_past_the_vertex_count() {
    let d = dir("indices");
    let p = write_gltf(
        &d,
        "idx.gltf",
        triangle_gltf(|_, bin| {
            bin[36..38].copy_from_slice(&7u16.to_le_bytes());
        }),
    );
    assert_rejected("index past the vertex count", &p, "past the vertex count");
}

#[test]
fn nan_and_inf_positions() {
    for (name, v) in [("nan.gltf", f32::NAN), ("inf.gltf", f32::INFINITY)] {
        let d = dir(name);
        let p = write_gltf(
            &d,
            name,
            triangle_gltf(|_, bin| {
                bin[4..8].copy_from_slice(&v.to_le_bytes());
            }),
        );
        assert_rejected(name, &p, "non-finite");
    }
}

#[test]
fn lines_only_are_skipped_and_leave_no_triangles() {
    // Not an error (points and lines are skipped), but said plainly.
    let d = dir("mode");
    let p = write_gltf(
        &d,
        "lines.gltf",
        triangle_gltf(|j, _| j["meshes"][0]["primitives"][0]["mode"] = 1.into()),
    );
    let o = render(&p, &d);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("skipped 1 point or line primitive")
            && stderr.contains("lines.gltf: the scene has no triangles"),
        "{stderr}"
    );
}

#[test]
fn missing_external_buffer() {
    let d = dir("extbuf");
    let p = write_gltf(
        &d,
        "ext.gltf",
        triangle_gltf(|j, _| j["buffers"][0]["uri"] = "missing.bin".into()),
    );
    assert_rejected("missing external buffer", &p, "missing.bin");
}

#[test]
fn missing_external_image() {
    let d = dir("extimg");
    let p = write_gltf(
        &d,
        "img.gltf",
        triangle_gltf(|j, _| {
            j["images"] = serde_json::json!([{"uri": "missing.png"}]);
            j["textures"] = serde_json::json!([{"source": 0}]);
            j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] =
                serde_json::json!({"index": 0});
        }),
    );
    // A missing image is a warning, its factor stands in.
    let o = render(&p, &d);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("missing.png") && stderr.contains("warning"),
        "{stderr}"
    );
}

/// Buffer and image URIs must stay inside the scene's folder: absolute paths, `..`
/// leading out and links pointing out are refused, naming the file; with
/// --allow-external-files they are read.
#[test]
fn files_outside_the_scene_folder_are_refused() {
    let outside = dir("outside");
    let d = dir("contained");
    let scene_dir = d.join("scene");
    std::fs::create_dir_all(&scene_dir).unwrap();
    let (json, bin) = triangle_gltf(|_, _| {});
    std::fs::write(outside.join("tri.bin"), &bin).unwrap();
    let abs = outside.join("tri.bin").display().to_string();
    #[cfg(unix)]
    std::os::unix::fs::symlink(outside.join("tri.bin"), scene_dir.join("link.bin")).unwrap();
    let up = format!(
        "../../{}/tri.bin",
        outside.file_name().unwrap().to_string_lossy()
    );
    for (name, uri) in [
        ("absolute.gltf", abs.as_str()),
        ("dotdot.gltf", up.as_str()),
        ("link.gltf", "link.bin"),
    ] {
        let mut j = json.clone();
        j["buffers"][0] = serde_json::json!({"uri": uri, "byteLength": bin.len()});
        let p = scene_dir.join(name);
        std::fs::write(&p, serde_json::to_vec(&j).unwrap()).unwrap();
        assert_rejected(name, &p, "outside the scene's folder");
        let o = Command::new(env!("CARGO_BIN_EXE_pathregen"))
            .args([
                "render",
                "--allow-external-files",
                "--width",
                "8",
                "--height",
                "8",
            ])
            .args(["--spp", "1", "--tr", "4", "-o"])
            .arg(scene_dir.join("ok.exr"))
            .arg(&p)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{name} with --allow-external-files: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let _ = std::fs::remove_file(scene_dir.join("ok.exr"));
        let _ = std::fs::remove_file(scene_dir.join("ok.png"));
    }
}

#[test]
fn a_scene_with_no_light_warns_that_the_image_will_be_black() {
    let d = dir("nolight");
    let p = write_gltf(
        &d,
        "dark.gltf",
        triangle_gltf(|j, _| j["materials"][0]["emissiveFactor"] = serde_json::json!([0, 0, 0])),
    );
    let o = render(&p, &d);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("dark.gltf") && stderr.contains("black"),
        "{stderr}"
    );
}

#[test]
fn no_vulkan_device_says_how_to_install_lavapipe() {
    let o = Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .args([
            "render", "--width", "4", "--height", "4", "--spp", "1", "-o",
        ])
        .arg(dir("novk").join("x.exr"))
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("mesa-vulkan-drivers") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn sigint_writes_the_image_so_far_and_exits_130() {
    let d = dir("sigint");
    let out = d.join("long.exr");
    let child = Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .args([
            "render",
            "--width",
            "32",
            "--height",
            "32",
            "--spp",
            "1000000",
            "--tr",
            "10",
            "--snapshot-every",
            "1",
            "--no-png",
            "-o",
        ])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until it renders (its first snapshot: the device is open, the Ctrl-C handler
    // installed and a pass done), then interrupt.
    common::cli::wait_for_file(&d.join("long-1spp.exr"), "first pass");
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let img = pathregen::output::Image::read_exr(&out).expect("the image so far, whole");
    assert!(img.all_finite() && img.mean()[0] > 0.0);
}

#[test]
fn a_scene_too_small_for_single_precision_is_refused() {
    let d = dir("tiny");
    let scene = write_gltf(
        &d,
        "tiny.gltf",
        triangle_gltf(|json, _| {
            json["nodes"][0]["scale"] = serde_json::json!([1e-12, 1e-12, 1e-12])
        }),
    );
    assert_rejected("tiny scene", &scene, "single precision");
    // A micrometre-sized scene still renders, lit by its emitter.
    let scene = write_gltf(
        &d,
        "small.gltf",
        triangle_gltf(|json, _| json["nodes"][0]["scale"] = serde_json::json!([1e-5, 1e-5, 1e-5])),
    );
    let o = Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .args(["info"])
        .arg(&scene)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("lights: 1 emissive triangles"), "{text}");
}

#[test]
fn a_folder_named_as_a_scene_is_not_a_regular_file() {
    let d = dir("folder-scene");
    let scene = d.join("folder.gltf");
    std::fs::create_dir(&scene).unwrap();
    assert_rejected("folder", &scene, "not a regular file");
}

#[test]
fn buffer_uris_that_name_a_folder_or_hold_no_base64_say_so() {
    let d = dir("buffer-uris");
    let folder = write_gltf(
        &d,
        "folder.gltf",
        triangle_gltf(|json, _| json["buffers"][0]["uri"] = serde_json::json!(".")),
    );
    assert_rejected("buffer URI '.'", &folder, "buffer 0 refers to");
    assert_rejected("buffer URI '.'", &folder, "not a regular file");
    let text = write_gltf(
        &d,
        "text.gltf",
        triangle_gltf(|json, _| {
            json["buffers"][0]["uri"] =
                serde_json::json!("data:application/octet-stream;base64,@@@@")
        }),
    );
    assert_rejected("non-base64 data URI", &text, "buffer 0: its data: URI");
}

#[test]
fn a_byte_order_mark_before_the_json_is_ignored() {
    let d = dir("bom");
    let plain = write_gltf(&d, "plain.gltf", triangle_gltf(|_, _| {}));
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(std::fs::read(&plain).unwrap());
    let bom = d.join("bom.gltf");
    std::fs::write(&bom, bytes).unwrap();
    let o = render(&bom, &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.join("out.exr").exists());
}
