//! `pathregen render`: progressive rendering to EXR and PNG, or a primary-ray AOV.

use super::filter::{Extras, FilterArgs, PreviewArgs};
use super::outputs::Outputs;
use super::{load_scene, open_gpu_with, ModeArg, SceneArgs};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use pathregen::output::{Exposure, Image};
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
    /// The surface's albedo: base colour x COLOR_0 x base colour texture (linear).
    Albedo,
}

impl Aov {
    /// The name in file names (`NAME.aov-normal.exr`), as on the command line.
    fn name(self) -> &'static str {
        match self {
            Aov::Depth => "depth",
            Aov::Normal => "normal",
            Aov::Primid => "primid",
            Aov::Albedo => "albedo",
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
    /// Integrator: pr (path regeneration), no (the baseline), bdpt (bidirectional with
    /// regeneration), bdpt-no, or wavefront (PR's samples by stage kernels and queues).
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
    /// Render exactly samples A to B-1 of every pixel (A..B) and write a part for
    /// `pathregen merge`: per pixel the mean and the sample count, with the settings.
    #[arg(long, value_parser = parse_sample_range, conflicts_with_all = ["spp", "time", "passes", "reuse_primary", "aov"])]
    pub sample_range: Option<(u32, u32)>,
    /// Render on several Vulkan devices at once: `all`, or a comma-separated list of
    /// indices or name parts (the same one twice opens it twice). Samples are split in
    /// ranges taken dynamically, and the host adds them.
    #[arg(long, conflicts_with_all = ["time", "passes", "reuse_primary", "aov", "snapshot_every"])]
    pub devices: Option<String>,
    /// Debugging device loss with --devices: the first device to render the range
    /// that starts at sample S fails as if lost.
    #[arg(long, hide = true, requires = "devices")]
    pub debug_fail_range: Option<u32>,
    /// The watchdog: fail if one GPU submission runs longer than this many seconds,
    /// naming the dispatch the GPU had reached (its crash marker).
    #[arg(long, value_name = "SECONDS", value_parser = parse_timeout)]
    pub gpu_timeout: Option<f64>,
    /// Debugging the watchdog and crash markers: the first batch's last path-tracing
    /// dispatch stalls until the watchdog fires.
    #[arg(long, hide = true, requires = "gpu_timeout")]
    pub debug_stall: bool,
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
    /// PNG exposure: stops (the PNG shows the image times 2^exposure), or `auto`, which
    /// puts the log-average luminance of the lit pixels at middle grey, for scenes lit in
    /// physical units (a sun of 2 000 lux is white at 0) [default: 0]
    #[arg(long, value_parser = super::parse_exposure, allow_negative_numbers = true)]
    pub exposure: Option<Exposure>,
    /// Fraction of paths accepted to be cut at lm = log_rho_S(c) (§3.3), in (0, 1).
    #[arg(long, default_value_t = pathregen::render::DEFAULT_C, allow_hyphen_values = true)]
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
    /// Instead of rendering, write a primary-ray AOV (exact, so never filtered).
    #[arg(long, value_enum, conflicts_with = "filter")]
    pub aov: Option<Aov>,
    /// Pixel normalization under --reuse-primary: pixel (all completed paths are
    /// samples of the pixel) or lane (each lane's mean, weight one); docs/estimator.md.
    #[arg(long, value_enum, default_value_t = NormalizeArg::Pixel)]
    pub normalize: NormalizeArg,
    /// Lane-bounces per dispatch (default by device: 2^24 GPU, 2^20 CPU).
    #[arg(long)]
    pub dispatch_budget: Option<u64>,
    /// Lanes of one batch of the megakernels (NO, PR, BDPT), every lane starting paths
    /// [default: by mode and device; PR on a GPU measures the lanes it runs at once].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub lanes: Option<u64>,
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

fn parse_sample_range(s: &str) -> Result<(u32, u32), String> {
    pathregen::part::parse_range(s)
        .ok_or_else(|| format!("'{s}' is not a sample range A..B with A < B"))
}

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
        super::check_seconds("--time", t)?;
    }
    if a.tr == 0 && matches!(a.mode, ModeArg::Pr | ModeArg::Bdpt) {
        bail!("--tr 0: the regeneration phase needs at least one bounce");
    }
    if a.snapshot_every == Some(0) {
        bail!("--snapshot-every 0: must be at least 1");
    }
    // Reject --c before loading the scene and opening the device (any ρS will do).
    pathregen::render::cut_depth(0.5, a.c).map_err(|e| anyhow::anyhow!("--c {}: {e}", a.c))?;
    let mut outputs = Outputs::decide(&a.output, a.png.clone(), a.no_png)?;
    if let Some(aov) = a.aov {
        outputs = outputs.for_aov(aov.name());
    }
    outputs.check_writable()?;
    let inputs: Vec<&std::path::Path> = a
        .scene
        .scene
        .iter()
        .chain(&a.scene.env)
        .map(|p| p.as_path())
        .collect();
    for p in outputs.exr.iter().chain(&outputs.png) {
        super::outputs::check_not_an_input("-o", p, &inputs)?;
    }
    if a.sample_range.is_some() && outputs.exr.as_deref() != Some(a.output.as_path()) {
        bail!(
            "--sample-range writes a part, an EXR: -o {} must end in .exr",
            a.output.display()
        );
    }
    Extras::check(
        &a.filter,
        &a.preview,
        outputs.exr.as_deref(),
        outputs.png.as_deref(),
    )?;

