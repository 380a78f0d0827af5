//! `pathregen render`: progressive rendering to EXR and PNG, or a primary-ray AOV.

use super::filter::{Extras, FilterArgs, PreviewArgs};
use super::{load_scene, open_gpu, tagged_path, ModeArg, SceneArgs};
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use pathregen::output::{check_writable, Image};
use pathregen::render::{Mode, PassOutcome, RenderSettings, Renderer, Session};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// Hit distance of the pixel-centre camera ray (0 on a miss).
    Depth,
    /// Shading normal, mapped from [-1,1] to [0,1] in the PNG (raw in the EXR).
    Normal,
    /// Triangle index in scene order, as a false colour in the PNG (raw in the EXR).
    Primid,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalizeArg {
    Pixel,
    Lane,
}

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Integrator: pr (path regeneration) or no (the baseline).
    #[arg(long, value_enum, default_value_t = ModeArg::Pr)]
    pub mode: ModeArg,
    /// Samples per pixel: completed paths per pixel, in every mode [default: 64, or
    /// unlimited with --time].
    #[arg(long, allow_hyphen_values = true)]
    pub spp: Option<u32>,
    /// Render for this many seconds (progressive). With --spp too, stops at whichever
    /// comes first.
    #[arg(long, allow_hyphen_values = true)]
    pub time: Option<f64>,
    /// Stop after this many passes (a pass is one regeneration phase of about Tr
    /// bounces and one closing phase, or one NO batch), for reproducing the paper.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "spp")]
    pub passes: Option<u32>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 256, allow_hyphen_values = true)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 256, allow_hyphen_values = true)]
    pub height: u32,
    /// Linear RGB OpenEXR output.
    #[arg(long, short, default_value = "pathregen.exr")]
    pub output: PathBuf,
    /// Also write an sRGB PNG (default: the output path with .png).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Write no PNG.
    #[arg(long)]
    pub no_png: bool,
    /// PNG exposure in stops (the PNG shows the image times 2^exposure).
    #[arg(long, default_value_t = 0.0)]
    pub exposure: f32,
    /// Fraction of paths accepted to be cut at lm = log_rho_S(c) (§3.3), in (0, 1).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub c: f64,
    /// Bounces of the PR regeneration phase (§3.1): each pass draws about Tr / la
    /// samples per lane from the pool.
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    pub tr: u32,
    /// Seed of the random streams (same seed, same image).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// PR restarts reuse the lane's primary hit (§3.2, the paper's per-lane variant)
    /// instead of starting the next pixel sample; biased (docs/estimator.md).
    #[arg(long)]
    pub reuse_primary: bool,
    /// Accepted for compatibility: PR restarts from new camera rays by default.
    #[arg(long, hide = true, conflicts_with = "reuse_primary")]
    pub regen_camera: bool,
    /// Write the image after N, 2N, 4N, ... samples per pixel as
    /// OUTPUT-<spp>spp.exr (§4).
    #[arg(long)]
    pub snapshot_every: Option<u32>,
    /// Instead of rendering, write a primary-ray AOV.
    #[arg(long, value_enum)]
    pub aov: Option<Aov>,
    /// Pixel normalization under --reuse-primary: pixel (all completed paths are
    /// samples of the pixel) or lane (each lane's mean, weight one); docs/estimator.md.
    #[arg(long, value_enum, default_value_t = NormalizeArg::Pixel)]
    pub normalize: NormalizeArg,
    /// Lane-bounces per dispatch (default by device: 2^24 GPU, 2^18 CPU).
    #[arg(long)]
    pub dispatch_budget: Option<u64>,
    #[command(flatten)]
    pub filter: FilterArgs,
    #[command(flatten)]
    pub preview: PreviewArgs,
}

impl RenderArgs {
    /// `pathregen` with no arguments.
    pub fn default_render() -> Self {
        use clap::Parser;
        #[derive(Parser)]
        struct Wrapper {
            #[command(flatten)]
            args: RenderArgs,
        }
        Wrapper::parse_from(["pathregen"]).args
    }
}

/// Samples per pixel when neither --spp nor --time is given: the default render of the
/// built-in scene then finishes in a few seconds on a 2-core CPU (README).
pub const DEFAULT_SPP: u32 = 64;

