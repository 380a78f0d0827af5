//! Outputs by rule: the extension decides the format, `--png`/`--no-png`, AOV and
//! snapshot names, one "wrote PATH" line per file, nothing written on a rejected flag.

mod common;

use common::cli::*;
use std::path::Path;

const SMALL: &[&str] = &["--width", "8", "--height", "8", "--tr", "4"];

fn render(d: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["render"];
    args.extend_from_slice(SMALL);
    if !extra.contains(&"--spp") {
        args.extend_from_slice(&["--spp", "1"]);
    }
    args.extend_from_slice(extra);
    run_in(d, &args)
}

fn is_png(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.starts_with(b"\x89PNG\r\n\x1a\n")) && image::open(p).is_ok()
}

fn is_exr(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.starts_with(&[0x76, 0x2f, 0x31, 0x01]))
        && pathregen::output::Image::read_exr(p).is_ok()
}

#[test]
fn an_exr_output_gets_a_png_preview_and_one_wrote_line_each() {
    let d = tmp("out-exr");
    let e = assert_ok(&render(&d, &["-o", "x.exr"]), "-o x.exr");
    assert_eq!(wrote(&e), ["x.exr", "x.png"], "{e}");
    assert_eq!(files(&d), ["x.exr", "x.png"]);
    assert!(is_exr(&d.join("x.exr")) && is_png(&d.join("x.png")));
}

#[test]
fn a_png_output_is_a_png_only() {
    let d = tmp("out-png");
    let e = assert_ok(&render(&d, &["-o", "x.png"]), "-o x.png");
    assert_eq!(wrote(&e), ["x.png"], "{e}");
    assert_eq!(files(&d), ["x.png"]);
    assert!(is_png(&d.join("x.png")), "x.png is not a PNG");
}

#[test]
fn png_and_no_png() {
    let d = tmp("out-flags");
    let e = assert_ok(&render(&d, &["-o", "a.exr", "--no-png"]), "--no-png");
    assert_eq!(wrote(&e), ["a.exr"]);
    let e = assert_ok(&render(&d, &["-o", "b.exr", "--png"]), "--png");
    assert_eq!(wrote(&e), ["b.exr", "b.png"]);
    let e = assert_ok(
        &render(&d, &["-o", "c.exr", "--png", "preview.png"]),
        "--png FILE",
    );
    assert_eq!(wrote(&e), ["c.exr", "preview.png"]);
    assert!(is_png(&d.join("preview.png")));
    assert_eq!(
        files(&d),
        ["a.exr", "b.exr", "b.png", "c.exr", "preview.png"]
    );
}

#[test]
fn contradictory_or_unknown_outputs_are_rejected_before_rendering() {
    let d = tmp("out-bad");
    let cases: &[(&[&str], &str)] = &[
        (&["-o", "x.tiff"], "unknown '.tiff' extension"),
        (&["-o", "noext"], "no extension"),
        (&["-o", "x.exr", "--png", "y.exr"], "must end in .png"),
        (&["-o", "x.exr", "--png", "y.jpg"], "must end in .png"),
        (&["-o", "x.png", "--no-png"], "nothing to write"),
        (&["-o", "x.png", "--png", "y.png"], "already a PNG"),
        (&["--no-png", "--png", "x.png"], "cannot be used with"),
    ];
    for (args, needle) in cases {
        let o = render(&d, args);
        assert_fails(&o, &format!("{args:?}"), needle);
        assert!(files(&d).is_empty(), "{args:?} wrote {:?}", files(&d));
    }
    // Conflicting flags are a usage error (clap's exit code 2).
    assert_eq!(render(&d, &["--no-png", "--png"]).status.code(), Some(2));
}

#[test]
fn aovs_and_snapshots_do_not_take_the_beauty_name() {
    let d = tmp("out-aov");
    let e = assert_ok(&render(&d, &["--aov", "normal", "-o", "box.exr"]), "aov");
    assert_eq!(wrote(&e), ["box.aov-normal.exr", "box.aov-normal.png"]);
    let e = assert_ok(&render(&d, &["--aov", "depth", "-o", "box.png"]), "aov png");
    assert_eq!(wrote(&e), ["box.aov-depth.png"]);
    assert_eq!(
        files(&d),
        [
            "box.aov-depth.png",
            "box.aov-normal.exr",
            "box.aov-normal.png"
        ]
    );
    let d = tmp("out-snap");
    let e = assert_ok(
        &render(
            &d,
            &[
                "--spp",
                "2",
                "--snapshot-every",
                "1",
                "-o",
                "s.exr",
                "--no-png",
            ],
        ),
        "snapshots",
    );
    assert_eq!(wrote(&e), ["s-1spp.exr", "s-2spp.exr", "s.exr"], "{e}");
    assert_eq!(files(&d), ["s-1spp.exr", "s-2spp.exr", "s.exr"]);
}

/// Fraction of a PNG's pixels that are white in every channel.
fn white_fraction(p: &Path) -> f64 {
    let img = image::open(p).unwrap().to_rgb8();
    let white = img.pixels().filter(|q| q.0 == [255, 255, 255]).count();
    white as f64 / (img.width() * img.height()) as f64
}

/// A scene lit far above 1 (a background of 1000) is white in the PNG at the default
/// exposure, with a notice naming `--exposure auto`; `auto` shows it, and says its
/// stops; an explicit exposure gets no notice.
#[test]
fn exposure_auto_shows_a_scene_lit_in_physical_units() {
    let d = tmp("out-exposure");
    let bright = ["--background", "1000,1000,1000", "--spp", "4"];
    let e = assert_ok(
        &render(&d, &[&bright[..], &["-o", "a.exr"]].concat()),
        "bright",
    );
    assert!(e.contains("--exposure auto ("), "no notice: {e}");
    assert!(white_fraction(&d.join("a.png")) > 0.5);

    let o = render(
        &d,
        &[&bright[..], &["-o", "b.exr", "--exposure", "auto"]].concat(),
    );
    let e = assert_ok(&o, "--exposure auto");
    let line = e
        .lines()
        .find(|l| l.starts_with("PNG exposure: auto, "))
        .unwrap_or_else(|| panic!("{e}"));
    let stops: f32 = line["PNG exposure: auto, ".len()..]
        .trim_end_matches(" stops")
        .parse()
        .unwrap();
    assert!(stops < -5.0, "{line}");
    assert!(white_fraction(&d.join("b.png")) < 0.5);
    assert!(!e.contains("notice: "), "{e}");

    let e = assert_ok(
        &render(
            &d,
            &[&bright[..], &["-o", "c.exr", "--exposure", "0"]].concat(),
        ),
        "0",
    );
    assert!(!e.contains("--exposure auto ("), "{e}");
    assert_eq!(
        files(&d),
        ["a.exr", "a.png", "b.exr", "b.png", "c.exr", "c.png"]
    );
}
