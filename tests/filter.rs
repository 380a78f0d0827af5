//! The joint bilateral filter (src/render/filter.rs, glsl/bilateral_filter.comp) and the
//! preview frames of `render --preview-dir`: a flat image comes back unchanged, a hard
//! edge does not bleed, a noisy Cornell box gets closer to the reference, previews do
//! not change the final image by a bit, and the CLI writes NAME.filtered.* beside the
//! raw image it would have written anyway.

mod common;
use common::Scratch;

use pathregen::output::Image;
use pathregen::render::layout::FilterGuide;
use pathregen::render::shared::guide_class;
use pathregen::render::{Filter, FilterSettings, Guides, Mode, RenderSettings, Renderer};
use std::path::Path;
use std::process::Command;

fn guide(normal: [f32; 3], depth: f32, albedo: f32, class: u32) -> FilterGuide {
    FilterGuide {
        normal,
        depth,
        albedo: [albedo; 3],
        guide_class: class,
    }
}

fn variants() -> Vec<FilterSettings> {
    let base = FilterSettings::default();
    let mut v = Vec::new();
    for demodulate in [false, true] {
        for sigma_color in [None, Some(0.5)] {
            v.push(FilterSettings {
                demodulate,
                sigma_color,
                ..base.clone()
            });
        }
    }
    // A wide window, to reach far across an edge.
    v.push(FilterSettings {
        radius: 12,
        sigma_spatial: 8.0,
        ..base
    });
    v
}

#[test]
fn a_flat_image_comes_back_unchanged() {
    let ctx = common::gpu();
    // Not a multiple of the 8x8 tile, so partial tiles are covered.
    let (w, h) = (37, 23);
    let colour = [0.25f32, 0.5, 1.5];
    let img = Image {
        width: w,
        height: h,
        pixels: vec![colour; (w * h) as usize],
    };
    let g = guide([0.0, 0.0, 1.0], 2.0, 0.6, guide_class::SURFACE);
    let guides = Guides::from_texels(w, h, vec![g; (w * h) as usize]).unwrap();
    let mut filter = Filter::new(&ctx);
    for s in variants() {
        let out = filter.apply(&img, &guides, &s).unwrap();
        assert_eq!((out.image.width, out.image.height), (w, h));
        for (i, p) in out.image.pixels.iter().enumerate() {
            for c in 0..3 {
                let rel = (p[c] - colour[c]).abs() / colour[c];
                assert!(
                    rel < 1e-5,
                    "{}: pixel {i} channel {c} is {} instead of {}",
                    s.describe(),
                    p[c],
                    colour[c]
                );
            }
        }
    }
    common::assert_clean(&ctx);
}

/// Left of column `edge` colour `a` under guide `ga`, right of it `b` under `gb`.
fn two_regions(
    w: u32,
    h: u32,
    edge: u32,
    (a, ga): ([f32; 3], FilterGuide),
    (b, gb): ([f32; 3], FilterGuide),
) -> (Image, Guides) {
    let mut img = Image::new(w, h);
    let mut texels = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let left = x < edge;
            img.pixels[(y * w + x) as usize] = if left { a } else { b };
            texels.push(if left { ga } else { gb });
        }
    }
    (img, Guides::from_texels(w, h, texels).unwrap())
}

fn assert_no_bleeding(name: &str, out: &Image, edge: u32, a: [f32; 3], b: [f32; 3], tol: f32) {
    for y in 0..out.height {
        for x in 0..out.width {
            let want = if x < edge { a } else { b };
            let got = out.get(x, y);
            for c in 0..3 {
                assert!(
                    (got[c] - want[c]).abs() <= tol * want[c],
                    "{name}: pixel ({x}, {y}) channel {c} is {} instead of {} (bleeding)",
                    got[c],
                    want[c]
                );
            }
        }
    }
}

