//! Line charts on log or linear axes (the study's error-vs-time and bias-vs-c curves),
//! written as SVG (with title, axis labels and legend) and PNG.

use crate::output::{draw_text, draw_text_up, put, text_width, write_png_image, xml, OutputError};
use std::fmt::Write as _;
use std::path::Path;

/// One curve: a name, a colour and its points (x, y).
pub struct Series {
    pub name: String,
    pub colour: [u8; 3],
    pub points: Vec<(f64, f64)>,
}

pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

/// A palette of distinguishable colours for series.
pub fn colour(i: usize) -> [u8; 3] {
    const P: [[u8; 3]; 10] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ];
    P[i % P.len()]
}

const W: f64 = 720.0;
const H: f64 = 480.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 200.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;

impl LineChart {
    fn usable(&self, p: (f64, f64)) -> bool {
        p.0.is_finite()
            && p.1.is_finite()
            && (!self.log_x || p.0 > 0.0)
            && (!self.log_y || p.1 > 0.0)
    }

    fn axis(v: f64, log: bool) -> f64 {
        if log {
            v.log10()
        } else {
            v
        }
    }

    /// (x min, x max, y min, y max) on the axes' scale (log10 for log axes).
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let mut b = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for s in &self.series {
            for &p in s.points.iter().filter(|&&p| self.usable(p)) {
                let (x, y) = (Self::axis(p.0, self.log_x), Self::axis(p.1, self.log_y));
                b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
            }
        }
        if b.0 > b.1 {
            return (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |lo: f64, hi: f64, log: bool| {
            if log {
                (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
            } else if hi > lo {
                let m = 0.05 * (hi - lo);
                (lo - m, hi + m)
            } else {
                (lo - 1.0, hi + 1.0)
            }
        };
        let (x0, x1) = pad(b.0, b.1, self.log_x);
        let (y0, y1) = pad(b.2, b.3, self.log_y);
        (x0, x1, y0, y1)
    }

    fn project(&self, p: (f64, f64), b: (f64, f64, f64, f64)) -> (f64, f64) {
        let (x, y) = (Self::axis(p.0, self.log_x), Self::axis(p.1, self.log_y));
        let px = LEFT + (x - b.0) / (b.1 - b.0) * (W - LEFT - RIGHT);
        let py = H - BOTTOM - (y - b.2) / (b.3 - b.2) * (H - TOP - BOTTOM);
        (px, py)
    }

    /// Tick positions on the axes' scale: decades on log axes, 5 steps on linear ones.
    fn ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
        if log {
            (lo as i32..=hi as i32).map(|e| e as f64).collect()
        } else {
            (0..=5).map(|i| lo + (hi - lo) * i as f64 / 5.0).collect()
        }
    }

    fn label(v: f64, log: bool) -> String {
        if log {
            format!("1e{}", v as i32)
        } else {
            format!("{v:.3}")
        }
    }

    pub fn to_svg(&self) -> String {
        let b = self.bounds();
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
        );
        let _ = write!(
            s,
            r#"<text x="{}" y="22" font-size="15" text-anchor="middle">{}</text>"#,
            (LEFT + W - RIGHT) / 2.0,
            xml(&self.title)
        );
        let (x0, y0) = (LEFT, H - BOTTOM);
        let (x1, y1) = (W - RIGHT, TOP);
        let _ = write!(
            s,
            r#"<rect x="{x0}" y="{y1}" width="{}" height="{}" fill="none" stroke="black"/>"#,
            x1 - x0,
            y0 - y1
        );
        for t in Self::ticks(b.0, b.1, self.log_x) {
            let (px, _) = self.project((unaxis(t, self.log_x), unaxis(b.2, self.log_y)), b);
            let _ = write!(
                s,
                r##"<line x1="{px}" y1="{y1}" x2="{px}" y2="{y0}" stroke="#ddd"/><text x="{px}" y="{}" text-anchor="middle">{}</text>"##,
                y0 + 16.0,
                Self::label(t, self.log_x)
            );
        }
        for t in Self::ticks(b.2, b.3, self.log_y) {
            let (_, py) = self.project((unaxis(b.0, self.log_x), unaxis(t, self.log_y)), b);
            let _ = write!(
                s,
                r##"<line x1="{x0}" y1="{py}" x2="{x1}" y2="{py}" stroke="#ddd"/><text x="{}" y="{}" text-anchor="end">{}</text>"##,
                x0 - 6.0,
                py + 4.0,
                Self::label(t, self.log_y)
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            (x0 + x1) / 2.0,
            H - 18.0,
            xml(&self.x_label)
        );
        let _ = write!(
            s,
            r#"<text x="18" y="{}" text-anchor="middle" transform="rotate(-90 18 {})">{}</text>"#,
            (y0 + y1) / 2.0,
            (y0 + y1) / 2.0,
            xml(&self.y_label)
        );
        for (i, series) in self.series.iter().enumerate() {
            let [r, g, bl] = series.colour;
            let pts: Vec<String> = series
                .points
                .iter()
                .filter(|&&p| self.usable(p))
                .map(|&p| {
                    let (x, y) = self.project(p, b);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let _ = write!(
                s,
                r#"<polyline points="{}" fill="none" stroke="rgb({r},{g},{bl})" stroke-width="2"/>"#,
                pts.join(" ")
            );
            for p in &pts {
                let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
                let _ = write!(
                    s,
                    r#"<circle cx="{x}" cy="{y}" r="2.5" fill="rgb({r},{g},{bl})"/>"#
                );
            }
            let ly = TOP + 10.0 + 16.0 * i as f64;
            let _ = write!(
                s,
                r#"<line x1="{}" y1="{ly}" x2="{}" y2="{ly}" stroke="rgb({r},{g},{bl})" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
                W - RIGHT + 10.0,
                W - RIGHT + 30.0,
                W - RIGHT + 35.0,
                ly + 4.0,
                xml(&series.name)
            );
        }
        s.push_str("</svg>\n");
        s
    }

    pub fn write_svg(&self, path: &Path) -> Result<(), OutputError> {
        crate::output::write_text(path, &self.to_svg())
    }

    /// A raster of the chart: title, axis labels, tick labels, grid, curves and a
    /// legend, as in the SVG.
    pub fn write_png(&self, path: &Path) -> Result<(), OutputError> {
        let (w, h) = (W as u32, H as u32);
        let mut img = image::RgbImage::from_pixel(w, h, image::Rgb([255; 3]));
        let b = self.bounds();
        let black = image::Rgb([0u8; 3]);
        let grey = image::Rgb([220u8; 3]);
        let (x0, y0, x1, y1) = (
            LEFT as i64,
            (H - BOTTOM) as i64,
            (W - RIGHT) as i64,
            TOP as i64,
        );
        let line = |img: &mut image::RgbImage, a: (f64, f64), c: (f64, f64), col, thick: i64| {
            let steps = ((c.0 - a.0).abs().max((c.1 - a.1).abs()) as i64).max(1);
            for k in 0..=steps {
                let f = k as f64 / steps as f64;
                let (x, y) = (a.0 + f * (c.0 - a.0), a.1 + f * (c.1 - a.1));
                for d in 0..thick {
                    put(img, x as i64 + d, y as i64, col);
                    put(img, x as i64, y as i64 + d, col);
                }
            }
        };
        for t in Self::ticks(b.0, b.1, self.log_x) {
            let (p, _) = self.project((unaxis(t, self.log_x), unaxis(b.2, self.log_y)), b);
            line(&mut img, (p, y1 as f64), (p, y0 as f64), grey, 1);
            let label = Self::label(t, self.log_x);
            let lx = p as i64 - text_width(&label, 1) as i64 / 2;
            draw_text(&mut img, lx, y0 + 6, &label, 1, black);
        }
        for t in Self::ticks(b.2, b.3, self.log_y) {
            let (_, p) = self.project((unaxis(b.0, self.log_x), unaxis(t, self.log_y)), b);
            line(&mut img, (x0 as f64, p), (x1 as f64, p), grey, 1);
            let label = Self::label(t, self.log_y);
            let lx = x0 - 6 - text_width(&label, 1) as i64;
            draw_text(&mut img, lx, p as i64 - 4, &label, 1, black);
        }
        // The frame.
        let (l, r, top, bot) = (x0 as f64, x1 as f64, y1 as f64, y0 as f64);
        for (a, c) in [
            ((l, bot), (r, bot)),
            ((l, top), (r, top)),
            ((l, top), (l, bot)),
            ((r, top), (r, bot)),
        ] {
            line(&mut img, a, c, black, 1);
        }
        let tx = (LEFT + W - RIGHT) as i64 / 2 - text_width(&self.title, 1) as i64 / 2;
        draw_text(&mut img, tx.max(2), 12, &self.title, 1, black);
        let xl = (x0 + x1) / 2 - text_width(&self.x_label, 1) as i64 / 2;
        draw_text(&mut img, xl, h as i64 - 22, &self.x_label, 1, black);
        let yl = (y0 + y1) / 2 + text_width(&self.y_label, 1) as i64 / 2;
        draw_text_up(&mut img, 8, yl, &self.y_label, black);
        for (i, series) in self.series.iter().enumerate() {
            let col = image::Rgb(series.colour);
            let pts: Vec<(f64, f64)> = series
                .points
                .iter()
                .filter(|&&p| self.usable(p))
                .map(|&p| self.project(p, b))
                .collect();
            for seg in pts.windows(2) {
                line(&mut img, seg[0], seg[1], col, 2);
            }
            for &(x, y) in &pts {
                for dy in -2..=2 {
                    for dx in -2..=2 {
                        put(&mut img, x as i64 + dx, y as i64 + dy, col);
                    }
                }
            }
            let ly = TOP + 10.0 + 16.0 * i as f64;
            line(
                &mut img,
                (W - RIGHT + 10.0, ly),
                (W - RIGHT + 30.0, ly),
                col,
                3,
            );
            draw_text(
                &mut img,
                (W - RIGHT + 35.0) as i64,
                ly as i64 - 4,
                &series.name,
                1,
                black,
            );
        }
        write_png_image(path, &img)
    }
}

fn unaxis(v: f64, log: bool) -> f64 {
    if log {
        10f64.powf(v)
    } else {
        v
    }
}
