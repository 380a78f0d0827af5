//! `pathregen study`: the speed/accuracy trade as curves. Each setting (mode, c, Tr)
//! renders progressively; at doubling time budgets its error against a reference is
//! measured (reference noise removed); then the time each needs to reach NO's final
//! error. JSON plus PNG/SVG charts.

use super::{load_scene, open_gpu, SceneArgs};
use anyhow::{bail, Context as _, Result};
use clap::Args;
use pathregen::chart::{colour, LineChart, Series};
use pathregen::output::{BarChart, Image};
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::study::{measure, time_mse_product, time_to_error, ErrorMetrics, Reference};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Args, Debug, Clone)]
pub struct StudyArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub reference: ReferenceArgs,
    /// A setting MODE[:c=X][:tr=N], MODE one of no, pr, pr-reuse, bdpt, bdpt-no,
    /// wavefront; repeat the flag. Default: no, pr and pr-reuse at c 0.1, 0.01, 1e-3,
    /// 1e-4 (Tr 100), bdpt-no, bdpt and wavefront at the default c, and the PR modes at Tr 10, 30, 300 (the
    /// default c). The baseline is NO at the default c.
    #[arg(long = "setting")]
    pub settings: Vec<String>,
    /// First time budget in seconds; budgets double up to --max-time.
    #[arg(long, default_value_t = 0.1)]
    pub min_time: f64,
    /// Last time budget in seconds.
    #[arg(long, default_value_t = 30.0)]
    pub max_time: f64,
    /// Image width (default: the reference's).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height (default: the reference's).
    #[arg(long)]
    pub height: Option<u32>,
    /// JSON output; the charts go beside it as STEM-error, STEM-bias-c and
    /// STEM-speedup (.png and .svg).
    #[arg(long, default_value = "study.json")]
    pub json: PathBuf,
    /// Seed of the renders.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
}

/// The reference an error is measured against (study, filter-study).
#[derive(Args, Debug, Clone)]
pub struct ReferenceArgs {
    /// Reference EXR; give it twice (two independent halves) to have its own noise
    /// estimated and removed from every error.
    #[arg(long = "reference", value_name = "EXR", required = true, num_args = 1)]
    pub files: Vec<PathBuf>,
    /// The reference's own RMSE, when a single reference is given (e.g. from its README).
    #[arg(long, default_value_t = 0.0)]
    pub reference_rmse: f64,
}

impl ReferenceArgs {
    /// Reads the reference: one image with its known RMSE, or the mean of two halves
    /// with their per-pixel variance.
    pub fn load(&self) -> Result<Reference> {
        match self.files.as_slice() {
            [one] => Ok(Reference::single(
                Image::read_exr(one)?,
                self.reference_rmse * self.reference_rmse,
            )),
            [x, y] => Reference::from_halves(&Image::read_exr(x)?, &Image::read_exr(y)?)
                .with_context(|| format!("{} and {} differ in size", x.display(), y.display())),
            _ => bail!("--reference: give one file, or two independent halves"),
        }
    }

    /// The files, for a report.
    pub fn names(&self) -> Vec<String> {
        self.files.iter().map(|p| p.display().to_string()).collect()
    }
}

/// One setting of the study.
#[derive(Clone, Debug)]
struct Setting {
    mode: Mode,
    reuse_primary: bool,
    c: f64,
    tr: u32,
}

