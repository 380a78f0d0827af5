//! Every PNG chart of `profile` has a title, axis labels and tick labels.

mod common;

use common::cli::*;

/// Dark pixels of `img` inside the rectangle [x0, x1) x [y0, y1).
fn dark(img: &image::RgbImage, x0: u32, x1: u32, y0: u32, y1: u32) -> usize {
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 80))
        .count()
}

#[test]
fn profile_png_charts_have_titles_and_labelled_axes() {
    let d = tmp("charts");
    let o = run_in(
        &d,
        &[
            "profile",
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--tr",
            "8",
            "--no-overhead",
            "--json",
            "p.json",
        ],
    );
    assert_ok(&o, "profile");
    for name in ["p-fig1.png", "p-fig2.png"] {
        let img = image::open(d.join(name)).unwrap().to_rgb8();
        let (w, h) = img.dimensions();
        assert_eq!((w, h), (800, 400));
        // The title above the plot, the y label and ticks left of the axis (x = 78),
        // the x ticks and label below it (y = h - 44).
        assert!(dark(&img, 0, w, 0, 30) > 100, "{name}: no title");
        assert!(dark(&img, 0, 16, 0, h) > 30, "{name}: no y-axis label");
        assert!(
            dark(&img, 16, 74, 30, h - 44) > 60,
            "{name}: no y tick labels"
        );
        assert!(
            dark(&img, 0, w, h - 40, h - 22) > 20,
            "{name}: no x tick labels"
        );
        assert!(dark(&img, 0, w, h - 18, h) > 20, "{name}: no x-axis label");
    }
}
