//! Subcommands and their flags.

mod bench;
mod compare;
mod filter;
mod filter_study;
mod info;
mod outputs;
mod presets;
mod profile;
mod render;
mod study;
mod view;

use anyhow::{bail, Context as _, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use glam::Vec3;
use pathregen::gpu::{Context, GpuOptions};
use pathregen::output::{Exposure, MAX_EXPOSURE_STOPS};
use pathregen::scene::{Environment, EnvironmentMap, Framing, Projection, Scene, MAX_COORDINATE};
use std::path::{Path, PathBuf};

/// GPU path tracer with path regeneration (Novák, Havran, Dachsbacher 2010).
///
/// With no subcommand, renders the built-in Cornell box to pathregen.exr and pathregen.png.
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene (the built-in Cornell box when SCENE is omitted).
    Render(Box<render::RenderArgs>),
    /// Benchmark: BVH build, closest-hit Mrays/s, NO vs PR (measured, never asserted).
    Bench(bench::BenchArgs),
    /// Per-bounce subgroup utilization and restarts (the paper's Figures 1 and 2) as JSON + charts.
    Profile(Box<profile::ProfileArgs>),
    /// The paper's Table 1: NO vs PR Mrays/s per scene and darker/brighter variants.
    Table1(profile::Table1Args),
    /// The speed/accuracy trade as curves: error vs time per setting (mode, c, Tr)
    /// against a reference, and the time each setting needs to reach NO's error.
    Study(Box<study::StudyArgs>),
    /// Merge parts rendered with `render --sample-range` into one frame: they must share
    /// scene, settings and resolution and tile one sample range; written atomically.
    Merge(MergeArgs),
    /// What a scene holds (triangles, materials, lights, cameras, bounds, the glTF
    /// features it uses and what is not modelled); opens no device.
    Info(info::InfoArgs),
    /// The progressive render in a window with a fly camera (drag to look, WASD/QE to
    /// move, M integrator, +/- c, F filter, P save, Esc quit); --frames N --screenshot
    /// FILE --exit renders N frames with a fixed camera and saves the last.
    View(Box<view::ViewArgs>),
    /// The joint bilateral filter against a reference: RMSE raw vs filtered at each
    /// spp (all pixels, guide edges, the rest), a sweep of its settings, its GPU time.
    FilterStudy(Box<filter_study::FilterStudyArgs>),
    /// List the Vulkan devices.
    Devices,
    /// Compare an image with a reference (EXR or PNG, the same size or an integer
    /// multiple larger): per-channel bias, RMSE, relative MSE, PSNR; --diff writes a
    /// false-colour difference image.
    Compare(compare::CompareArgs),
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The parts (EXR files written by `render --sample-range A..B`).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged frame (linear EXR).
    #[arg(long, short, default_value = "frame.exr")]
    pub output: PathBuf,
    /// Also write an sRGB PNG (FILE, or the output with .png).
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = BESIDE)]
    pub png: Option<PathBuf>,
}

/// `--png` given without a file: the PNG goes beside the EXR.
const BESIDE: &str = "(beside the output)";

fn merge(a: MergeArgs) -> Result<i32> {
    if outputs::extension(&a.output).as_deref() != Some("exr") {
        bail!(
            "-o {}: the merged frame is a linear EXR: its name must end in .exr",
            a.output.display()
        );
    }
    let png = a.png.map(|png| match png.as_os_str() == BESIDE {
        true => a.output.with_extension("png"),
        false => png,
    });
    if let Some(p) = png
        .as_ref()
        .filter(|p| outputs::extension(p).as_deref() != Some("png"))
    {
        bail!("--png {}: a PNG's name must end in .png", p.display());
    }
    let inputs: Vec<&Path> = a.parts.iter().map(PathBuf::as_path).collect();
    for (flag, p) in std::iter::once(("-o", &a.output)).chain(png.iter().map(|p| ("--png", p))) {
        pathregen::output::check_writable(p)?;
        outputs::check_not_an_input(flag, p, &inputs)?;
    }
    let mut parts = Vec::new();
    for p in &a.parts {
        parts.push((p.clone(), pathregen::part::read_part(p)?));
    }
    let pathregen::part::Merged {
        image,
        samples: (from, to),
        attributes,
    } = pathregen::part::merge(&parts)?;
    image.write_exr_with_metadata(&a.output, &attributes)?;
    let n = parts.len();
    eprintln!(
        "wrote {} ({n} part{}, samples {from}..{to})",
        a.output.display(),
        if n == 1 { "" } else { "s" }
    );
    if let Some(png) = png {
        image.write_png(&png, 0.0)?;
        eprintln!("wrote {}", png.display());
    }
    Ok(0)
}