pub fn run(a: RenderArgs) -> Result<i32> {
    if a.spp == Some(0) {
        bail!("--spp 0: at least one sample per pixel is needed");
    }
    if a.passes == Some(0) {
        bail!("--passes 0: at least one pass is needed");
    }
    if a.width == 0 || a.height == 0 {
        bail!(
            "--width/--height {}x{}: both must be at least 1",
            a.width,
            a.height
        );
    }
    if let Some(t) = a.time {
        if !(t > 0.0 && t.is_finite()) {
            bail!("--time {t}: must be a positive number of seconds");
        }
    }
    if a.tr == 0 && a.mode == ModeArg::Pr {
        bail!("--tr 0: the regeneration phase needs at least one bounce");
    }
    if a.snapshot_every == Some(0) {
        bail!("--snapshot-every 0: must be at least 1");
    }
    // Reject --c before loading the scene and opening the device (any ρS will do).
    pathregen::render::cut_depth(0.5, a.c).map_err(|e| anyhow::anyhow!("--c {}: {e}", a.c))?;
    let png = if a.no_png {
        None
    } else {
        Some(
            a.png
                .clone()
                .unwrap_or_else(|| a.output.with_extension("png")),
        )
    };
    check_writable(&a.output)?;
    if let Some(p) = &png {
        check_writable(p)?;
    }
    Extras::check(&a.filter, &a.preview, &a.output, png.as_deref())?;

    let scene = load_scene(&a.scene)?;
    eprintln!("{}", scene.summary());
    let ctx = open_gpu(&a.scene.device)?;
    let renderer = Renderer::new(&ctx, &scene)?;
    eprintln!(
        "BVH: {} nodes over {} triangles, built in {:.1} ms",
        renderer.bvh_stats.nodes,
        renderer.bvh_stats.triangles,
        renderer.bvh_stats.build_time.as_secs_f64() * 1e3
    );

    if let Some(aov) = a.aov {
        let hits = renderer.primary_aov(&scene.camera, a.width, a.height)?;
        let (exr_img, png_img) = aov_images(aov, &hits, a.width, a.height);
        exr_img.write_exr(&a.output)?;
        eprintln!("wrote {}", a.output.display());
        if let Some(p) = &png {
            png_img.write_png(p, 0.0)?;
            eprintln!("wrote {}", p.display());
        }
        return Ok(0);
    }

    let settings = RenderSettings {
        mode: a.mode.into(),
        width: a.width,
        height: a.height,
        c: a.c,
        tr: a.tr,
        seed: a.seed,
        reuse_primary: a.reuse_primary,
        profile: false,
        dispatch_budget: a.dispatch_budget,
        normalization: match a.normalize {
            NormalizeArg::Pixel => pathregen::render::Normalization::Pixel,
            NormalizeArg::Lane => pathregen::render::Normalization::Lane,
        },
        first_sample: 0,
    };
    let mut extras = Extras::new(
        &a.filter, &a.preview, &ctx, &renderer, &scene, a.width, a.height, a.exposure,
    )?;
    let mut session = renderer.session(&settings, &scene.camera)?;
    let cut = session.cut.clone();
    let variant = match settings.mode {
        Mode::No => String::new(),
        Mode::Pr if session.reuses_primary_hit() => {
            format!(", Tr {}, restarts reuse the primary hit", settings.tr)
        }
        Mode::Pr => format!(", Tr {}, restarts take the next sample", settings.tr),
    };
    eprintln!(
        "mode {}, rho_S {:.4}, c {}, lm {}{variant}{}",
        settings.mode.name(),
        cut.rho_s,
        cut.c,
        cut.lm,
        cut.note
            .as_ref()
            .map(|n| format!(" ({n})"))
            .unwrap_or_default()
    );
    if scene.lights.is_empty() {
        eprintln!("warning: no emissive triangles: the image will be black");
    }

    // First Ctrl-C: stop at the next dispatch boundary and write what is complete.
    // Second: exit at once (every file is written atomically, so earlier outputs stay
    // whole).
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                eprintln!("\ninterrupted again: exiting without writing");
                std::process::exit(130);
            }
            eprintln!("\ninterrupted: finishing the current dispatch, then writing the image (Ctrl-C again to quit at once)");
        });
    }
    // An explicit --time alone renders until the time is up; --spp alone (or neither)
    // renders exactly that many samples per pixel.
    let target_spp = match (a.spp, a.time, a.passes) {
        (Some(n), _, _) => Some(n),
        (None, None, None) => Some(DEFAULT_SPP),
        _ => None,
    };
    let started = Instant::now();
    let deadline = a.time.map(|t| started + Duration::from_secs_f64(t));
    let bar = progress_bar(target_spp, a.time, a.passes);
    let mut next_snapshot = a.snapshot_every;
    loop {
        let spp = session.samples_per_pixel();
        if target_spp.is_some_and(|n| spp >= n)
            || a.passes.is_some_and(|p| session.passes() >= p)
            || deadline.is_some_and(|d| Instant::now() >= d)
            || interrupted.load(Ordering::SeqCst)
        {
            break;
        }
        // Past the deadline, a pass in flight is dropped, unless it would be the first.
        let has_image = spp > 0;
        let cancel = || {
            interrupted.load(Ordering::SeqCst)
                || (has_image && deadline.is_some_and(|d| Instant::now() >= d))
        };
        let max = extras.max_samples(started, spp, target_spp.map_or(u32::MAX, |n| n - spp));
        let pass_started = Instant::now();
        if session.run_pass_cancellable(max, &cancel)? == PassOutcome::Cancelled {
            break;
        }
        let added = session.samples_per_pixel().saturating_sub(spp);
        extras.after_pass(&session, started, pass_started.elapsed(), added)?;
        update_progress(&bar, &session, target_spp, a.time, a.passes, started);
        if let Some(n) = next_snapshot {
            if session.samples_per_pixel() >= n {
                let img = session.image()?;
                let tag = format!("{}spp", session.samples_per_pixel());
                let path = tagged_path(&a.output, &tag);
                img.write_exr_with_metadata(&path, &metadata(&session, &settings))?;
                eprintln!("wrote {}", path.display());
                if let Some(p) = &png {
                    let p = tagged_path(p, &tag);
                    img.write_png(&p, a.exposure)?;
                    eprintln!("wrote {}", p.display());
                }
                next_snapshot = Some(session.samples_per_pixel().saturating_mul(2));
            }
        }
    }
    bar.finish_and_clear();
    if session.samples_per_pixel() == 0 {
        // Interrupted before the first pass finished: an empty image would replace
        // whatever the output held, so write nothing.
        eprintln!("interrupted before any sample finished: nothing written");
        return Ok(130);
    }
    if interrupted.load(Ordering::SeqCst) {
        eprintln!(
            "writing the image of the {} samples per pixel finished so far",
            session.samples_per_pixel()
        );
    }
    let img = session.image()?;
    img.write_exr_with_metadata(&a.output, &metadata(&session, &settings))?;
    eprintln!("wrote {}", a.output.display());
    if let Some(p) = &png {
        img.write_png(p, a.exposure)?;
        eprintln!("wrote {}", p.display());
    }
    let meta = metadata(&session, &settings);
    extras.write_filtered(&img, &a.output, png.as_deref(), a.exposure, &meta)?;
    print_summary(&session, &settings);
    extras.print_summary(session.stats().wall);
    if interrupted.load(Ordering::SeqCst) {
        eprintln!(
            "interrupted after {} samples per pixel; the image so far was written",
            session.samples_per_pixel()
        );
        return Ok(130);
    }
    Ok(0)
}