impl Setting {
    fn mode_name(&self) -> &'static str {
        match (self.mode, self.reuse_primary) {
            (Mode::No, _) => "no",
            (Mode::Pr, false) => "pr",
            (Mode::Pr, true) => "pr-reuse",
            (m, _) => m.name(),
        }
    }

    fn name(&self) -> String {
        match self.mode {
            Mode::No | Mode::BdptNo | Mode::Wavefront => {
                format!("{} c={}", self.mode_name(), self.c)
            }
            Mode::Pr | Mode::Bdpt => {
                format!("{} c={} tr={}", self.mode_name(), self.c, self.tr)
            }
        }
    }

    fn parse(spec: &str) -> Result<Self> {
        let mut parts = spec.split(':');
        let (mode, reuse_primary) = match parts.next().unwrap_or("") {
            "no" => (Mode::No, false),
            "pr" => (Mode::Pr, false),
            "pr-reuse" => (Mode::Pr, true),
            "bdpt" => (Mode::Bdpt, false),
            "bdpt-no" => (Mode::BdptNo, false),
            "wavefront" => (Mode::Wavefront, false),
            m => bail!(
                "--setting {spec}: unknown mode '{m}' (no, pr, pr-reuse, bdpt, bdpt-no, wavefront)"
            ),
        };
        let mut s = Setting {
            mode,
            reuse_primary,
            c: pathregen::render::DEFAULT_C,
            tr: 100,
        };
        for p in parts {
            match p.split_once('=') {
                Some(("c", v)) => {
                    s.c = v
                        .parse()
                        .ok()
                        .filter(|c: &f64| *c > 0.0 && *c < 1.0)
                        .with_context(|| format!("--setting {spec}: c must lie in (0, 1)"))?
                }
                Some(("tr", v)) => {
                    s.tr = v.parse().ok().filter(|t: &u32| *t > 0).with_context(|| {
                        format!("--setting {spec}: tr must be a positive integer")
                    })?
                }
                _ => bail!("--setting {spec}: '{p}' is not c=X or tr=N"),
            }
        }
        Ok(s)
    }

    fn default_sweep() -> Vec<Self> {
        let mut v = Vec::new();
        for (mode, reuse_primary) in [(Mode::No, false), (Mode::Pr, false), (Mode::Pr, true)] {
            for c in [0.1, 0.01, 1e-3, 1e-4] {
                v.push(Setting {
                    mode,
                    reuse_primary,
                    c,
                    tr: 100,
                });
            }
        }
        // Bidirectional path tracing (§3.4), with and without regeneration, and the
        // wavefront (PR's samples, one kernel per stage).
        for mode in [Mode::BdptNo, Mode::Bdpt, Mode::Wavefront] {
            v.push(Setting {
                mode,
                reuse_primary: false,
                c: pathregen::render::DEFAULT_C,
                tr: 100,
            });
        }
        for reuse_primary in [false, true] {
            for tr in [10, 30, 300] {
                v.push(Setting {
                    mode: Mode::Pr,
                    reuse_primary,
                    c: pathregen::render::DEFAULT_C,
                    tr,
                });
            }
        }
        v
    }
}

/// A measurement of one setting at one budget.
struct Point {
    seconds: f64,
    spp: u32,
    passes: u32,
    metrics: ErrorMetrics,
}