/// Flags shared by every subcommand that opens a scene on the GPU.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// A .gltf or .glb file; omitted: the built-in Cornell box.
    pub scene: Option<PathBuf>,
    /// Vulkan device: an index or part of its name (see `pathregen devices`).
    #[arg(long)]
    pub device: Option<String>,
    /// A camera of the scene by name or by index among its cameras (see `pathregen
    /// info SCENE`); default: its first. The flags below adjust it.
    #[arg(long, value_name = "NAME|INDEX")]
    pub camera: Option<String>,
    /// Camera position "x,y,z" (overrides the scene's camera; negative numbers are fine:
    /// --camera-pos -17,-11,0).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera_pos: Option<Vec3>,
    /// Camera target "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera_target: Option<Vec3>,
    /// Camera up vector "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera_up: Option<Vec3>,
    /// Vertical field of view in degrees (makes an orthographic camera perspective).
    #[arg(long, allow_hyphen_values = true)]
    pub fov: Option<f32>,
    /// Thin-lens aperture radius (depth of field; regeneration then uses new camera rays).
    #[arg(long, allow_hyphen_values = true)]
    pub aperture: Option<f32>,
    /// Distance to the plane in focus (with --aperture).
    #[arg(long, allow_hyphen_values = true)]
    pub focus_distance: Option<f32>,
    /// Multiply every albedo by this factor (clamped below 1): darker/brighter variants.
    #[arg(long, allow_hyphen_values = true)]
    pub reflectance_scale: Option<f32>,
    /// Let the scene's buffer and image URIs name files outside its folder (absolute
    /// paths, `..`); refused by default.
    #[arg(long)]
    pub allow_external_files: bool,
    /// Light the scene with an equirectangular environment map (linear .exr or .hdr,
    /// +Y up, the image centre along -Z), importance-sampled by next-event estimation.
    #[arg(long, value_name = "FILE.exr|.hdr", conflicts_with = "background")]
    pub env: Option<PathBuf>,
    /// Light the scene with a constant background radiance "R,G,B" (linear, >= 0) seen
    /// by every ray that leaves it.
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub background: Option<Vec3>,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeArg {
    /// Path regeneration: a regeneration dispatch of Tr bounces, then a closing one of lm.
    Pr,
    /// The baseline: one path per sample, cut at lm.
    No,
    /// Bidirectional path tracing with path regeneration (§3.4, docs/bdpt.md).
    Bdpt,
    /// Bidirectional path tracing without regeneration.
    #[value(name = "bdpt-no")]
    BdptNo,
    /// Path tracing as a wavefront of stage kernels with queues (Laine et al. 2013);
    /// regeneration is the queue refill.
    Wavefront,
}

impl From<ModeArg> for pathregen::render::Mode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Pr => pathregen::render::Mode::Pr,
            ModeArg::No => pathregen::render::Mode::No,
            ModeArg::Bdpt => pathregen::render::Mode::Bdpt,
            ModeArg::BdptNo => pathregen::render::Mode::BdptNo,
            ModeArg::Wavefront => pathregen::render::Mode::Wavefront,
        }
    }
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').map(|p| p.trim()).collect();
    if parts.len() != 3 {
        return Err(format!(
            "'{s}' is not three comma-separated numbers \"x,y,z\""
        ));
    }
    let mut v = [0f32; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .parse::<f32>()
            .map_err(|_| format!("'{p}' in '{s}' is not a number"))?;
        if !v[i].is_finite() {
            return Err(format!("'{p}' in '{s}' is not finite"));
        }
    }
    Ok(Vec3::from(v))
}

pub fn run(cli: Cli) -> Result<i32> {
    match cli.command {
        None => render::run(render::RenderArgs::default_render()),
        Some(Command::Render(a)) => render::run(*a),
        Some(Command::Compare(a)) => compare::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Study(a)) => study::run(*a),
        Some(Command::Merge(a)) => merge(a),
        Some(Command::Info(a)) => info::run(a),
        Some(Command::FilterStudy(a)) => filter_study::run(*a),
        Some(Command::Profile(a)) => profile::run_profile(*a),
        Some(Command::Table1(a)) => profile::run_table1(a),
        Some(Command::View(a)) => view::run(*a),
        Some(Command::Devices) => {
            for d in Context::list_devices()? {
                println!("{d}");
            }
            Ok(0)
        }
    }
}

/// Largest albedo channel after `--reflectance-scale` (and Table 1's variants).
pub const MAX_VARIANT_ALBEDO: f32 = 0.99;

