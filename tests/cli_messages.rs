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
