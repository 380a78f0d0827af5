//! Messages: an error states each cause once, and every flag has help text.

mod common;

use common::cli::*;

#[test]
fn a_missing_scene_states_its_cause_once() {
    let d = tmp("missing-once");
    let o = run_in(&d, &["render", "/nonexistent/x.gltf", "--spp", "1"]);
    let e = assert_fails(&o, "missing scene", "/nonexistent/x.gltf: cannot read");
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        e.matches("No such file or directory").count(),
        1,
        "the cause is repeated: {e}"
    );
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

/// Every `--flag` line of `pathregen ARGS --help` is followed by help text.
fn assert_every_flag_has_help(args: &[&str]) {
    let d = tmp("help");
    let mut full: Vec<&str> = args.to_vec();
    full.push("--help");
    let o = run_in(&d, &full);
    let text = stdout(&o);
    assert!(o.status.success(), "{args:?} --help: {}", stderr(&o));
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let is_flag =
            t.starts_with("--") || (t.len() > 4 && t.starts_with('-') && t.as_bytes()[2] == b',');
        if !is_flag {
            continue;
        }
        // Short help: "--flag <V>  text"; long help: the text on the next line.
        let inline = t.split_once("  ").map(|(_, h)| h.trim()).unwrap_or("");
        let next = lines.get(i + 1).map(|n| n.trim()).unwrap_or("");
        assert!(
            !inline.is_empty()
                || (!next.is_empty() && !next.starts_with('-') && !next.starts_with('[')),
            "{args:?}: flag without help: '{t}'\n{text}"
        );
    }
}

#[test]
fn every_flag_has_help_text() {
    for args in [&["render"][..], &["profile"], &["bench"], &["table1"]] {
        assert_every_flag_has_help(args);
    }
}

/// `render` of the Cornell box at 8x8, 1 spp, in `dir`, with `extra` flags.
fn render_with(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["render", "--width", "8", "--height", "8", "--spp", "1"];
    args.extend_from_slice(extra);
    run_in(dir, &args)
}

