//! `pathregen filter-study`: what the joint bilateral filter buys and costs. Renders a
//! scene progressively to each --spp, measures the raw and the filtered image against
//! a reference (over all pixels, the pixels next to guide edges, and the rest), tries
//! variants of the settings (--sweep: one setting at a time around the base), and times
//! the filter at other image sizes. Markdown on stdout, JSON with --json.

use super::filter::FilterArgs;
use super::{load_scene, open_gpu, SceneArgs};
use anyhow::{bail, Context as _, Result};
use clap::Args;
use pathregen::output::Image;
use pathregen::render::{Filter, FilterSettings, Guides, RenderSettings, Renderer};
use pathregen::study::{measure, ErrorMetrics, Reference};
use serde_json::{json, Value};
use std::path::PathBuf;

#[derive(Args, Debug, Clone)]
pub struct FilterStudyArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub reference: super::study::ReferenceArgs,
    /// Samples per pixel at which to measure (one progressive render).
    #[arg(long, value_delimiter = ',', default_value = "1,4,16,64")]
    pub spp: Vec<u32>,
    /// Seed of the render.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Also vary each setting alone around the base settings.
    #[arg(long)]
    pub sweep: bool,
    /// Image sizes WxH at which to time the filter (on a 1-spp render of the scene).
    #[arg(long, value_delimiter = ',', default_value = "512x512,1920x1080")]
    pub timing: Vec<String>,
    /// Timed runs per size (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    pub timing_runs: u32,
    /// A label for the tables (default: the scene's name).
    #[arg(long)]
    pub name: Option<String>,
    /// JSON output.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the raw and filtered images at each spp here (EXR and PNG).
    #[arg(long)]
    pub images: Option<PathBuf>,
    /// The base settings (the --filter-* flags of `render`).
    #[command(flatten)]
    pub filter: FilterArgs,
}

/// Errors of one image: everywhere, next to guide edges, away from them.
#[derive(Clone, Debug, serde::Serialize)]
struct Errors {
    all: ErrorMetrics,
    edge_rmse: f64,
    interior_rmse: f64,
}

fn errors(img: &Image, reference: &Reference, edges: &[bool], interior: &[bool]) -> Errors {
    // `measure` leaves the masked pixels out of `rmse_without_lights`.
    Errors {
        all: measure(img, reference, Some(edges)),
        edge_rmse: measure(img, reference, Some(interior)).rmse_without_lights,
        interior_rmse: measure(img, reference, Some(edges)).rmse_without_lights,
    }
}

fn mean3(v: [f64; 3]) -> f64 {
    (v[0] + v[1] + v[2]) / 3.0
}

