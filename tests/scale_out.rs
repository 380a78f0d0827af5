//! Sample ranges that merge exactly: parts rendered with `render --sample-range` and
//! merged equal the single render of the whole range (same seed) to float rounding, and
//! parts that do not belong together are refused, naming the file.

mod common;

use common::cli::{run as pathregen, tmp};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SIZE: [&str; 4] = ["--width", "24", "--height", "16"];

/// Renders a part of the built-in box; `extra` adds flags.
fn part(dir: &Path, name: &str, range: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec!["render", "--tr", "20", "--sample-range", range];
    args.extend(SIZE);
    args.extend(extra);
    args.extend(["-o", out.to_str().unwrap()]);
    let o = pathregen(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn merge(parts: &[&Path], out: &Path) -> Output {
    let mut args = vec!["merge".to_string()];
    args.extend(parts.iter().map(|p| p.display().to_string()));
    args.extend(["-o".into(), out.display().to_string()]);
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    pathregen(&args)
}

fn read(p: &Path) -> pathregen::output::Image {
    pathregen::output::Image::read_exr(p).unwrap()
}

#[test]
fn merged_parts_equal_the_single_render() {
    let d = tmp("exact");
    for mode in ["pr", "no"] {
        let a = part(&d, &format!("{mode}-a.exr"), "0..3", &["--mode", mode]);
        let b = part(&d, &format!("{mode}-b.exr"), "3..5", &["--mode", mode]);
        let c = part(&d, &format!("{mode}-c.exr"), "5..11", &["--mode", mode]);
        let merged = d.join(format!("{mode}-merged.exr"));
        let o = merge(&[&c, &a, &b], &merged);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let whole = d.join(format!("{mode}-whole.exr"));
        let mut args = vec![
            "render", "--tr", "20", "--spp", "11", "--mode", mode, "--no-png",
        ];
        args.extend(SIZE);
        args.extend(["-o", whole.to_str().unwrap()]);
        assert!(pathregen(&args).status.success());
        let (m, w) = (read(&merged), read(&whole));
        let mut worst = 0f32;
        for (x, y) in m.pixels.iter().zip(&w.pixels) {
            for c in 0..3 {
                worst = worst.max((x[c] - y[c]).abs() / y[c].abs().max(1e-3));
            }
        }
        assert!(
            worst < 1e-5,
            "{mode}: merged differs from the single render by {worst}"
        );
        assert!(w.mean()[0] > 0.01);
    }
}

fn refused(parts: &[&Path], d: &Path, needle: &str, culprit: &Path) {
    let out = d.join("refused.exr");
    let o = merge(parts, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(needle), "{stderr}");
    assert!(stderr.contains(&culprit.display().to_string()), "{stderr}");
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
}

#[test]
fn overlapping_ranges_are_refused() {
    let d = tmp("overlap");
    let a = part(&d, "a.exr", "0..4", &[]);
    let b = part(&d, "b.exr", "3..6", &[]);
    refused(&[&a, &b], &d, "overlap", &b);
}

#[test]
fn missing_ranges_are_refused() {
    let d = tmp("gap");
    let a = part(&d, "a.exr", "0..2", &[]);
    let b = part(&d, "b.exr", "3..6", &[]);
    refused(&[&a, &b], &d, "missing", &b);
}

#[test]
fn mixed_settings_are_refused() {
    let d = tmp("settings");
    let a = part(&d, "a.exr", "0..2", &[]);
    for (name, flags, needle) in [
        ("seed.exr", &["--seed", "9"][..], "pathregen:seed"),
        ("c.exr", &["--c", "0.01"][..], "pathregen:c"),
        ("mode.exr", &["--mode", "no"][..], "pathregen:mode"),
    ] {
        let b = part(&d, name, "2..4", flags);
        refused(&[&a, &b], &d, needle, &b);
    }
}

#[test]
fn mixed_scenes_are_refused() {
    let d = tmp("scenes");
    let a = part(&d, "a.exr", "0..2", &[]);
    let b = part(&d, "b.exr", "2..4", &["--camera-pos=0,0.5,3.9"]);
    refused(&[&a, &b], &d, "pathregen:scene", &b);
}

#[test]
fn mixed_resolutions_are_refused() {
    let d = tmp("resolution");
    let a = part(&d, "a.exr", "0..2", &[]);
    let out = d.join("b.exr");
    let o = pathregen(&[
        "render",
        "--tr",
        "20",
        "--sample-range",
        "2..4",
        "--width",
        "8",
        "--height",
        "8",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    refused(&[&a, &out], &d, "pathregen:resolution", &out);
}

#[test]
fn truncated_and_hostile_parts_are_errors_naming_the_file() {
    let d = tmp("hostile");
    let a = part(&d, "a.exr", "0..2", &[]);
    let bytes = std::fs::read(&a).unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated.exr", bytes[..bytes.len() / 2].to_vec()),
        ("header-only.exr", bytes[..300.min(bytes.len())].to_vec()),
        ("garbage.exr", b"v/1\x01 this is not an image".to_vec()),
        ("empty.exr", Vec::new()),
        ("flipped.exr", {
            let mut b = bytes.clone();
            for x in b.iter_mut().skip(40).step_by(7) {
                *x ^= 0x5a;
            }
            b
        }),
    ];
    for (name, data) in cases {
        let p = d.join(name);
        std::fs::write(&p, data).unwrap();
        let out = d.join("m.exr");
        let o = merge(&[&a, &p], &out);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains(name) && !stderr.contains("panicked"),
            "{stderr}"
        );
        assert!(!out.exists());
    }
    // An ordinary render is not a part.
    let plain = d.join("plain.exr");
    let mut args = vec!["render", "--spp", "1", "--no-png"];
    args.extend(SIZE);
    args.extend(["-o", plain.to_str().unwrap()]);
    assert!(pathregen(&args).status.success());
    refused(&[&a, &plain], &d, "not a pathregen part", &plain);
}

fn assert_same_image(a: &Path, b: &Path, what: &str) {
    let (x, y) = (read(a), read(b));
    assert_eq!((x.width, x.height), (y.width, y.height));
    let mut worst = 0f32;
    for (p, q) in x.pixels.iter().zip(&y.pixels) {
        for c in 0..3 {
            worst = worst.max((p[c] - q[c]).abs() / q[c].abs().max(1e-3));
        }
    }
    assert!(
        worst < 1e-5,
        "{what}: differs from the single-device render by {worst}"
    );
}

/// Two contexts on the same lavapipe device share one frame dynamically and give the
/// single-device render of the same seed; `--devices all` opens every device.
#[test]
fn several_devices_render_the_same_frame() {
    let d = tmp("devices");
    let single = d.join("single.exr");
    let mut args = vec!["render", "--tr", "20", "--spp", "12", "--no-png"];
    args.extend(SIZE);
    args.extend(["-o", single.to_str().unwrap()]);
    assert!(pathregen(&args).status.success());
    for devices in ["0,0", "all"] {
        let out = d.join(format!("multi-{}.exr", devices.replace(',', "-")));
        let mut args = vec![
            "render",
            "--tr",
            "20",
            "--spp",
            "12",
            "--no-png",
            "--devices",
            devices,
        ];
        args.extend(SIZE);
        args.extend(["-o", out.to_str().unwrap()]);
        let o = pathregen(&args);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains("device 0 ("), "{stdout}");
        assert_same_image(&out, &single, devices);
    }
}

/// A device lost mid-frame is reported, its range is redone on the others, and the
/// frame is whole; if every device is lost, the render fails and writes nothing.
#[test]
fn a_lost_device_is_reported_and_its_work_redone() {
    let d = tmp("lost");
    let single = d.join("single.exr");
    let mut args = vec!["render", "--tr", "20", "--spp", "12", "--no-png"];
    args.extend(SIZE);
    args.extend(["-o", single.to_str().unwrap()]);
    assert!(pathregen(&args).status.success());
    let out = d.join("multi.exr");
    let mut args = vec![
        "render",
        "--tr",
        "20",
        "--spp",
        "12",
        "--no-png",
        "--devices",
        "0,0",
        "--debug-fail-range",
        "5",
    ];
    args.extend(SIZE);
    args.extend(["-o", out.to_str().unwrap()]);
    let o = pathregen(&args);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("lost") && stdout.contains("redone"),
        "{stdout}"
    );
    assert_same_image(&out, &single, "after a lost device");
    let gone = d.join("gone.exr");
    let mut args = vec![
        "render",
        "--spp",
        "4",
        "--no-png",
        "--devices",
        "0",
        "--debug-fail-range",
        "0",
    ];
    args.extend(SIZE);
    args.extend(["-o", gone.to_str().unwrap()]);
    let o = pathregen(&args);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("every device stopped"));
    assert!(!gone.exists());
}

