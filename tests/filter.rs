//! The joint bilateral filter (src/render/filter.rs, glsl/bilateral_filter.comp): a flat
//! image comes back unchanged, a hard edge does not bleed, a noisy Cornell box gets
//! closer to the reference; and passes of any size give the same image.

mod common;

use pathregen::output::Image;
use pathregen::render::layout::FilterGuide;
use pathregen::render::shared::guide_class;
use pathregen::render::{Filter, FilterSettings, Guides, Mode, RenderSettings, Renderer};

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
    // Measured 0.098 -> 0.051 (docs/results/lavapipe/filter.md).
    assert!(
        filtered_rmse < 0.75 * raw_rmse,
        "filtered RMSE {filtered_rmse} is not well below the raw {raw_rmse}"
    );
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
        let (a, b) = (whole.film().unwrap(), cut.film().unwrap());
        assert!(
            a.iter()
                .zip(&b)
                .all(
                    |(x, y)| x.radiance_sum.map(f64::to_bits) == y.radiance_sum.map(f64::to_bits)
                        && x.paths == y.paths
                ),
            "{mode:?}: cutting the passes changed the film"
        );
    }
    common::assert_clean(&ctx);
}