/// The sweep: (label, settings), one setting changed at a time.
fn variants(base: &FilterSettings) -> Vec<(String, FilterSettings)> {
    let mut v = vec![("base".to_string(), base.clone())];
    for (r, s) in [
        (1, 0.5),
        (2, 1.0),
        (3, 1.5),
        (4, 2.0),
        (6, 3.0),
        (8, 4.0),
        (12, 6.0),
        (16, 8.0),
    ] {
        v.push((
            format!("radius {r}, sigma_spatial {s}"),
            FilterSettings {
                radius: r,
                sigma_spatial: s,
                ..base.clone()
            },
        ));
    }
    for s in [1.0, 2.0, 4.0, 8.0, f32::INFINITY] {
        v.push((
            format!("sigma_spatial {s}"),
            FilterSettings {
                sigma_spatial: s,
                ..base.clone()
            },
        ));
    }
    for s in [0.02, 0.05, 0.1, 0.2, 0.5, f32::INFINITY] {
        v.push((
            format!("sigma_normal {s}"),
            FilterSettings {
                sigma_normal: s,
                ..base.clone()
            },
        ));
    }
    for s in [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, f32::INFINITY] {
        v.push((
            format!("sigma_depth {s}"),
            FilterSettings {
                sigma_depth: s,
                ..base.clone()
            },
        ));
    }
    for s in [0.01, 0.02, 0.05, 0.1, 0.2, f32::INFINITY] {
        v.push((
            format!("sigma_albedo {s}"),
            FilterSettings {
                sigma_albedo: s,
                ..base.clone()
            },
        ));
    }
    for s in [0.05, 0.1, 0.2, 0.5, 1.0, 2.0] {
        v.push((
            format!("sigma_color {s}"),
            FilterSettings {
                sigma_color: Some(s),
                ..base.clone()
            },
        ));
    }
    for r in [0, 1, 2, 3, 4, 8] {
        v.push((
            format!("mixed_radius {r}"),
            FilterSettings {
                mixed_radius: r,
                ..base.clone()
            },
        ));
    }
    // Demodulation changes nothing while the albedo term keeps materials apart (all
    // mixing is then within one albedo): with the albedo term off it decides whether
    // neighbours of another material lend their irradiance or their radiance.
    for (sigma_albedo, demodulate) in [
        (base.sigma_albedo, !base.demodulate),
        (0.2, true),
        (0.2, false),
        (f32::INFINITY, true),
        (f32::INFINITY, false),
    ] {
        v.push((
            format!("sigma_albedo {sigma_albedo}, demodulate {demodulate}"),
            FilterSettings {
                sigma_albedo,
                demodulate,
                ..base.clone()
            },
        ));
    }
    // Keep the first of equal settings (the base, then the sweep's order).
    let mut seen: Vec<FilterSettings> = Vec::new();
    v.retain(|(_, s)| {
        let new = !seen.contains(s);
        seen.push(s.clone());
        new
    });
    v
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once('x')
        .with_context(|| format!("--timing {s}: not WxH"))?;
    let (w, h): (u32, u32) = (
        w.parse()
            .with_context(|| format!("--timing {s}: bad width"))?,
        h.parse()
            .with_context(|| format!("--timing {s}: bad height"))?,
    );
    if w == 0 || h == 0 {
        bail!("--timing {s}: width and height must be at least 1");
    }
    Ok((w, h))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

pub fn run(a: FilterStudyArgs) -> Result<i32> {
    if let Some(p) = &a.json {
        pathregen::output::check_writable(p)?;
    }
    let base = a.filter.settings()?;
    if a.spp.is_empty() || a.spp.contains(&0) {
        bail!("--spp: give positive samples per pixel, e.g. 1,4,16,64");
    }
    let mut spps = a.spp.clone();
    spps.sort_unstable();
    spps.dedup();
    let sizes: Vec<(u32, u32)> = a
        .timing
        .iter()
        .filter(|s| !s.is_empty())
        .map(|s| parse_size(s))
        .collect::<Result<_>>()?;
    let reference = a.reference.load()?;
    let (width, height) = (reference.image.width, reference.image.height);
    if let Some(d) = &a.images {
        std::fs::create_dir_all(d).with_context(|| format!("--images {}", d.display()))?;
    }

    let scene = load_scene(&a.scene)?;
    let ctx = open_gpu(&a.scene.device)?;
    let renderer = Renderer::new(&ctx, &scene)?;
    let name = a.name.clone().unwrap_or_else(|| scene.name.clone());
    let guides = Guides::trace(&renderer, &scene, &scene.camera, width, height)?;
    let edges = guides.edges();
    let interior: Vec<bool> = edges.iter().map(|e| !e).collect();
    let edge_share = edges.iter().filter(|e| **e).count() as f64 / edges.len().max(1) as f64;
    eprintln!(
        "filter-study: {name} at {width}x{height}, spp {spps:?}, {:.1}% of pixels next to guide edges; base {}",
        100.0 * edge_share,
        base.describe()
    );
    let mut filter = Filter::new(&ctx);
    let settings = RenderSettings {
        width,
        height,
        seed: a.seed,
        ..Default::default()
    };
    let variants = if a.sweep {
        variants(&base)
    } else {
        let mut v = vec![("base".to_string(), base.clone())];
        v.push((
            format!("demodulate {}", !base.demodulate),
            FilterSettings {
                demodulate: !base.demodulate,
                ..base.clone()
            },
        ));
        v.push((
            "sigma_color 0.5".to_string(),
            FilterSettings {
                sigma_color: Some(0.5),
                ..base.clone()
            },
        ));
        v
    };

    let mut session = renderer.session(&settings, &scene.camera)?;
    let mut rows = Vec::new();
    // (variant, spp, filtered RMSE / raw RMSE)
    let mut sweep: Vec<Vec<(f64, f64)>> = vec![Vec::new(); variants.len()];
    for &spp in &spps {
        session.run_until(spp)?;
        let raw = session.image()?;
        let raw_err = errors(&raw, &reference, &edges, &interior);
        let mut filtered_rows = Vec::new();
        for (i, (label, s)) in variants.iter().enumerate() {
            let f = filter.apply(&raw, &guides, s)?;
            let e = errors(&f.image, &reference, &edges, &interior);
            sweep[i].push((e.all.rmse, e.all.rmse / raw_err.all.rmse.max(1e-30)));
            if i == 0 {
                if let Some(d) = &a.images {
                    for (img, tag) in [(&raw, "raw"), (&f.image, "filtered")] {
                        let stem = format!("{name}-{spp}spp-{tag}");
                        img.write_exr(&d.join(format!("{stem}.exr")))?;
                        img.write_png(&d.join(format!("{stem}.png")), 0.0)?;
                    }
                }
            }
            filtered_rows.push((label.clone(), e, f.gpu_ms));
        }
        eprintln!(
            "  {spp:>4} spp: raw RMSE {:.5}, filtered {:.5}",
            raw_err.all.rmse,
            sweep[0].last().map_or(0.0, |p| p.0)
        );
        rows.push((spp, raw_err, filtered_rows));
    }

    let mut timings = Vec::new();
    for &(w, h) in &sizes {
        let g = Guides::trace(&renderer, &scene, &scene.camera, w, h)?;
        let (img, _) = renderer.render(
            &RenderSettings {
                width: w,
                height: h,
                ..settings.clone()
            },
            &scene.camera,
            1,
        )?;
        filter.apply(&img, &g, &base)?; // pipeline, buffers, guides upload
        let (mut gpu, mut wall) = (Vec::new(), Vec::new());
        for _ in 0..a.timing_runs {
            let f = filter.apply(&img, &g, &base)?;
            gpu.push(f.gpu_ms);
            wall.push(f.wall.as_secs_f64() * 1e3);
        }
        let (gpu, wall) = (median(gpu), median(wall));
        eprintln!("  {w}x{h}: {gpu:.2} ms GPU, {wall:.1} ms with transfers");
        timings.push(json!({"width": w, "height": h, "gpu_ms": gpu, "wall_ms": wall}));
    }

    // Markdown.
    println!(
        "### {name} ({width}x{height}, {:.1}% of pixels at guide edges)\n",
        100.0 * edge_share
    );
    println!("Base: {}.\n", base.describe());
    println!("| spp | raw RMSE | filtered RMSE | filtered / raw | raw edge | filtered edge | raw interior | filtered interior | raw bias | filtered bias |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (spp, raw, filtered) in &rows {
        let f = &filtered[0].1;
        println!(
            "| {} | {:.5} | {:.5} | {:.3} | {:.5} | {:.5} | {:.5} | {:.5} | {:+.3}% | {:+.3}% |",
            spp,
            raw.all.rmse,
            f.all.rmse,
            f.all.rmse / raw.all.rmse.max(1e-30),
            raw.edge_rmse,
            f.edge_rmse,
            raw.interior_rmse,
            f.interior_rmse,
            100.0 * mean3(raw.all.bias),
            100.0 * mean3(f.all.bias)
        );
    }
    println!("\nFiltered RMSE / raw RMSE per variant (lower is better; < 1: the filter helps):\n");
    print!("| variant |");
    for spp in &spps {
        print!(" {spp} spp |");
    }
    println!("\n|---|{}", "---|".repeat(spps.len()));
    for ((label, _), points) in variants.iter().zip(&sweep) {
        print!("| {label} |");
        for (_, ratio) in points {
            print!(" {ratio:.3} |");
        }
        println!();
    }
    if !timings.is_empty() {
        println!(
            "\n| size | GPU ms (median of {}) | ms with upload + download |",
            a.timing_runs
        );
        println!("|---|---|---|");
        for t in &timings {
            println!(
                "| {}x{} | {:.2} | {:.1} |",
                t["width"],
                t["height"],
                t["gpu_ms"].as_f64().unwrap_or(0.0),
                t["wall_ms"].as_f64().unwrap_or(0.0)
            );
        }
    }
    println!();

    if let Some(path) = &a.json {
        let doc = json!({
            "scene": name,
            "device": ctx.info().name,
            "driver": ctx.info().driver,
            "width": width, "height": height, "seed": a.seed,
            "edge_pixel_share": edge_share,
            "reference": a.reference.names(),
            "base": base.describe(),
            "spp": rows.iter().map(|(spp, raw, filtered)| json!({
                "spp": spp,
                "raw": raw,
                "filtered": filtered.iter().map(|(l, e, ms)| json!({
                    "variant": l, "errors": e, "gpu_ms": ms,
                })).collect::<Vec<Value>>(),
            })).collect::<Vec<Value>>(),
            "variants": variants.iter().zip(&sweep).map(|((l, _), pts)| json!({
                "variant": l,
                "rmse": pts.iter().map(|p| p.0).collect::<Vec<_>>(),
                "ratio_to_raw": pts.iter().map(|p| p.1).collect::<Vec<_>>(),
            })).collect::<Vec<Value>>(),
            "timing": timings,
        });
        pathregen::output::write_text(path, &serde_json::to_string_pretty(&doc)?)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(0)
}