#[test]
fn a_hard_edge_does_not_bleed() {
    let ctx = common::gpu();
    let mut filter = Filter::new(&ctx);
    let (w, h, edge) = (48, 20, 21);
    let (a, b) = ([1.0f32, 0.9, 0.8], [0.05f32, 0.04, 0.03]);
    let ga = guide([0.0, 0.0, 1.0], 2.0, 0.8, guide_class::SURFACE);
    // Every guide differs across the edge, then each alone.
    let cases = [
        (
            "all guides",
            guide([1.0, 0.0, 0.0], 3.0, 0.2, guide_class::SURFACE),
        ),
        (
            "normal",
            FilterGuide {
                normal: [1.0, 0.0, 0.0],
                ..ga
            },
        ),
        ("depth", FilterGuide { depth: 3.0, ..ga }),
        (
            "albedo",
            FilterGuide {
                albedo: [0.2; 3],
                ..ga
            },
        ),
        (
            "class (emitter)",
            FilterGuide {
                guide_class: guide_class::EMITTER,
                ..ga
            },
        ),
        (
            "class (miss)",
            FilterGuide {
                guide_class: guide_class::MISS,
                ..ga
            },
        ),
    ];
    for (name, gb) in cases {
        let (img, guides) = two_regions(w, h, edge, (a, ga), (b, gb));
        for s in variants() {
            let out = filter.apply(&img, &guides, &s).unwrap();
            assert_no_bleeding(
                &format!("{name}, {}", s.describe()),
                &out.image,
                edge,
                a,
                b,
                1e-4,
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn demodulation_keeps_albedo_detail_the_albedo_term_does_not_guard() {
    // A flat plane in even light (irradiance 1), its albedo a 3-pixel checkerboard:
    // the radiance is the albedo. With the albedo term off, demodulation filters the
    // constant irradiance and gives the checkerboard back; filtering radiance blurs it.
    let ctx = common::gpu();
    let mut filter = Filter::new(&ctx);
    let (w, h) = (30, 18);
    let mut img = Image::new(w, h);
    let mut texels = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let albedo = if (x / 3 + y / 3) % 2 == 0 { 0.8 } else { 0.2 };
            img.pixels[(y * w + x) as usize] = [albedo; 3];
            texels.push(guide([0.0, 1.0, 0.0], 2.0, albedo, guide_class::SURFACE));
        }
    }
    let guides = Guides::from_texels(w, h, texels).unwrap();
    let off = FilterSettings {
        sigma_albedo: f32::INFINITY,
        ..FilterSettings::default()
    };
    let demodulated = filter
        .apply(
            &img,
            &guides,
            &FilterSettings {
                demodulate: true,
                ..off.clone()
            },
        )
        .unwrap();
    let radiance = filter
        .apply(
            &img,
            &guides,
            &FilterSettings {
                demodulate: false,
                ..off
            },
        )
        .unwrap();
    let max_error = |out: &Image| {
        out.pixels
            .iter()
            .zip(&img.pixels)
            .map(|(a, b)| (a[0] - b[0]).abs() / b[0])
            .fold(0f32, f32::max)
    };
    assert!(
        max_error(&demodulated.image) < 1e-5,
        "{}",
        max_error(&demodulated.image)
    );
    assert!(
        max_error(&radiance.image) > 0.3,
        "{}",
        max_error(&radiance.image)
    );
    common::assert_clean(&ctx);
}

#[test]
fn pixels_split_by_an_edge_are_no_neighbours_of_whole_ones() {
    // A column of pixels straddling a light's outline (MIXED, very bright) between two
    // whole regions of the same guides: nothing of it may reach the whole pixels.
    let ctx = common::gpu();
    let mut filter = Filter::new(&ctx);
    let (w, h, col) = (33, 17, 16);
    let g = guide([0.0, -1.0, 0.0], 2.0, 0.8, guide_class::SURFACE);
    let split = FilterGuide {
        guide_class: guide_class::SURFACE | guide_class::MIXED | 1 << guide_class::SPLIT_SHIFT,
        ..g
    };
    let mut img = Image::new(w, h);
    let mut texels = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mixed = x == col;
            img.pixels[(y * w + x) as usize] = if mixed { [9.0; 3] } else { [0.5; 3] };
            texels.push(if mixed { split } else { g });
        }
    }
    let guides = Guides::from_texels(w, h, texels).unwrap();
    let out = filter
        .apply(&img, &guides, &FilterSettings::default())
        .unwrap();
    for y in 0..h {
        for x in 0..w {
            let want = if x == col { 9.0 } else { 0.5 };
            let got = out.image.get(x, y)[0];
            assert!(
                (got - want).abs() < 1e-5 * want,
                "({x}, {y}): {got} instead of {want}"
            );
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn the_filter_brings_a_noisy_cornell_box_closer_to_the_reference() {
    let Some(path) = common::shared("reference/cornell-box/cornell-box-16k.exr") else {
        return;
    };
    let reference = Image::read_exr(&path).unwrap();
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let (w, h) = (reference.width, reference.height);
    let settings = RenderSettings {
        width: w,
        height: h,
        ..Default::default()
    };
    let (raw, _) = renderer.render(&settings, &scene.camera, 4).unwrap();
    let guides = Guides::trace(&renderer, &scene, &scene.camera, w, h).unwrap();
    let mut filter = Filter::new(&ctx);
    let filtered = filter
        .apply(&raw, &guides, &FilterSettings::default())
        .unwrap();
    let raw_rmse = raw.compare(&reference).unwrap().rmse;
    let filtered_rmse = filtered.image.compare(&reference).unwrap().rmse;
    println!(
        "4 spp: raw RMSE {raw_rmse:.5}, filtered {filtered_rmse:.5} ({:.2} ms on the GPU)",
        filtered.gpu_ms
    );
    // Measured 0.098 -> 0.060 (docs/results/lavapipe/filter.md).
    assert!(
        filtered_rmse < 0.75 * raw_rmse,
        "filtered RMSE {filtered_rmse} is not well below the raw {raw_rmse}"
    );
    common::assert_clean(&ctx);
}

#[test]
fn the_primary_aov_in_bands_of_rows_is_the_whole_one() {
    // The guides trace large images (and their 2x2 sub-pixel grid) in bands of rows.
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    let (w, h) = (37, 29);
    let whole = renderer.primary_aov(&scene.camera, w, h).unwrap();
    let mut banded = Vec::new();
    for start in (0..h).step_by(5) {
        let rows = start..(start + 5).min(h);
        banded.extend(
            renderer
                .primary_aov_rows(&scene.camera, w, h, rows)
                .unwrap(),
        );
    }
    assert_eq!(whole, banded);
    assert!(renderer
        .primary_aov_rows(&scene.camera, w, h, 20..30)
        .is_err());
    common::assert_clean(&ctx);
}

#[test]
fn passes_of_any_size_give_the_same_image_bit_for_bit() {
    // What previews rely on: a frame is taken between passes, and the passes are sized
    // to reach the next frame, but the film holds the same samples summed in the same
    // order however the passes were cut.
    let ctx = common::gpu();
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for mode in [Mode::Pr, Mode::No] {
        let settings = RenderSettings {
            mode,
            width: 24,
            height: 16,
            tr: 20,
            seed: 7,
            ..Default::default()
        };
        let mut whole = renderer.session(&settings, &scene.camera).unwrap();
        whole.run_until(12).unwrap();
        let mut cut = renderer.session(&settings, &scene.camera).unwrap();
        for n in [1, 2, 1, 3, 5] {
            cut.run_pass(n).unwrap();
            let _ = cut.image().unwrap(); // a preview in between
        }
        assert_eq!(cut.samples_per_pixel(), 12);
        assert!(
            cut.passes() > whole.passes(),
            "{mode:?}: the cut render was not cut"
        );
        let (a, b) = (whole.sums().unwrap(), cut.sums().unwrap());
        assert!(
            a.0.iter()
                .zip(&b.0)
                .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits))
                && a.1 == b.1,
            "{mode:?}: cutting the passes changed the film"
        );
    }
    common::assert_clean(&ctx);
}

// The command line.

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pathregen"));
    c.env("PATHREGEN_VALIDATION", "1");
    c
}

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("filter-{name}"))
}

