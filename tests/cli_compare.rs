//! `pathregen compare`: EXR and PNG inputs, per-channel statistics, clear words instead
//! of NaN for black images, and the false-colour difference image.

mod common;

use common::cli::*;
use pathregen::output::Image;
use std::path::Path;

fn constant(d: &Path, name: &str, w: u32, h: u32, v: [f32; 3]) -> String {
    let mut img = Image::new(w, h);
    img.pixels.iter_mut().for_each(|p| *p = v);
    let p = d.join(name);
    if name.ends_with(".png") {
        img.write_png(&p, 0.0).unwrap();
    } else {
        img.write_exr(&p).unwrap();
    }
    name.to_string()
}

/// The cells of the row that starts with `name`.
fn row(out: &str, name: &str) -> Vec<String> {
    let line = out
        .lines()
        .find(|l| l.starts_with(name))
        .unwrap_or_else(|| panic!("no row '{name}': {out}"));
    line[name.len()..]
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

#[test]
fn compare_prints_per_channel_statistics() {
    let d = tmp("compare");
    let a = constant(&d, "a.exr", 4, 4, [0.5, 0.2, 0.0]);
    let b = constant(&d, "b.exr", 8, 8, [0.25, 0.2, 0.1]);
    let o = run_in(&d, &["compare", &a, &b]);
    assert_ok(&o, "compare");
    let out = stdout(&o);
    assert!(out.contains("box-downsampled 2x"), "{out}");
    assert_eq!(
        row(&out, "bias"),
        ["+0.25000", "+0.00000", "-0.10000"],
        "{out}"
    );
    assert_eq!(
        row(&out, "relative bias"),
        ["+100.000%", "+0.000%", "-100.000%"]
    );
    assert_eq!(row(&out, "rmse"), ["0.25000", "0.00000", "0.10000"]);
    // (0.25^2 / (0.25^2 + 0.01)), 0, 0.1^2 / (0.1^2 + 0.01)
    assert_eq!(row(&out, "relative mse"), ["0.86207", "0.00000", "0.50000"]);
    // Peak 0.25: 10 log10(0.0625 / 0.0625) = 0 dB, 10 log10(0.0625 / 0.01) = 7.96 dB; G agrees.
    assert_eq!(row(&out, "psnr (dB)"), ["0.00", "inf", "7.96"]);
    assert!(!out.to_lowercase().contains("nan"), "{out}");
}

#[test]
fn black_images_give_words_not_nan() {
    let d = tmp("compare-black");
    let a = constant(&d, "a.exr", 4, 4, [0.0; 3]);
    let b = constant(&d, "b.exr", 4, 4, [0.0; 3]);
    let o = run_in(&d, &["compare", &a, &b]);
    assert_ok(&o, "black");
    let out = stdout(&o);
    assert!(!out.to_lowercase().contains("nan"), "{out}");
    assert!(
        out.contains("reference mean is 0 in R, G, B: relative bias undefined"),
        "{out}"
    );
    assert!(
        out.contains("the reference is black: psnr undefined"),
        "{out}"
    );
    assert_eq!(row(&out, "relative bias"), ["undefined"; 3]);
    // A non-black image against a black reference: still no NaN.
    let c = constant(&d, "c.exr", 4, 4, [1.0, 0.0, 0.0]);
    let out = stdout(&run_in(&d, &["compare", &c, &b]));
    assert!(!out.to_lowercase().contains("nan"), "{out}");
    assert_eq!(row(&out, "bias"), ["+1.00000", "+0.00000", "+0.00000"]);
}

#[test]
fn png_inputs_are_decoded_to_linear() {
    let d = tmp("compare-png");
    let png = constant(&d, "a.png", 4, 4, [0.5, 0.2, 0.05]);
    let exr = constant(&d, "a.exr", 4, 4, [0.5, 0.2, 0.05]);
    let o = run_in(&d, &["compare", &png, &exr]);
    assert_ok(&o, "png");
    let out = stdout(&o);
    // 8-bit quantization only: well under 1% of each channel.
    for (cell, v) in row(&out, "bias").iter().zip([0.5, 0.2, 0.05]) {
        let bias: f64 = cell.parse().unwrap();
        assert!(bias.abs() < 0.01 * v, "{cell} of {v}: {out}");
    }
}

#[test]
fn the_difference_image_is_red_where_brighter_and_blue_where_darker() {
    let d = tmp("compare-diff");
    let mut a = Image::new(2, 1);
    a.pixels = vec![[0.8; 3], [0.2; 3]];
    a.write_exr(&d.join("a.exr")).unwrap();
    let b = constant(&d, "b.exr", 2, 1, [0.5; 3]);
    let o = run_in(&d, &["compare", "a.exr", &b, "--diff", "diff.png"]);
    let e = assert_ok(&o, "--diff");
    assert_eq!(wrote(&e), ["diff.png"]);
    let img = image::open(d.join("diff.png")).unwrap().to_rgb8();
    let (brighter, darker) = (img.get_pixel(0, 0).0, img.get_pixel(1, 0).0);
    assert!(brighter[0] > 200 && brighter[2] < 100, "{brighter:?}");
    assert!(darker[2] > 200 && darker[0] < 100, "{darker:?}");
}

#[test]
fn bad_inputs_are_errors() {
    let d = tmp("compare-bad");
    let a = constant(&d, "a.exr", 4, 4, [0.5; 3]);
    let b = constant(&d, "b.exr", 3, 3, [0.5; 3]);
    assert_fails(&run_in(&d, &["compare", &a, &b]), "size", "does not match");
    assert_fails(
        &run_in(&d, &["compare", &a, &a, "--diff", "d.exr"]),
        "--diff exr",
        "must end in .png",
    );
    assert_fails(
        &run_in(&d, &["compare", &a, "missing.exr"]),
        "missing",
        "missing.exr: cannot read",
    );
    std::fs::write(d.join("x.tiff"), b"no").unwrap();
    assert_fails(
        &run_in(&d, &["compare", &a, "x.tiff"]),
        "tiff",
        "unknown extension",
    );
    let mut nan = Image::new(4, 4);
    nan.pixels[3] = [f32::NAN, 0.0, 0.0];
    nan.write_exr(&d.join("nan.exr")).unwrap();
    assert_fails(
        &run_in(&d, &["compare", "nan.exr", &a]),
        "nan",
        "1 pixels are not finite",
    );
    assert!(!d.join("d.exr").exists());
}