/// The error and its causes on one line, "outer: cause: root cause", leaving out a
/// cause whose text the line already holds: library errors such as
/// `SceneError::Io` show their source in their own message and also return it as
/// `source()`, which anyhow's `{:#}` would print twice.
pub fn error_report(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Loads the scene (or the built-in one) and applies the camera and reflectance flags.
pub fn load_scene(args: &SceneArgs) -> Result<Scene> {
    let mut scene = match &args.scene {
        Some(path) => pathregen::scene::load_gltf_with(
            path,
            &pathregen::scene::LoadOptions {
                allow_external_files: args.allow_external_files,
            },
        )?,
        None => pathregen::scene::cornell_box(),
    };
    if let Some(b) = args.background {
        if b.min_element() < 0.0 {
            bail!(
                "--background {},{},{}: radiance must be >= 0",
                b.x,
                b.y,
                b.z
            );
        }
        scene.set_environment(Some(Environment::Constant(b)));
    }
    if let Some(path) = &args.env {
        let map = EnvironmentMap::load(path).context("--env")?;
        scene.set_environment(Some(Environment::Map(map)));
    }
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    for f in &scene.unmodelled.0 {
        if f.contains("(ignored:") {
            // Left out on purpose (e.g. baked occlusion), not missing.
            eprintln!("notice: {}: {f}", scene.name);
        } else {
            eprintln!(
                "warning: {}: {f} is used by the scene but not modelled yet",
                scene.name
            );
        }
    }
    // The notice is moot when the flags place the camera anyway.
    if args.camera_pos.is_none() || args.camera_target.is_none() {
        if let Some(n) = framing_notice(&scene) {
            eprintln!("notice: {n}");
        }
    }
    if let Some(key) = &args.camera {
        let chosen = scene
            .select_camera(key)
            .with_context(|| format!("--camera {key}"))?;
        eprintln!(
            "camera: '{}' ({})",
            chosen.name,
            chosen.camera.projection.name()
        );
    }
    let offset = scene.world_offset.as_vec3();
    // As for a scene's own cameras: coordinates pathregen traces in single precision.
    let traceable = |flag: &str, p: Vec3| -> Result<Vec3> {
        if p.abs().max_element() > MAX_COORDINATE {
            bail!(
                "{flag} {},{},{}: beyond the +-{MAX_COORDINATE:e} pathregen can trace",
                shown(p.x),
                shown(p.y),
                shown(p.z)
            );
        }
        Ok(p)
    };
    if let Some(p) = args.camera_pos {
        scene.camera.position = traceable("--camera-pos", p - offset)?;
    }
    if let Some(t) = args.camera_target {
        scene.camera.target = traceable("--camera-target", t - offset)?;
    }
    if let Some(u) = args.camera_up {
        scene.camera.up = u;
    }
    if let Some(f) = args.fov {
        if !(f > 0.0 && f < 180.0) {
            bail!("--fov {f}: the field of view must lie between 0 and 180 degrees");
        }
        scene.camera.yfov = f.to_radians();
        if scene.camera.projection != Projection::Perspective {
            eprintln!("notice: --fov {f}: the orthographic camera becomes a perspective one");
            scene.camera.projection = Projection::Perspective;
        }
    }
    if let Some(a) = args.aperture {
        // The lens' points are camera ray origins, bounded as the camera's position is.
        if !(0.0..=MAX_COORDINATE).contains(&a) {
            bail!(
                "--aperture {}: must be a radius from 0 to {MAX_COORDINATE:e}",
                shown(a)
            );
        }
        if a > 0.0 && scene.camera.projection != Projection::Perspective {
            bail!("--aperture {a}: a thin lens needs a perspective camera (add --fov DEGREES)");
        }
        scene.camera.aperture_radius = a;
    }
    if let Some(d) = args.focus_distance {
        if d.is_nan() || d <= 0.0 {
            bail!("--focus-distance {d}: must be positive");
        }
        // Farther than any traceable point is in focus at infinity: the lens' rays
        // differ from it by aperture / distance radians. (Past about 1e19 the focus
        // point's squared length overflows single precision.)
        if d > MAX_COORDINATE {
            eprintln!(
                "notice: --focus-distance {}: focused at {MAX_COORDINATE:e}, as far as \
                 pathregen traces (alike to infinity)",
                shown(d)
            );
        }
        scene.camera.focus_distance = d.min(MAX_COORDINATE);
    } else if args.camera_pos.is_some() || args.camera_target.is_some() {
        scene.camera.focus_distance = (scene.camera.target - scene.camera.position)
            .length()
            .max(1e-6);
    }
    if let Some(s) = args.reflectance_scale {
        if !(s >= 0.0 && s.is_finite()) {
            bail!("--reflectance-scale {s}: must be a finite factor >= 0");
        }
        scene.scale_reflectance(s, MAX_VARIANT_ALBEDO);
    }
    Ok(scene)
}

/// Where an automatic camera stands and why (`None` for the scene's own camera).
pub fn framing_notice(scene: &Scene) -> Option<String> {
    let world = |p: glam::Vec3| (p.as_dvec3() + scene.world_offset).as_vec3();
    Some(match scene.framing? {
        Framing::Inside {
            probe,
            front_fraction,
        } => format!(
            "{} has no camera and encloses its middle ({:.0}% of the rays from {} hit a \
             surface's front): camera placed inside at {}, looking towards {} \
             (--camera-pos/--camera-target move it)",
            scene.name,
            front_fraction * 100.0,
            fmt_point(world(probe)),
            fmt_point(world(scene.camera.position)),
            fmt_point(world(scene.camera.target))
        ),
        Framing::Outside {
            front_fraction,
            tested,
        } => format!(
            "{} has no camera{}: framed from outside, at {} looking at the middle of its \
             bounds",
            scene.name,
            if tested {
                format!(
                    " and is not enclosed (at most {:.0}% of the rays from inside it hit a \
                     surface's front)",
                    front_fraction * 100.0
                )
            } else {
                " (too large or empty to test for an enclosure)".to_string()
            },
            fmt_point(world(scene.camera.position))
        ),
    })
}

/// "(x, y, z)" to two decimals.
pub fn fmt_point(p: glam::Vec3) -> String {
    format!("({:.2}, {:.2}, {:.2})", p.x, p.y, p.z)
}

/// A number as a message quotes it: as given, or in exponent form where that would be
/// long (1e300 is not worth three hundred digits).
pub(crate) fn shown<T>(v: T) -> String
where
    T: Copy + Into<f64> + std::fmt::Display + std::fmt::LowerExp,
{
    let x: f64 = v.into();
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A statistic with `decimals` fixed decimals, or five significant digits in exponent
/// form where fixed decimals would be a long number (1e6 and up).
pub(crate) fn fixed(v: f64, decimals: usize) -> String {
    if v.abs() >= 1e6 && v.is_finite() {
        format!("{v:.4e}")
    } else {
        format!("{v:.decimals$}")
    }
}

/// The longest time a flag may ask for (a year): past about 1.8e19 s a time is no
/// `Duration` at all, and no render runs that long.
pub(crate) const MAX_SECONDS: f64 = 365.0 * 24.0 * 3600.0;

/// Checks a number of seconds given to `flag`: positive, finite, at most MAX_SECONDS.
pub(crate) fn check_seconds(flag: &str, seconds: f64) -> Result<()> {
    if !(seconds > 0.0 && seconds <= MAX_SECONDS) {
        bail!(
            "{flag} {}: must be a positive number of seconds, at most {MAX_SECONDS} (a year)",
            shown(seconds)
        );
    }
    Ok(())
}

/// Parses `--exposure` (render, view): `auto`, or stops, finite and within ±100 (2^100
/// already turns any radiance white or black).
pub(crate) fn parse_exposure(s: &str) -> std::result::Result<Exposure, String> {
    if s.eq_ignore_ascii_case("auto") {
        return Ok(Exposure::Auto);
    }
    match s.parse::<f32>() {
        Ok(stops) if (-MAX_EXPOSURE_STOPS..=MAX_EXPOSURE_STOPS).contains(&stops) => {
            Ok(Exposure::Stops(stops))
        }
        _ => Err(format!(
            "--exposure {s}: must be `auto` or a number of stops from -100 to 100"
        )),
    }
}

/// Parses the command line. A negative number after a flag is taken as its value, so
/// that `--seed -1` is refused as a seed rather than read as a flag of its own.
pub fn parse() -> Cli {
    use clap::{CommandFactory, FromArgMatches};
    fn negatives(command: clap::Command) -> clap::Command {
        command
            .mut_args(|a| match a.get_action().takes_values() {
                true => a.allow_negative_numbers(true),
                false => a,
            })
            .mut_subcommands(negatives)
    }
    let matches = negatives(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

pub fn open_gpu(device: &Option<String>) -> Result<Context> {
    open_gpu_with(device, false, None)
}

/// [`open_gpu`], keeping the kernels' driver statistics when `kernel_statistics`, with
/// a watchdog of `timeout_s` seconds a submission when given.
pub fn open_gpu_with(
    device: &Option<String>,
    kernel_statistics: bool,
    timeout_s: Option<f64>,
) -> Result<Context> {
    open_gpu_options(&GpuOptions {
        device: device.clone(),
        validation: None,
        kernel_statistics,
        timeout: timeout_s.map(std::time::Duration::from_secs_f64),
        ..Default::default()
    })
}

/// Opens the device `options` describe and prints what it is.
pub fn open_gpu_options(options: &GpuOptions) -> Result<Context> {
    let ctx = Context::new(options).with_context(|| match &options.device {
        Some(d) => format!("--device {d}: cannot open a Vulkan device"),
        None => "cannot open a Vulkan device".to_string(),
    })?;
    eprintln!("device: {}", ctx.info());
    Ok(ctx)
}
