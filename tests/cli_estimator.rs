//! The estimator as a user meets it on the command line: `--spp` means samples per
//! pixel in every mode, time budgets and interruption, EXR metadata, and `study`.

mod common;

use common::cli::{run, tmp, wait_for_file};
use std::process::Command;

/// `study` on a small case: every setting gets a curve of growing times, the JSON
/// holds the metrics, and the three charts are written as PNG and SVG.
#[test]
fn study_writes_its_curves_and_charts() {
    let Some(reference) = common::shared("reference/cornell-box/cornell-box-16k.exr") else {
        return;
    };
    let dir = tmp("study");
    let json = dir.join("s.json");
    let o = run(&[
        "study",
        "--reference",
        reference.to_str().unwrap(),
        "--reference-rmse",
        "0.0014",
        "--setting",
        "no",
        "--setting",
        "pr:tr=10",
        "--setting",
        "pr-reuse:c=0.1:tr=10",
        "--min-time",
        "0.05",
        "--max-time",
        "0.2",
        "--width",
        "32",
        "--height",
        "32",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let settings = v["settings"].as_array().unwrap();
    assert_eq!(settings.len(), 3);
    assert_eq!(v["baseline"], "no c=0.001");
    for s in settings {
        let curve = s["curve"].as_array().unwrap();
        assert!(!curve.is_empty(), "{}", s["name"]);
        let times: Vec<f64> = curve
            .iter()
            .map(|p| p["seconds"].as_f64().unwrap())
            .collect();
        assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
        for key in ["rmse", "rel_mse", "bias", "rmse_without_lights", "rmse_raw"] {
            assert!(curve[0]["metrics"].get(key).is_some(), "missing {key}");
        }
        let rmse = curve[0]["metrics"]["rmse"].as_f64().unwrap();
        assert!(rmse > 0.0 && rmse < 1.0, "{rmse}");
    }
    // NO reaches its own final error at its final time.
    assert!((settings[0]["time_ratio_to_baseline"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    for tag in ["error", "bias-c", "speedup"] {
        for ext in ["png", "svg"] {
            let f = dir.join(format!("s-{tag}.{ext}"));
            assert!(f.is_file(), "{} missing", f.display());
        }
    }
    let bad = run(&[
        "study",
        "--reference",
        reference.to_str().unwrap(),
        "--setting",
        "xx",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown mode 'xx'"));
}

fn metadata(path: &std::path::Path) -> std::collections::HashMap<String, String> {
    pathregen::output::Image::read_exr_metadata(path)
        .unwrap()
        .into_iter()
        .collect()
}

/// `--spp N` is N samples per pixel in every mode: exactly N for NO and PR (the pool),
/// within 5% of N completed paths per pixel under primary-hit reuse; the summary and
/// the EXR metadata say so.
#[test]
fn spp_means_samples_per_pixel_in_every_mode() {
    let dir = tmp("spp");
    for (mode, extra) in [("no", None), ("pr", None), ("pr", Some("--reuse-primary"))] {
        let out = dir.join(format!("{mode}{}.exr", extra.is_some() as u8));
        let mut args = vec![
            "render", "--mode", mode, "--width", "32", "--height", "32", "--spp", "40", "--no-png",
            "-o",
        ];
        args.push(out.to_str().unwrap());
        if let Some(e) = extra {
            args.push(e);
        }
        let o = run(&args);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let paths: f64 = stdout
            .lines()
            .find_map(|l| l.strip_prefix("paths completed:"))
            .and_then(|v| v.trim().parse().ok())
            .expect("paths completed in the summary");
        let per_pixel = paths / (32.0 * 32.0);
        let meta = metadata(&out);
        let spp: f64 = meta["pathregen:spp"].parse().unwrap();
        if extra.is_none() {
            assert_eq!(per_pixel, 40.0, "{mode}: {stdout}");
            assert_eq!(spp, 40.0);
        } else {
            assert!(
                (per_pixel / 40.0 - 1.0).abs() < 0.05,
                "reuse: {per_pixel} paths per pixel"
            );
            assert!((spp / 40.0 - 1.0).abs() < 0.05, "reuse: metadata spp {spp}");
        }
        assert!(stdout.contains("samples per pixel:"), "{stdout}");
        for key in [
            "pathregen:passes",
            "pathregen:tr",
            "pathregen:mode",
            "pathregen:c",
        ] {
            assert!(meta.contains_key(key), "{mode}: no {key} in {meta:?}");
        }
    }
}

/// `--passes` stops after that many passes; `--time` alone renders until the time is up
/// rather than stopping at a default spp; `--spp` with `--passes` is refused.
#[test]
fn passes_and_time_budgets() {
    let dir = tmp("budgets");
    let out = dir.join("p.exr");
    let o = run(&[
        "render",
        "--width",
        "16",
        "--height",
        "16",
        "--passes",
        "3",
        "--tr",
        "10",
        "--no-png",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(metadata(&out)["pathregen:passes"], "3");
    let o = run(&[
        "render",
        "--width",
        "8",
        "--height",
        "8",
        "--time",
        "1.5",
        "--tr",
        "10",
        "--no-png",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let spp: u32 = metadata(&out)["pathregen:spp"].parse().unwrap();
    assert!(spp > 64, "--time alone stopped at {spp} spp");
    let o = run(&["render", "--spp", "4", "--passes", "2"]);
    assert_eq!(o.status.code(), Some(2), "clap refuses conflicting flags");
}

fn interrupt(pid: u32) {
    let status = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// Ctrl-C at default settings (256x256, PR, Tr 100) stops at the next dispatch, says it
/// is writing, writes the finished samples and exits 130; the latency is printed (it is
/// measured, not asserted: lavapipe's dispatches are bounded to well under 0.5 s).
#[test]
fn ctrl_c_stops_at_a_dispatch_boundary_and_writes() {
    let dir = tmp("ctrlc");
    let out = dir.join("long.exr");
    // Snapshots after 1, 2, 4, ... spp tell when a first pass is done.
    let child = Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .args([
            "render",
            "--spp",
            "1000000",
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
    wait_for_file(&dir.join("long-1spp.exr"), "first pass");
    let t = std::time::Instant::now();
    interrupt(child.id());
    let result = child.wait_with_output().unwrap();
    let latency = t.elapsed();
    let stderr = String::from_utf8_lossy(&result.stderr);
    println!("Ctrl-C to exit: {:.3} s", latency.as_secs_f64());
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("writing the image of the"), "{stderr}");
    let img = pathregen::output::Image::read_exr(&out).expect("the image so far, whole");
    assert!(img.all_finite() && img.mean()[0] > 0.0);
    assert!(latency.as_secs_f64() < 15.0, "Ctrl-C waited {latency:?}");
}

/// A second Ctrl-C exits at once with 130, and the file an earlier render wrote to the
/// same path stays whole (every write is atomic).
#[test]
fn a_second_ctrl_c_exits_at_once_leaving_earlier_output_whole() {
    let dir = tmp("ctrlc2");
    let out = dir.join("keep.exr");
    let o = run(&[
        "render",
        "--width",
        "8",
        "--height",
        "8",
        "--spp",
        "1",
        "--no-png",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let before = std::fs::read(&out).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .args([
            "render",
            "--width",
            "512",
            "--height",
            "512",
            "--spp",
            "1000000",
            "--no-png",
            "--snapshot-every",
            "1",
            "-o",
        ])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Its first snapshot: the render (and so its Ctrl-C handler) is under way.
    wait_for_file(&dir.join("keep-1spp.exr"), "first pass");
    interrupt(child.id());
    std::thread::sleep(std::time::Duration::from_millis(20));
    interrupt(child.id());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    let after = std::fs::read(&out).unwrap();
    if after != before {
        // The first Ctrl-C may have finished writing a whole new image first.
        pathregen::output::Image::read_exr(&out).expect("a whole EXR");
    }
}
