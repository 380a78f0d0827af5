//! Measuring commands cannot silently measure nothing: unknown or missing scenes are
//! errors, the shared folder does not depend on the current folder, and every file
//! written is reported once.

mod common;

use common::cli::*;

#[test]
fn unknown_scene_names_are_errors_listing_the_names() {
    let d = tmp("measure-unknown");
    for cmd in ["bench", "table1"] {
        let o = run_in(&d, &[cmd, "--scenes", "cornell-box,bogus"]);
        let e = assert_fails(&o, cmd, "unknown scene 'bogus'");
        assert!(
            e.contains("sibenik") && e.contains("cornell-box-mcguire"),
            "{e}"
        );
        assert!(!e.contains("device:"), "{cmd} opened a device first: {e}");
    }
    let o = run_in(&d, &["profile", "bogus"]);
    assert_fails(&o, "profile bogus", "nor a scene name");
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

#[test]
fn a_named_scene_that_is_missing_is_an_error() {
    let d = tmp("measure-missing");
    let o = run_in(
        &d,
        &[
            "table1",
            "--scenes",
            "sibenik",
            "--shared",
            "/nonexistent-a",
        ],
    );
    assert_fails(&o, "--shared", "/nonexistent-a/scenes/sibenik");
    let o = bin()
        .current_dir(&d)
        .env("PATHREGEN_SHARED", "/nonexistent-b")
        .args(["bench", "--scenes", "sponza-dabrovic"])
        .output()
        .unwrap();
    let e = assert_fails(
        &o,
        "PATHREGEN_SHARED",
        "/nonexistent-b/scenes/sponza-dabrovic",
    );
    assert!(e.contains("missing"), "{e}");
    // The whole suite with no shared folder is an error too, not an empty table.
    let o = bin()
        .current_dir(&d)
        .env("PATHREGEN_SHARED", "/nonexistent-c")
        .args(["bench"])
        .output()
        .unwrap();
    assert_fails(&o, "bench without scenes", "missing");
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

#[test]
fn the_default_shared_folder_is_beside_the_project_not_the_current_folder() {
    if common::shared("scenes/sibenik/sibenik-lit.gltf").is_none() {
        return;
    }
    // Run from a temporary folder, where ../shared does not exist.
    let d = tmp("measure-default");
    let o = bin()
        .current_dir(&d)
        .env_remove("PATHREGEN_SHARED")
        .args([
            "profile",
            "sibenik",
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--tr",
            "4",
            "--no-overhead",
            "--json",
            "p.json",
        ])
        .output()
        .unwrap();
    let e = assert_ok(&o, "profile sibenik");
    assert!(stdout(&o).contains("sibenik-lit.gltf pr"), "{}", stdout(&o));
    let mut w = wrote(&e);
    w.sort();
    assert_eq!(
        w,
        [
            "p-fig1.png",
            "p-fig1.svg",
            "p-fig2.png",
            "p-fig2.svg",
            "p.json"
        ],
        "{e}"
    );
    assert_eq!(files(&d), w);
}

/// The scaling run measures each generated scene with every repeat kept: as many
/// dispatch times as repeats, the fastest no slower than the median, and the ray count
/// asked for, after the warm-up asked for; kernel statistics are listed or said to be
/// unavailable, never silent.
#[test]
fn bench_scaling_reports_every_repeat_and_the_kernel_statistics() {
    let d = tmp("measure-scaling");
    let o = run_in(
        &d,
        &[
            "bench",
            // Generated scenes: no shared folder is needed.
            "--shared",
            "/nonexistent-scaling",
            "--scaling",
            "1e3,2000",
            "--rays",
            "20000",
            "--repeats",
            "3",
            "--width",
            "16",
            "--height",
            "16",
            "--spp",
            "1",
            "--kernel-stats",
            "--warm-up",
            "0.02",
            "--json",
            "s.json",
        ],
    );
    assert_ok(&o, "bench --scaling");
    let out = stdout(&o);
    // Every tracing kernel, or one line saying the device reports none (lavapipe).
    let kernels = [
        "regenerate_paths",
        "close_paths",
        "regenerate_eye_paths",
        "close_eye_paths",
        "regenerate_light_paths",
        "close_light_paths",
        "trace_rays (any hit, refill)",
    ];
    assert!(
        kernels.iter().all(|k| out.contains(k))
            || out.contains(
                "does not report kernel statistics (no VK_KHR_pipeline_executable_properties)"
            ),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    assert_eq!(v["warm_up_s"], 0.02);
    let rows = v["scaling"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert!(r["triangles"].as_u64().unwrap() >= 1000, "{r}");
        let random = &r["random"];
        assert_eq!(random["rays"], 20000);
        assert_eq!(random["ms"].as_array().unwrap().len(), 3);
        assert!(random["min_ms"].as_f64().unwrap() <= random["median_ms"].as_f64().unwrap());
        let warm: Vec<f64> = random["warm_up_ms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_f64().unwrap())
            .collect();
        assert!(
            warm.iter().sum::<f64>() >= 20.0 || random["settled"] == false,
            "{r}"
        );
        assert!(r["pr_mrays_per_s"].as_f64().unwrap() > 0.0, "{r}");
    }
    let o = run_in(&d, &["bench", "--scaling", "lots"]);
    assert_fails(&o, "--scaling lots", "not a triangle count");
    let o = run_in(&d, &["bench", "--scaling", "1000", "--warm-up=-1"]);
    assert_fails(&o, "--warm-up -1", "not a number of seconds from 0 to 60");
}

/// `bench --peer driver-rt` where the device lacks the driver's ray tracing (lavapipe):
/// it says so, in the output and the JSON, and measures the rest as without the peer.
#[test]
fn bench_with_the_driver_rt_peer_says_when_the_device_lacks_it_and_goes_on() {
    let Some(scenes) = common::shared("scenes") else {
        return;
    };
    let shared = scenes.parent().unwrap().to_str().unwrap().to_string();
    let d = tmp("measure-driver-rt");
    let o = run_in(
        &d,
        &[
            "bench",
            "--shared",
            &shared,
            "--scenes",
            "cornell-box",
            "--peer",
            "driver-rt",
            "--rays",
            "4096",
            "--repeats",
            "2",
            "--width",
            "16",
            "--height",
            "16",
            "--spp",
            "1",
            "--time",
            "0.1",
            "--json",
            "b.json",
        ],
    );
    assert_ok(&o, "bench --peer driver-rt");
    let out = stdout(&o);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("b.json")).unwrap()).unwrap();
    let scene = &v["scenes"][0];
    assert_eq!(scene["primary"]["rays"], 4096, "{scene}");
    if v["peer"]["offered"] == false {
        assert!(out.contains("driver-rt peer: not offered by"), "{out}");
        assert!(scene["driver_rt"].is_null(), "{scene}");
    } else {
        // A device with the driver's ray tracing: the peer's row and checks.
        assert!(out.contains("primary ours/driver"), "{out}");
        assert!(out.contains("driver-rt check, primary rays"), "{out}");
        let sets = &scene["driver_rt"]["sets"];
        assert_eq!(sets["random"]["driver"]["ms"].as_array().unwrap().len(), 2);
    }
    let o = run_in(&d, &["bench", "--peer", "rtx"]);
    assert_fails(&o, "--peer rtx", "driver-rt");
}
