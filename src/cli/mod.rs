//! Subcommands and their flags.

mod bench;
mod filter;
mod filter_study;
mod presets;
mod profile;
mod render;
mod study;

use anyhow::{bail, Context as _, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use glam::Vec3;
use pathregen::gpu::{Context, GpuOptions};
use pathregen::scene::Scene;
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
    /// The joint bilateral filter against a reference: RMSE raw vs filtered at each
    /// spp (all pixels, guide edges, the rest), a sweep of its settings, its GPU time.
    FilterStudy(Box<filter_study::FilterStudyArgs>),
    /// List the Vulkan devices.
    Devices,
    /// Compare an EXR with a reference EXR (same size or an integer multiple larger).
    Compare { image: PathBuf, reference: PathBuf },
}

/// Flags shared by every subcommand that opens a scene on the GPU.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// A .gltf or .glb file; omitted: the built-in Cornell box.
    pub scene: Option<PathBuf>,
    /// Vulkan device: an index or part of its name (see `pathregen devices`).
    #[arg(long)]
    pub device: Option<String>,
    /// Camera position "x,y,z" (overrides the scene's camera).
    #[arg(long, value_parser = parse_vec3)]
    pub camera_pos: Option<Vec3>,
    /// Camera target "x,y,z".
    #[arg(long, value_parser = parse_vec3)]
    pub camera_target: Option<Vec3>,
    /// Camera up vector "x,y,z".
    #[arg(long, value_parser = parse_vec3)]
    pub camera_up: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long)]
    pub fov: Option<f32>,
    /// Thin-lens aperture radius (depth of field; regeneration then uses new camera rays).
    #[arg(long)]
    pub aperture: Option<f32>,
    /// Distance to the plane in focus (with --aperture).
    #[arg(long)]
    pub focus_distance: Option<f32>,
    /// Multiply every albedo by this factor (clamped below 1): darker/brighter variants.
    #[arg(long)]
    pub reflectance_scale: Option<f32>,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeArg {
    /// Path regeneration: a regeneration dispatch of Tr bounces, then a closing one of lm.
    Pr,
    /// The baseline: one path per sample, cut at lm.
    No,
}

impl From<ModeArg> for pathregen::render::Mode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Pr => pathregen::render::Mode::Pr,
            ModeArg::No => pathregen::render::Mode::No,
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
        Some(Command::Compare { image, reference }) => {
            let a = pathregen::output::Image::read_exr(&image)?;
            let b = pathregen::output::Image::read_exr(&reference)?;
            let Some(c) = a.compare(&b) else {
                bail!(
                    "{}: {}x{} does not match {}x{} of {} (nor divides it)",
                    image.display(),
                    a.width,
                    a.height,
                    b.width,
                    b.height,
                    reference.display()
                );
            };
            println!(
                "mean           {:.5} {:.5} {:.5}",
                c.mean[0], c.mean[1], c.mean[2]
            );
            println!(
                "reference mean {:.5} {:.5} {:.5}",
                c.reference_mean[0], c.reference_mean[1], c.reference_mean[2]
            );
            println!(
                "relative bias  {:+.3}% {:+.3}% {:+.3}%",
                c.relative_bias[0] * 100.0,
                c.relative_bias[1] * 100.0,
                c.relative_bias[2] * 100.0
            );
            println!("rmse           {:.5}", c.rmse);
            Ok(0)
        }
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Study(a)) => study::run(*a),
        Some(Command::FilterStudy(a)) => filter_study::run(*a),
        Some(Command::Profile(a)) => profile::run_profile(*a),
        Some(Command::Table1(a)) => profile::run_table1(a),
        Some(Command::Devices) => {
            for d in Context::list_devices()? {
                println!("{d}");
            }
            Ok(0)
        }
    }
}

/// Loads the scene (or the built-in one) and applies the camera and reflectance flags.
pub fn load_scene(args: &SceneArgs) -> Result<Scene> {
    let mut scene = match &args.scene {
        Some(path) => pathregen::scene::load_gltf(path)?,
        None => pathregen::scene::cornell_box(),
    };
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    for f in &scene.unmodelled.0 {
        eprintln!(
            "warning: {}: {f} is used by the scene but not modelled yet",
            scene.name
        );
    }
    let offset = scene.world_offset.as_vec3();
    if let Some(p) = args.camera_pos {
        scene.camera.position = p - offset;
    }
    if let Some(t) = args.camera_target {
        scene.camera.target = t - offset;
    }
    if let Some(u) = args.camera_up {
        scene.camera.up = u;
    }
    if let Some(f) = args.fov {
        if !(f > 0.0 && f < 180.0) {
            bail!("--fov {f}: the field of view must lie between 0 and 180 degrees");
        }
        scene.camera.yfov = f.to_radians();
    }
    if let Some(a) = args.aperture {
        if !(a >= 0.0 && a.is_finite()) {
            bail!("--aperture {a}: must be a finite radius >= 0");
        }
        scene.camera.aperture_radius = a;
    }
    if let Some(d) = args.focus_distance {
        if !(d > 0.0 && d.is_finite()) {
            bail!("--focus-distance {d}: must be positive");
        }
        scene.camera.focus_distance = d;
    } else if args.camera_pos.is_some() || args.camera_target.is_some() {
        scene.camera.focus_distance = (scene.camera.target - scene.camera.position)
            .length()
            .max(1e-6);
    }
    if let Some(s) = args.reflectance_scale {
        if !(s >= 0.0 && s.is_finite()) {
            bail!("--reflectance-scale {s}: must be a finite factor >= 0");
        }
        scene.scale_reflectance(s, 0.99);
    }
    Ok(scene)
}

pub fn open_gpu(device: &Option<String>) -> Result<Context> {
    let ctx = Context::new(&GpuOptions {
        device: device.clone(),
        validation: None,
    })
    .context("cannot open a Vulkan device")?;
    eprintln!("device: {}", ctx.info());
    Ok(ctx)
}

/// `out.exr` -> `out-<tag>.exr`.
pub fn tagged_path(path: &Path, tag: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}-{tag}{ext}"))
}