/// The Slurm array of deploy/slurm, run by the local runner with the environment Slurm
/// gives each task (a single-node Slurm is not started in CI): its merged frame is the
/// single render of the same samples.
#[test]
fn the_slurm_array_renders_a_frame_through_the_local_runner() {
    let d = tmp("slurm");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for script in [
        "deploy/slurm/render-array.sbatch",
        "deploy/slurm/merge.sbatch",
        "deploy/slurm/submit.sh",
    ] {
        let ok = Command::new("bash")
            .arg("-n")
            .arg(root.join(script))
            .status()
            .unwrap();
        assert!(ok.success(), "{script} has a syntax error");
    }
    let parts = d.join("parts");
    let o = Command::new("bash")
        .arg(root.join("deploy/run-array-locally.sh"))
        .env("PATHREGEN", env!("CARGO_BIN_EXE_pathregen"))
        .env("TASKS", "3")
        .env("PARALLEL", "2")
        .env("SPP", "10")
        .env("WIDTH", "24")
        .env("HEIGHT", "16")
        .env("RENDER_FLAGS", "--tr 20")
        .env("OUT_DIR", &parts)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for i in 0..3 {
        assert!(parts.join(format!("part-0000{i}.exr")).is_file());
    }
    let single = d.join("single.exr");
    let mut args = vec!["render", "--tr", "20", "--spp", "10", "--no-png"];
    args.extend(SIZE);
    args.extend(["-o", single.to_str().unwrap()]);
    assert!(pathregen(&args).status.success());
    assert_same_image(&parts.join("frame.exr"), &single, "the Slurm array");
    assert!(parts.join("frame.png").is_file());
}
