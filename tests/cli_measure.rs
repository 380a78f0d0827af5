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