    let scene = load_scene(&a.scene)?;
    eprintln!("{}", scene.summary());
    let settings = RenderSettings {
        mode: a.mode.into(),
        width: a.width,
        height: a.height,
        c: a.c,
        tr: a.tr,
        seed: a.seed,
        reuse_primary: a.reuse_primary,
        bdpt_debug: None,
        profile: false,
        profile_cycles: Default::default(),
        dispatch_budget: a.dispatch_budget,
        lanes: a.lanes,
        resident_lanes: None,
        compact_closing: None,
        normalization: match a.normalize {
            NormalizeArg::Pixel => pathregen::render::Normalization::Pixel,
            NormalizeArg::Lane => pathregen::render::Normalization::Lane,
        },
        first_sample: a.sample_range.map_or(0, |r| r.0),
        debug_stall: a.debug_stall,
    };
    if let Some(devices) = &a.devices {
        return run_on_devices(&a, devices, &scene, &settings, &outputs);
    }
    let ctx = open_gpu_with(&a.scene.device, false, a.gpu_timeout)?;
    let renderer = Renderer::new(&ctx, &scene).with_context(|| match &a.scene.scene {
        Some(path) => format!("cannot render {}", path.display()),
        None => "cannot render the built-in scene".to_string(),
    })?;
    let bvh = &renderer.bvh_stats;
    eprintln!(
        "BVH: {} nodes over {} triangles ({} leaf references), {} build in {:.1} ms",
        bvh.nodes,
        bvh.triangles,
        bvh.references,
        bvh.build.name(),
        bvh.build_time.as_secs_f64() * 1e3
    );

    if let Some(aov) = a.aov {
        let hits = renderer.primary_aov(&scene.camera, a.width, a.height)?;
        let (exr_img, png_img) = aov_images(aov, &hits, a.width, a.height);
        outputs.write(&exr_img, &png_img, 0.0)?;
        return Ok(0);
    }