fn render(args: &[&str], out: &Path) -> String {
    let o = bin()
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {stderr}");
    assert!(
        !stderr.contains("[ERROR") && !stderr.contains("[WARNING"),
        "validation: {stderr}"
    );
    String::from_utf8_lossy(&o.stdout).into_owned() + &stderr
}

const SMALL: [&str; 6] = ["--width", "32", "--height", "24", "--spp", "3"];

#[test]
fn render_filter_writes_the_filtered_image_beside_the_raw_one() {
    let d = tmp("files");
    render(&SMALL, &d.join("plain.exr"));
    let mut args = SMALL.to_vec();
    args.push("--filter");
    render(&args, &d.join("box.exr"));
    let raw = Image::read_exr(&d.join("box.exr")).unwrap();
    let plain = Image::read_exr(&d.join("plain.exr")).unwrap();
    assert_eq!(raw, plain, "--filter changed the raw image");
    let filtered = Image::read_exr(&d.join("box.filtered.exr")).unwrap();
    assert_eq!((filtered.width, filtered.height), (32, 24));
    assert!(filtered.all_finite());
    assert_ne!(filtered, raw, "the filtered image is the raw one");
    assert!(d.join("box.png").is_file() && d.join("box.filtered.png").is_file());
    let meta = Image::read_exr_metadata(&d.join("box.filtered.exr")).unwrap();
    assert!(
        meta.iter()
            .any(|(k, v)| k == "pathregen:filter" && v.contains("radius")),
        "{meta:?}"
    );
    // With --no-png no PNG of either kind, and nothing else left behind.
    let e = tmp("files-nopng");
    args.push("--no-png");
    render(&args, &e.join("x.exr"));
    let mut left: Vec<String> = std::fs::read_dir(&e)
        .unwrap()
        .map(|f| f.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["x.exr", "x.filtered.exr"]);
}

