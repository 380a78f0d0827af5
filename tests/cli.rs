//! The command line as a user meets it: the default render, outputs written whole,
//! bad flags and files rejected with a message naming them and a non-zero exit.

mod common;

use common::Scratch;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pathregen"));
    c.env("PATHREGEN_VALIDATION", "1");
    c
}

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("cli-{name}"))
}

#[test]
fn render_writes_exr_and_png_and_a_summary() {
    let d = tmp("render");
    let out = d.join("box.exr");
    let o = bin()
        .args([
            "render", "--width", "16", "--height", "16", "--spp", "2", "--tr", "10", "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        !stderr.contains("[ERROR") && !stderr.contains("[WARNING"),
        "validation: {stderr}"
    );
    let img = pathregen::output::Image::read_exr(&out).unwrap();
    assert_eq!((img.width, img.height), (16, 16));
    assert!(img.all_finite() && img.mean()[0] > 0.05);
    assert!(d.join("box.png").is_file());
    for key in [
        "camera",
        "extension",
        "shadow",
        "Mrays/s",
        "paths completed",
        "mean path length",
        "regeneration",
        "closing",
    ] {
        assert!(stdout.contains(key), "summary lacks {key}: {stdout}");
    }
    // No temporary files are left behind.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn aov_normal_writes_an_image() {
    let d = tmp("aov");
    let out = d.join("n.exr");
    let o = bin()
        .args([
            "render", "--aov", "normal", "--width", "32", "--height", "32", "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = pathregen::output::Image::read_exr(&d.join("n.aov-normal.exr")).unwrap();
    // The floor (bottom centre) faces +y, the back wall (centre) +z.
    let floor = img.get(16, 30);
    let back = img.get(16, 12);
    assert!(
        floor[1] > 0.99 && back[2] > 0.99,
        "floor {floor:?} back {back:?}"
    );
}

fn fails_with(args: &[&str], needle: &str) {
    let o = bin().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(
        stderr.contains(needle),
        "{args:?}: stderr lacks '{needle}': {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
}

#[test]
fn bad_flags_are_rejected_with_a_clear_message() {
    fails_with(&["render", "--spp", "0"], "--spp 0");
    fails_with(&["render", "--width", "-5"], "--width");
    fails_with(&["render", "--c", "0"], "--c 0");
    fails_with(&["render", "--c", "1.5"], "--c 1.5");
    fails_with(&["render", "--camera-pos", "1,2"], "--camera-pos");
    fails_with(&["render", "/nonexistent/x.gltf"], "/nonexistent/x.gltf");
    fails_with(
        &["render", "--output", "/nonexistent-dir/x.exr"],
        "/nonexistent-dir/x.exr",
    );
    fails_with(
        &["render", "--device", "no-such-device-xyz"],
        "no-such-device-xyz",
    );
}