    let exposure = a.exposure.unwrap_or_default();
    let mut extras = Extras::new(
        &a.filter, &a.preview, &ctx, &renderer, &scene, a.width, a.height, exposure,
    )?;
    let mut session = renderer.session(&settings, &scene.camera)?;
    let identity = identity(&scene, &settings);
    let cut = session.cut.clone();
    let variant = match settings.mode {
        Mode::No | Mode::BdptNo => String::new(),
        Mode::Bdpt => format!(", Tr {}, light and eye subpaths regenerated", settings.tr),
        Mode::Pr if session.reuses_primary_hit() => {
            format!(", Tr {}, restarts reuse the primary hit", settings.tr)
        }
        Mode::Pr => format!(", Tr {}, restarts take the next sample", settings.tr),
        Mode::Wavefront => ", stage kernels, ended paths refilled from the pool".into(),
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
    if !scene.has_emitters() {
        eprintln!(
            "warning: no emissive triangles, punctual lights or environment: the image will \
             be black (--background R,G,B or --env FILE light it)"
        );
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
    let target_spp = match (a.spp, a.time, a.passes, a.sample_range) {
        (_, _, _, Some((from, to))) => Some(to - from),
        (Some(n), _, _, _) => Some(n),
        (None, None, None, None) => Some(DEFAULT_SPP),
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
            || (spp > 0 && deadline.is_some_and(|d| Instant::now() >= d))
            || interrupted.load(Ordering::SeqCst)
        {
            break;
        }
        // Past the deadline, a pass in flight is dropped, unless it would be the first:
        // however short a --time, the image has one pass.
        let has_image = spp > 0;
        let cancel = || {
            interrupted.load(Ordering::SeqCst)
                || (has_image && deadline.is_some_and(|d| Instant::now() >= d))
        };
        // Passes end exactly at the spp target, at each snapshot and at each preview.
        let max = target_spp
            .map_or(u32::MAX, |n| n - spp)
            .min(next_snapshot.map_or(u32::MAX, |n| n.saturating_sub(spp).max(1)));
        let max = extras.max_samples(started, spp, max);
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
                let meta = metadata(&session, &identity);
                outputs
                    .tagged(&tag)
                    .write_with(&img, &img, exposure.stops_for(&img), &meta)?;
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
    if a.sample_range.is_some() {
        let (sums, counts) = session.sums()?;
        pathregen::part::write_part(
            &a.output,
            a.width,
            a.height,
            &sums,
            &counts,
            session.sample_range(),
            &metadata(&session, &identity),
        )?;
        let (from, to) = session.sample_range();
        eprintln!("wrote {} (part: samples {from}..{to})", a.output.display());
        print_summary(&session, &settings);
        return Ok(if interrupted.load(Ordering::SeqCst) {
            130
        } else {
            0
        });
    }
    let img = session.image()?;
    let meta = metadata(&session, &identity);
    let stops = exposure.stops_for(&img);
    outputs.write_with(&img, &img, stops, &meta)?;
    extras.write_filtered(
        &img,
        outputs.exr.as_deref(),
        outputs.png.as_deref(),
        stops,
        &meta,
    )?;
    if outputs.png.is_some() {
        tell_exposure(&img, a.exposure, stops);
    }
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

/// `render --devices`: one frame over several devices (`pathregen::render::multi`).
fn run_on_devices(
    a: &RenderArgs,
    devices: &str,
    scene: &pathregen::scene::Scene,
    settings: &RenderSettings,
    outputs: &Outputs,
) -> Result<i32> {
    let selectors: Vec<String> = if devices == "all" {
        (0..pathregen::gpu::Context::list_devices()?.len())
            .map(|i| i.to_string())
            .collect()
    } else {
        devices.split(',').map(|d| d.trim().to_string()).collect()
    };
    if selectors.iter().any(|s| s.is_empty()) {
        bail!("--devices {devices}: an empty device name");
    }
    let fault = a
        .debug_fail_range
        .map(|range_start| pathregen::render::multi::InjectedFault { range_start });
    let spp = match a.sample_range {
        Some((from, to)) => to - from,
        None => a.spp.unwrap_or(DEFAULT_SPP),
    };
    // Ranges small enough that devices of different speeds share the work, large
    // enough to keep each busy: 8 per device.
    let range_len = spp.div_ceil(8 * selectors.len() as u32).max(1);
    eprintln!(
        "rendering {spp} spp on {} devices ({}), ranges of {range_len} samples",
        selectors.len(),
        selectors.join(", ")
    );
    let frame = pathregen::render::multi::render_on_devices(
        &selectors,
        scene,
        &scene.camera,
        settings,
        spp,
        range_len,
        fault,
    )?;
    for d in &frame.devices {
        let rate = if d.seconds > 0.0 {
            d.rays as f64 / d.seconds / 1e6
        } else {
            0.0
        };
        println!(
            "device {} ({}): {} spp in {:.2} s, {:.1} Mrays/s{}",
            d.selector,
            d.name,
            d.samples,
            d.seconds,
            rate,
            d.lost
                .as_ref()
                .map(|l| format!(", lost: {l}; its range was redone on the others"))
                .unwrap_or_default()
        );
    }
    println!("samples per pixel: {spp}");
    println!("wall time:         {:.2} s", frame.wall.as_secs_f64());
    let mut identity = identity(scene, settings);
    identity.push(("pathregen:spp".into(), spp.to_string()));
    identity.push(("pathregen:devices".into(), selectors.join(",")));
    if a.sample_range.is_some() {
        let range = (settings.first_sample, settings.first_sample + spp);
        pathregen::part::write_part(
            &a.output,
            a.width,
            a.height,
            &frame.sums,
            &frame.counts,
            range,
            &identity,
        )?;
        eprintln!(
            "wrote {} (part: samples {}..{})",
            a.output.display(),
            range.0,
            range.1
        );
        return Ok(0);
    }
    let mut img = pathregen::output::Image::new(a.width, a.height);
    for (p, (s, n)) in img
        .pixels
        .iter_mut()
        .zip(frame.sums.iter().zip(&frame.counts))
    {
        if *n > 0.0 {
            *p = s.map(|v| (v / n) as f32);
        }
    }
    let exposure = a.exposure.unwrap_or_default();
    let stops = exposure.stops_for(&img);
    outputs.write_with(&img, &img, stops, &identity)?;
    if outputs.png.is_some() {
        tell_exposure(&img, a.exposure, stops);
    }
    Ok(0)
}

/// Says which exposure `auto` chose, or, at the default exposure, when most lit pixels
/// are brighter than the PNG's white (and what `auto` would give).
fn tell_exposure(img: &Image, asked: Option<Exposure>, stops: f32) {
    match asked {
        Some(Exposure::Auto) => eprintln!("PNG exposure: auto, {stops:+.2} stops"),
        Some(Exposure::Stops(_)) => {}
        None => {
            let clipped = img.clipped_fraction(stops);
            if clipped > 0.5 {
                eprintln!(
                    "notice: {:.0}% of the lit pixels are above white in the PNG at exposure 0; \
                     --exposure auto ({:+.2} stops) would show them",
                    clipped * 100.0,
                    img.auto_exposure()
                );
            }
        }
    }
}

/// What makes renders parts of one frame (`pathregen::part::IDENTITY_KEYS`).
fn identity(scene: &pathregen::scene::Scene, settings: &RenderSettings) -> Vec<(String, String)> {
    let mode = match settings.mode {
        Mode::Pr if settings.reuse_primary => "pr (reuse primary)".to_string(),
        m => m.name().to_string(),
    };
    vec![
        (
            "pathregen:scene".into(),
            format!("{:016x}", scene.content_hash()),
        ),
        ("pathregen:mode".into(), mode),
        ("pathregen:c".into(), settings.c.to_string()),
        ("pathregen:tr".into(), settings.tr.to_string()),
        ("pathregen:seed".into(), settings.seed.to_string()),
        (
            "pathregen:resolution".into(),
            format!("{}x{}", settings.width, settings.height),
        ),
    ]
}

/// What a render was: written into the EXR header.
fn metadata(session: &Session, identity: &[(String, String)]) -> Vec<(String, String)> {
    let mut m = identity.to_vec();
    m.extend([
        (
            "pathregen:spp".to_string(),
            session.samples_per_pixel().to_string(),
        ),
        ("pathregen:passes".to_string(), session.passes().to_string()),
        ("pathregen:lm".to_string(), session.cut.lm.to_string()),
        (
            "pathregen:version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ]);
    m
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
    if settings.mode.regenerates() && !settings.mode.is_wavefront() {
        println!("Tr:                {}", settings.tr);
    }
    if s.waves > 0 {
        let stages: Vec<String> = s
            .stage_utilizations()
            .iter()
            .map(|(name, u)| format!("{name} {:.1}%", 100.0 * u))
            .collect();
        println!(
            "waves:             {} (lanes active: {})",
            s.waves,
            stages.join(", ")
        );
    }
    println!(
        "rays:              {} camera, {} extension, {} shadow ({} total)",
        s.camera_rays,
        s.extension_rays,
        s.shadow_rays,
        s.rays()
    );
    for (name, ms) in s.gpu_ms() {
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
            Aov::Albedo => {
                // Linear colour in both: the PNG writer applies sRGB, as for a render.
                let a = if miss { [0.0; 3] } else { hit.albedo };
                raw.pixels[i] = a;
                shown.pixels[i] = a;
                continue;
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

fn parse_timeout(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= super::MAX_SECONDS => Ok(v),
        _ => Err(format!(
            "'{s}' is not a positive number of seconds, at most {} (a year)",
            super::MAX_SECONDS
        )),
    }
}