#[test]
fn a_missing_environment_map_is_named_once() {
    let d = tmp("env-missing");
    let o = render_with(&d, &["--env", "missing.exr"]);
    let e = assert_fails(&o, "--env missing.exr", "missing.exr: cannot read");
    assert!(e.contains("--env"), "{e}");
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

#[test]
fn a_corrupt_environment_map_is_an_error_naming_it() {
    let d = tmp("env-corrupt");
    for name in ["sky.exr", "sky.hdr"] {
        std::fs::write(d.join(name), b"\x76\x2f\x31\x01 truncated").unwrap();
        let o = render_with(&d, &["--env", name]);
        assert_fails(&o, name, name);
        assert_eq!(o.status.code(), Some(1));
    }
    std::fs::write(d.join("sky.jpg"), b"\xff\xd8").unwrap();
    let o = render_with(&d, &["--env", "sky.jpg"]);
    assert_fails(&o, "sky.jpg", "sky.jpg: unknown extension");
    assert_eq!(files(&d), ["sky.exr", "sky.hdr", "sky.jpg"]);
}

#[test]
fn bad_background_flags_name_the_flag() {
    let d = tmp("background");
    let o = render_with(&d, &["--background", "1,2"]);
    let e = assert_fails(&o, "--background 1,2", "--background");
    assert!(e.contains("three comma-separated numbers"), "{e}");
    let o = render_with(&d, &["--background", "-1,0,0"]);
    assert_fails(
        &o,
        "--background -1,0,0",
        "--background -1,0,0: radiance must be >= 0",
    );
    let o = render_with(&d, &["--background", "1,1,1", "--env", "sky.exr"]);
    let e = assert_fails(&o, "--background with --env", "--background");
    assert!(e.contains("cannot be used with"), "{e}");
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

/// Values past what any run can mean are refused naming their flag, never a panic:
/// times past a year (about 1.9e19 s is no `Duration` at all), a window wider than a
/// GPU's images, a pass of billions of samples, exposures that are not numbers,
/// negative numbers for unsigned flags, lenses past the traceable coordinates.
#[test]
fn out_of_range_values_name_their_flag() {
    let d = tmp("out-of-range");
    let cases: &[(&[&str], &str)] = &[
        (&["render", "--time", "1e300"], "--time"),
        (&["render", "--time", "1e19"], "--time"),
        (&["render", "--gpu-timeout", "1e300"], "--gpu-timeout"),
        (&["bench", "--time", "-1"], "--time"),
        (&["bench", "--rays", "0"], "--rays"),
        (&["profile", "--spp", "0"], "--spp"),
        (
            &["filter-study", "--reference", "r.exr", "--timing-runs", "0"],
            "--timing-runs",
        ),
        (
            &["study", "--reference", "r.exr", "--max-time", "1e300"],
            "--max-time",
        ),
        (&["view", "--width", "70000"], "--width"),
        (
            &["view", "--spp-per-frame", "4294967295"],
            "--spp-per-frame",
        ),
        (&["render", "--exposure", "NaN"], "--exposure"),
        (&["render", "--seed", "-1"], "--seed"),
        (
            &["render", "--aperture", "1e30", "--fov", "40"],
            "--aperture",
        ),
        (&["render", "--camera-pos", "1e30,0,0"], "--camera-pos"),
        (
            &["render", "--device", "no-such-gpu"],
            "--device no-such-gpu",
        ),
    ];
    for (args, flag) in cases {
        let o = run_in(&d, args);
        let e = assert_fails(&o, &args.join(" "), flag);
        assert_ne!(o.status.code(), Some(101), "{args:?} panicked: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

/// However short a --time, the image gets its first pass (a time is not an interrupt).
#[test]
fn a_short_time_renders_one_pass() {
    let d = tmp("short-time");
    let o = run_in(
        &d,
        &[
            "render", "--width", "8", "--height", "8", "--time", "1e-9", "-o", "t.exr",
        ],
    );
    assert_ok(&o, "--time 1e-9");
    assert_eq!(files(&d), ["t.exr", "t.png"]);
}

/// A focus plane farther than anything traceable is focus at infinity, not a black
/// image (its squared distance overflowed single precision).
#[test]
fn a_focus_past_the_scene_is_focus_at_infinity() {
    let d = tmp("far-focus");
    let o = render_with(
        &d,
        &[
            "--aperture",
            "0.05",
            "--focus-distance",
            "1e20",
            "-o",
            "f.exr",
        ],
    );
    let e = assert_ok(&o, "--focus-distance 1e20");
    assert!(e.contains("notice: --focus-distance"), "{e}");
    let img = pathregen::output::Image::read(&d.join("f.exr")).unwrap();
    assert!(img.mean().iter().all(|&m| m > 0.01), "{:?}", img.mean());
}

/// An output that is one of the command's inputs is refused before anything is
/// written, so the input survives; merge's frame is an EXR by its name, as render's is.
#[test]
fn outputs_never_overwrite_inputs() {
    let d = tmp("overwrite");
    for (range, name) in [("0..1", "p0.exr"), ("1..2", "p1.exr")] {
        let o = run_in(
            &d,
            &[
                "render",
                "--width",
                "8",
                "--height",
                "8",
                "--sample-range",
                range,
                "-o",
                name,
                "--no-png",
            ],
        );
        assert_ok(&o, name);
    }
    let p0 = std::fs::read(d.join("p0.exr")).unwrap();
    let o = run_in(&d, &["merge", "p0.exr", "p1.exr", "-o", "p0.exr"]);
    assert_fails(&o, "merge -o p0.exr", "-o p0.exr: is the input p0.exr");
    let o = run_in(&d, &["merge", "p0.exr", "p1.exr", "-o", "m.png"]);
    assert_fails(&o, "merge -o m.png", "must end in .exr");
    let o = run_in(
        &d,
        &[
            "merge", "p0.exr", "p1.exr", "-o", "m.exr", "--png", "p1.exr",
        ],
    );
    assert_fails(&o, "merge --png p1.exr", "must end in .png");
    assert_eq!(std::fs::read(d.join("p0.exr")).unwrap(), p0);
    assert_eq!(files(&d), ["p0.exr", "p1.exr"]);
    let o = run_in(&d, &["compare", "p0.exr", "p1.exr", "--diff", "./p0.exr"]);
    assert_fails(&o, "compare --diff", "--diff");
    let o = run_in(&d, &["merge", "p0.exr", "p1.exr", "-o", "m.exr", "--png"]);
    assert_ok(&o, "merge -o m.exr --png");
    let o = run_in(&d, &["compare", "m.png", "m.exr", "--diff", "m.png"]);
    assert_fails(
        &o,
        "compare --diff m.png",
        "--diff m.png: is the input m.png",
    );
    assert_eq!(files(&d), ["m.exr", "m.png", "p0.exr", "p1.exr"]);
}