/// What a render was: written into the EXR header.
fn metadata(session: &Session, settings: &RenderSettings) -> Vec<(String, String)> {
    let mode = match settings.mode {
        Mode::Pr if session.reuses_primary_hit() => "pr (reuse primary)".to_string(),
        m => m.name().to_string(),
    };
    vec![
        ("pathregen:mode".into(), mode),
        (
            "pathregen:spp".into(),
            session.samples_per_pixel().to_string(),
        ),
        ("pathregen:passes".into(), session.passes().to_string()),
        ("pathregen:tr".into(), settings.tr.to_string()),
        ("pathregen:c".into(), settings.c.to_string()),
        ("pathregen:lm".into(), session.cut.lm.to_string()),
        ("pathregen:seed".into(), settings.seed.to_string()),
        (
            "pathregen:version".into(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ]
}

fn progress_bar(spp: Option<u32>, time: Option<f64>, passes: Option<u32>) -> ProgressBar {
    // Progress runs over whichever limit is set: samples, passes or milliseconds.
    let len = match (spp, passes, time) {
        (Some(n), _, _) => n as u64,
        (None, Some(p), _) => p as u64,
        (None, None, Some(t)) => (t * 1000.0) as u64,
        _ => 0,
    };
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {elapsed_precise} (ETA {eta}) {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn update_progress(
    bar: &ProgressBar,
    session: &Session,
    spp: Option<u32>,
    time: Option<f64>,
    passes: Option<u32>,
    started: Instant,
) {
    let position = match (spp, passes, time) {
        (Some(_), _, _) => session.samples_per_pixel() as u64,
        (None, Some(_), _) => session.passes() as u64,
        _ => started.elapsed().as_millis() as u64,
    };
    bar.set_position(position);
    bar.set_message(format!(
        "{} spp, {} passes, {:.1} Mrays/s",
        session.samples_per_pixel(),
        session.passes(),
        session.stats().mrays_per_s()
    ));
}

fn print_summary(session: &Session, settings: &RenderSettings) {
    let s = session.stats();
    println!("samples per pixel: {}", s.samples_per_pixel);
    println!("passes:            {}", s.passes);
    if settings.mode == Mode::Pr {
        println!("Tr:                {}", settings.tr);
    }
    println!(
        "rays:              {} camera, {} extension, {} shadow ({} total)",
        s.camera_rays,
        s.extension_rays,
        s.shadow_rays,
        s.rays()
    );
    for (name, ms) in &s.gpu_ms {
        println!("gpu ms {name:<12} {ms:.2}");
    }
    println!(
        "dispatches:        {} (longest {:.2} ms)",
        s.dispatches, s.max_dispatch_ms
    );
    println!("Mrays/s:           {:.2}", s.mrays_per_s());
    println!("paths completed:   {}", s.paths_completed);
    println!(
        "mean path length:  {:.3} (la, segments)",
        s.mean_path_length()
    );
    if s.nonfinite_paths > 0 {
        println!("non-finite paths dropped: {}", s.nonfinite_paths);
    }
    println!("wall time:         {:.2} s", s.wall.as_secs_f64());
}

fn aov_images(aov: Aov, hits: &[pathregen::render::layout::Hit], w: u32, h: u32) -> (Image, Image) {
    let mut raw = Image::new(w, h);
    let mut shown = Image::new(w, h);
    let max_t = hits
        .iter()
        .filter(|h| h.triangle != u32::MAX && h.t.is_finite())
        .map(|h| h.t)
        .fold(0f32, f32::max)
        .max(1e-30);
    for (i, hit) in hits.iter().enumerate() {
        let miss = hit.triangle == u32::MAX;
        let (r, s) = match aov {
            Aov::Depth => {
                let t = if miss { 0.0 } else { hit.t };
                ([t; 3], [if miss { 0.0 } else { 1.0 - t / max_t }; 3])
            }
            Aov::Normal => {
                let n = if miss { [0.0; 3] } else { hit.normal };
                (
                    n,
                    if miss {
                        [0.0; 3]
                    } else {
                        n.map(|c| c * 0.5 + 0.5)
                    },
                )
            }
            Aov::Primid => {
                let id = if miss { -1.0 } else { hit.triangle as f32 };
                let hash = (hit.triangle.wrapping_mul(2654435761)) >> 8;
                let col = [
                    (hash & 255) as f32 / 255.0,
                    ((hash >> 8) & 255) as f32 / 255.0,
                    ((hash >> 16) & 255) as f32 / 255.0,
                ];
                ([id; 3], if miss { [0.0; 3] } else { col })
            }
        };
        raw.pixels[i] = r;
        // The PNG writer applies sRGB; AOV colours are meant as display values.
        shown.pixels[i] = s.map(srgb_to_linear);
    }
    (raw, shown)
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
