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