pub fn run(a: StudyArgs) -> Result<i32> {
    // The JSON (and the charts beside it) are written after minutes of renders.
    pathregen::output::check_writable(&a.json)?;
    super::check_seconds("--min-time", a.min_time)?;
    super::check_seconds("--max-time", a.max_time)?;
    if a.max_time < a.min_time {
        bail!(
            "--min-time {} --max-time {}: the longest budget is shorter than the first",
            a.min_time,
            a.max_time
        );
    }
    let settings: Vec<Setting> = if a.settings.is_empty() {
        Setting::default_sweep()
    } else {
        a.settings
            .iter()
            .map(|s| Setting::parse(s))
            .collect::<Result<_>>()?
    };
    let reference = a.reference.load()?;
    let width = a.width.unwrap_or(reference.image.width);
    let height = a.height.unwrap_or(reference.image.height);
    let reference = reference.at_size(width, height).with_context(|| {
        format!(
            "the reference is {}x{}, not {width}x{height} or an integer multiple",
            reference.image.width, reference.image.height
        )
    })?;
    let noise = match &reference.variance {
        Some(v) => (v.iter().flatten().sum::<f64>() / (3 * v.len()).max(1) as f64).sqrt(),
        None => reference.known_mse.sqrt(),
    };

    let scene = load_scene(&a.scene)?;
    let ctx = open_gpu(&a.scene.device)?;
    let renderer = Renderer::new(&ctx, &scene)?;
    eprintln!(
        "study: {} at {width}x{height}, {} settings, budgets {}..{} s, reference noise RMSE {noise:.5}",
        scene.name,
        settings.len(),
        a.min_time,
        a.max_time
    );
    // Pixels that see an emitter: their error is also reported apart.
    let lights: Vec<bool> = renderer
        .primary_aov(&scene.camera, width, height)?
        .iter()
        .map(|h| {
            scene
                .triangles
                .get(h.triangle as usize)
                .is_some_and(|t| scene.materials[t.material as usize].emission.max_element() > 0.0)
        })
        .collect();

    let mut results: Vec<(Setting, u32, Vec<Point>)> = Vec::new();
    for setting in &settings {
        let rs = RenderSettings {
            mode: setting.mode,
            reuse_primary: setting.reuse_primary,
            width,
            height,
            c: setting.c,
            tr: setting.tr,
            seed: a.seed,
            ..Default::default()
        };
        renderer.render(
            &RenderSettings {
                width: 8,
                height: 8,
                ..rs.clone()
            },
            &scene.camera,
            1,
        )?; // pipelines
        let mut session = renderer.session(&rs, &scene.camera)?;
        let lm = session.cut.lm;
        let mut points = Vec::new();
        let mut budget = a.min_time;
        let mut rendering = Duration::ZERO;
        while budget <= a.max_time * (1.0 + 1e-9) {
            while rendering.as_secs_f64() < budget {
                let t = Instant::now();
                session.run_pass(u32::MAX)?;
                rendering += t.elapsed();
            }
            let metrics = measure(&session.image()?, &reference, Some(&lights));
            points.push(Point {
                seconds: rendering.as_secs_f64(),
                spp: session.samples_per_pixel(),
                passes: session.passes(),
                metrics,
            });
            while budget <= rendering.as_secs_f64() {
                budget *= 2.0;
            }
        }
        if let Some(p) = points.last() {
            eprintln!(
                "  {:<26} {:>7.2} s {:>7} spp  RMSE {:.5}  bias {:+.3}%",
                setting.name(),
                p.seconds,
                p.spp,
                p.metrics.rmse,
                100.0 * mean3(p.metrics.bias)
            );
        }
        results.push((setting.clone(), lm, points));
    }

    // The baseline: NO at the default c, else the first setting.
    let baseline = results
        .iter()
        .position(|(s, _, _)| s.mode == Mode::No && s.c == pathregen::render::DEFAULT_C)
        .unwrap_or(0);
    let curve = |pts: &[Point]| -> Vec<(f64, f64)> {
        pts.iter().map(|p| (p.seconds, p.metrics.rmse)).collect()
    };
    let target = results[baseline]
        .2
        .last()
        .map(|p| p.metrics.rmse)
        .unwrap_or(0.0);
    // Time-to-equal-error ratios from RMSE² x time (robust to where a noisy curve
    // crosses the target); the interpolated crossing is reported too.
    let base_k = time_mse_product(&curve(&results[baseline].2));
    let mut doc_settings = Vec::new();
    let mut table = Vec::new();
    for (s, lm, pts) in &results {
        let t = time_to_error(&curve(pts), target);
        let k = time_mse_product(&curve(pts));
        let ratio = match (k, base_k) {
            (Some(k), Some(b)) if b > 0.0 => Some(k / b),
            _ => None,
        };
        table.push((s.name(), t, ratio, pts.last().map(|p| p.metrics.clone())));
        doc_settings.push(json!({
            "name": s.name(), "mode": s.mode_name(), "c": s.c, "tr": s.tr, "lm": lm,
            "seconds_to_target": t, "time_mse_product": k, "time_ratio_to_baseline": ratio,
            "curve": pts.iter().map(|p| json!({
                "seconds": p.seconds, "spp": p.spp, "passes": p.passes, "metrics": p.metrics,
            })).collect::<Vec<Value>>(),
        }));
    }
    let doc = json!({
        "scene": scene.name,
        "device": ctx.info().name,
        "driver": ctx.info().driver,
        "width": width, "height": height, "seed": a.seed,
        "reference": {
            "files": a.reference.names(),
            "noise_rmse": noise,
            "noise_removed": reference.variance.is_some() || reference.known_mse > 0.0,
        },
        "budgets_seconds": [a.min_time, a.max_time],
        "baseline": results[baseline].0.name(),
        "target_rmse": target,
        "settings": doc_settings,
    });
    pathregen::output::write_text(&a.json, &serde_json::to_string_pretty(&doc)?)?;
    eprintln!("wrote {}", a.json.display());
    write_charts(&a.json, &scene.name, &results, &table)?;

    println!(
        "| setting | s to RMSE {target:.4} | time x NO at equal error | final RMSE | final bias | RMSE w/o lights |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, t, ratio, m) in &table {
        let m = m.clone().unwrap_or_default();
        println!(
            "| {name} | {} | {} | {:.5} | {:+.3}% | {:.5} |",
            t.map_or("never".into(), |t| format!("{t:.2}")),
            ratio.map_or("-".into(), |r| format!("{r:.2}")),
            m.rmse,
            100.0 * mean3(m.bias),
            m.rmse_without_lights
        );
    }
    Ok(0)
}