#[test]
fn bad_filter_flags_are_rejected_naming_the_flag() {
    for (args, needle) in [
        (
            vec!["--filter", "--filter-radius", "40"],
            "--filter-radius 40",
        ),
        (vec!["--filter", "--filter-radius", "-1"], "--filter-radius"),
        (
            vec!["--filter", "--filter-sigma-normal", "0"],
            "--filter-sigma-normal 0",
        ),
        (
            vec!["--filter-sigma-depth", "-1"],
            "--filter-sigma-depth -1",
        ),
        (
            vec!["--filter-sigma-color", "nan"],
            "--filter-sigma-color NaN",
        ),
        (vec!["--filter-demodulate", "maybe"], "--filter-demodulate"),
    ] {
        let o = bin().arg("render").args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(
            stderr.contains(needle),
            "{args:?}: stderr lacks '{needle}': {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// (index, seconds, spp) from `NNNN-T.TTs-Sspp.png`.
fn parse_frame(name: &str) -> Option<(u32, f64, u32)> {
    let stem = name.strip_suffix(".png")?;
    let mut parts = stem.split('-');
    let index = parts.next()?.parse().ok()?;
    let secs = parts.next()?.strip_suffix('s')?.parse().ok()?;
    let spp = parts.next()?.strip_suffix("spp")?.parse().ok()?;
    parts.next().is_none().then_some((index, secs, spp))
}

#[test]
fn preview_frames_come_at_growing_intervals_and_leave_the_image_unchanged() {
    let d = tmp("preview");
    let size = [
        "--width", "64", "--height", "64", "--spp", "160", "--no-png",
    ];
    render(&size, &d.join("plain.exr"));
    let frames_dir = d.join("frames");
    let mut args = size.to_vec();
    args.extend(["--preview-dir", frames_dir.to_str().unwrap()]);
    let log = render(&args, &d.join("previewed.exr"));
    let a = Image::read_exr(&d.join("plain.exr")).unwrap();
    let b = Image::read_exr(&d.join("previewed.exr")).unwrap();
    assert!(
        a.pixels
            .iter()
            .zip(&b.pixels)
            .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits)),
        "previews changed the final image"
    );
    let names: Vec<String> = std::fs::read_dir(&frames_dir)
        .unwrap()
        .map(|f| f.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut frames: Vec<(u32, f64, u32)> = names
        .iter()
        .filter(|n| !n.ends_with(".filtered.png"))
        .map(|n| parse_frame(n).unwrap_or_else(|| panic!("odd frame name {n}")))
        .collect();
    frames.sort_by_key(|f| f.0);
    println!("{log}\nframes: {frames:?}");
    assert!(
        frames.len() >= 3,
        "only {} frames: {frames:?}",
        frames.len()
    );
    for (i, &(index, t, spp)) in frames.iter().enumerate() {
        assert_eq!(index, i as u32 + 1, "frames are numbered 1, 2, ...");
        // Frame i is never before 0.1 * 2^(i-1) s: the intervals at least double.
        assert!(
            t >= 0.1 * 2f64.powi(i as i32) - 0.005,
            "frame {index} at {t} s: {frames:?}"
        );
        assert!((1..=160).contains(&spp));
        let raw = format!("{index:04}-{t:.2}s-{spp}spp");
        assert!(
            names.contains(&format!("{raw}.filtered.png")),
            "no filtered {raw}"
        );
        if i > 0 {
            let (_, t0, spp0) = frames[i - 1];
            assert!(t > t0 && spp > spp0, "{frames:?}");
            // The next frame is due at the first time of 0.1 * 2^k s after the last:
            // intervals double, and a late frame skips the times it overran rather
            // than being followed back to back (the names round times to 0.01 s).
            let mut due = 0.1;
            while due <= t0 - 0.005 {
                due *= 2.0;
            }
            assert!(
                t >= due - 0.005,
                "frame {index} at {t} s, due {due} s: {frames:?}"
            );
        }
    }
}
