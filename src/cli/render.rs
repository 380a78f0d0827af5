//! `pathregen render`: progressive rendering to EXR and PNG, or a primary-ray AOV.

use super::outputs::Outputs;
use super::{load_scene, open_gpu, ModeArg, SceneArgs};
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use pathregen::output::Image;
use pathregen::render::{Mode, RenderSettings, Renderer};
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

impl Aov {
    /// The name in file names (`NAME.aov-normal.exr`), as on the command line.
    fn name(self) -> &'static str {
        match self {
            Aov::Depth => "depth",
            Aov::Normal => "normal",
            Aov::Primid => "primid",
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalizeArg {
    /// Every completed path is a sample of its pixel (the paper's).
    Pixel,
    /// Each lane contributes the mean of its paths with weight one.
    Lane,
}

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Integrator: pr (path regeneration) or no (the baseline).
    #[arg(long, value_enum, default_value_t = ModeArg::Pr)]
    pub mode: ModeArg,
    /// Samples (passes) per pixel; each pass gives every pixel one lane.
    #[arg(long, default_value_t = 64, allow_hyphen_values = true)]
    pub spp: u32,
    /// Render for this many seconds instead (progressive; --spp then caps the passes).
    #[arg(long, allow_hyphen_values = true)]
    pub time: Option<f64>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 256, allow_hyphen_values = true)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 256, allow_hyphen_values = true)]
    pub height: u32,
    /// Output image; its extension decides the format: NAME.exr is linear OpenEXR, with
    /// an sRGB PNG preview NAME.png beside it unless --no-png; NAME.png is an sRGB PNG
    /// only. With --aov the AOV goes to NAME.aov-KIND.exr (and .png).
    #[arg(long, short, default_value = "pathregen.exr")]
    pub output: PathBuf,
    /// Put the PNG preview of an EXR output at FILE (a .png); --png alone is the default,
    /// the output with .png.
    #[arg(long, value_name = "FILE", num_args = 0..=1)]
    pub png: Option<Option<PathBuf>>,
    /// Write the EXR only, no PNG preview.
    #[arg(long, conflicts_with = "png")]
    pub no_png: bool,
    /// PNG exposure in stops (the PNG shows the image times 2^exposure).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Fraction of paths accepted to be cut at lm = log_rho_S(c) (§3.3), in (0, 1).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub c: f64,
    /// Bounces of the PR regeneration phase.
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    pub tr: u32,
    /// Seed of the random streams (same seed, same image).
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Regenerate paths from new camera rays instead of reusing the primary hit (§3.2).
    #[arg(long)]
    pub regen_camera: bool,
    /// Write the image after N, 2N, 4N, ... passes as NAME-<passes>spp.exr (and .png) (§4).
    #[arg(long)]
    pub snapshot_every: Option<u32>,
    /// Instead of rendering, write a primary-ray AOV.
    #[arg(long, value_enum)]
    pub aov: Option<Aov>,
    /// PR pixel normalization: pixel (all completed paths are samples of the pixel) or
    /// lane (each lane's mean, weight one); see docs/estimator.md.
    #[arg(long, value_enum, default_value_t = NormalizeArg::Pixel)]
    pub normalize: NormalizeArg,
    /// Lane-bounces per dispatch (default by device: 2^24 GPU, 2^18 CPU).
    #[arg(long)]
    pub dispatch_budget: Option<u64>,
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

pub fn run(a: RenderArgs) -> Result<i32> {
    if a.spp == 0 {
        bail!("--spp 0: at least one sample per pixel is needed");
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
    if a.snapshot_every == Some(0) {
        bail!("--snapshot-every 0: must be at least 1");
    }
    // Reject --c before loading the scene and opening the device (any ρS will do).
    pathregen::render::cut_depth(0.5, a.c).map_err(anyhow::Error::msg)?;
    let mut outputs = Outputs::decide(&a.output, a.png.clone(), a.no_png)?;
    if let Some(aov) = a.aov {
        outputs = outputs.for_aov(aov.name());
    }
    outputs.check_writable()?;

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
        outputs.write(&exr_img, &png_img, 0.0)?;
        return Ok(0);
    }

    let settings = RenderSettings {
        mode: a.mode.into(),
        width: a.width,
        height: a.height,
        c: a.c,
        tr: a.tr,
        seed: a.seed,
        regenerate_from_camera: a.regen_camera,
        profile: false,
        dispatch_budget: a.dispatch_budget,
        normalization: match a.normalize {
            NormalizeArg::Pixel => pathregen::render::Normalization::Pixel,
            NormalizeArg::Lane => pathregen::render::Normalization::Lane,
        },
    };
    let mut session = renderer.session(&settings, &scene.camera)?;
    let cut = session.cut.clone();
    eprintln!(
        "mode {}, rho_S {:.4}, c {}, lm {}{}{}",
        settings.mode.name(),
        cut.rho_s,
        cut.c,
        cut.lm,
        if settings.mode == Mode::Pr {
            format!(", Tr {}", settings.tr)
        } else {
            String::new()
        },
        cut.note
            .as_ref()
            .map(|n| format!(" ({n})"))
            .unwrap_or_default()
    );
    if scene.lights.is_empty() {
        eprintln!("warning: no emissive triangles: the image will be black");
    }

    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let deadline = a.time.map(|t| Instant::now() + Duration::from_secs_f64(t));
    let max_passes = a.spp;
    let bar = indicatif::ProgressBar::new(if deadline.is_some() {
        0
    } else {
        max_passes as u64
    });
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} spp {elapsed_precise} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut next_snapshot = a.snapshot_every;
    while session.passes() < max_passes {
        if interrupted.load(Ordering::SeqCst) {
            break;
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        session.run_pass()?;
        bar.set_position(session.passes() as u64);
        bar.set_message(format!("{:.1} Mrays/s", session.stats().mrays_per_s()));
        if let Some(n) = next_snapshot {
            if session.passes() == n {
                let img = session.image()?;
                outputs
                    .tagged(&format!("{n}spp"))
                    .write(&img, &img, a.exposure)?;
                next_snapshot = Some(n.saturating_mul(2));
            }
        }
    }
    bar.finish_and_clear();
    let img = session.image()?;
    outputs.write(&img, &img, a.exposure)?;
    print_summary(&session);
    if interrupted.load(Ordering::SeqCst) {
        eprintln!(
            "interrupted after {} passes; the image so far was written",
            session.passes()
        );
        return Ok(130);
    }
    Ok(0)
}

fn print_summary(session: &pathregen::render::Session) {
    let s = session.stats();
    println!("passes (spp):      {}", s.passes);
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