fn mean3(v: [f64; 3]) -> f64 {
    (v[0] + v[1] + v[2]) / 3.0
}

/// `dir/stem.json` -> `dir/stem-<tag>.<ext>`.
fn beside(json: &Path, tag: &str, ext: &str) -> PathBuf {
    let stem = json
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    json.with_file_name(format!("{stem}-{tag}.{ext}"))
}

type Row = (String, Option<f64>, Option<f64>, Option<ErrorMetrics>);

fn write_charts(
    json: &Path,
    scene: &str,
    results: &[(Setting, u32, Vec<Point>)],
    table: &[Row],
) -> Result<()> {
    let error = LineChart {
        title: format!("{scene}: RMSE against the reference vs render time"),
        x_label: "render time (s)".into(),
        y_label: "RMSE (reference noise removed)".into(),
        log_x: true,
        log_y: true,
        series: results
            .iter()
            .enumerate()
            .map(|(i, (s, _, pts))| Series {
                name: s.name(),
                colour: colour(i),
                points: pts.iter().map(|p| (p.seconds, p.metrics.rmse)).collect(),
            })
            .collect(),
    };
    let mut bias = LineChart {
        title: format!("{scene}: mean relative bias at the last budget vs c"),
        x_label: "c (fraction of paths cut at lm)".into(),
        y_label: "bias (mean over RGB, %)".into(),
        log_x: true,
        log_y: false,
        series: Vec::new(),
    };
    for (i, mode) in ["no", "pr", "pr-reuse"].iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = results
            .iter()
            .filter(|(s, _, _)| s.mode_name() == *mode && s.tr == 100)
            .filter_map(|(s, _, p)| p.last().map(|p| (s.c, 100.0 * mean3(p.metrics.bias))))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !pts.is_empty() {
            bias.series.push(Series {
                name: mode.to_string(),
                colour: colour(i),
                points: pts,
            });
        }
    }
    for (chart, tag) in [(&error, "error"), (&bias, "bias-c")] {
        chart.write_svg(&beside(json, tag, "svg"))?;
        chart.write_png(&beside(json, tag, "png"))?;
    }
    let speedup = BarChart {
        title: "time to equal error relative to the baseline (RMSE^2 x time; lower is faster)",
        x_label: "setting (order of the JSON)",
        y_label: "time ratio",
        series: vec![(
            "time ratio",
            [31, 119, 180],
            table.iter().map(|r| r.2.unwrap_or(0.0)).collect(),
        )],
    };
    speedup.write_svg(&beside(json, "speedup", "svg"))?;
    speedup.write_png(&beside(json, "speedup", "png"), 800, 400)?;
    for tag in ["error", "bias-c", "speedup"] {
        eprintln!("wrote {} and .svg", beside(json, tag, "png").display());
    }
    Ok(())
}
