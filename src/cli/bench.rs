//! `pathregen bench`: BVH build time, closest-hit throughput for primary and random rays
//! (at least 8M rays a dispatch, repeated: min and median), NO vs PR at equal spp and
//! at equal time, the kernels' register statistics, and a scaling run over generated
//! scenes of 1k to 10M triangles (measured, never asserted); with `--peer driver-rt`,
//! the same primary and random rays traced by the driver's own ray tracing beside ours.

use super::presets::{self, Preset};
use super::{load_scene, open_gpu_options, SceneArgs};
use anyhow::Result;
use clap::{Args, ValueEnum};
use glam::Vec3;
use pathregen::gpu::{Context, GpuOptions, RayTracingSupport};
use pathregen::output::Image;
use pathregen::render::layout::{Hit, Ray};
use pathregen::render::{
    compacts_closing_by_default, HitAgreement, Mode, RenderSettings, Renderer, Repeated,
    Repetition, ResidentLanes, RtPeer, TraceLaunch,
};
use pathregen::scene::{
    BvhBuild, BvhPreset, Lcg, Scene, SceneBvh, ShadingFeatures, MAX_LEAF_TRIANGLES,
};
use serde_json::json;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Flags shared by the benchmark suites (`bench`, `table1`).
#[derive(Args, Debug, Clone)]
pub struct SuiteArgs {
    /// Folder holding scenes/ and reference/ [default: $PATHREGEN_SHARED if set, else
    /// ../shared beside the project, wherever it is run from].
    #[arg(long, value_name = "DIR")]
    pub shared: Option<PathBuf>,
    /// Vulkan device: an index or part of its name.
    #[arg(long)]
    pub device: Option<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 512)]
    pub height: u32,
    /// Passes per measured render [default: 64 on GPUs, 4 on CPU devices]. On an H100, PR
    /// needs some 16M paths (512x512 at 64 spp) before its Mrays/s stops rising; at 4 spp
    /// it showed a third less (docs/results/gpu/h100-wave6).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub spp: Option<u32>,
    /// Seconds of GPU time spent on unmeasured work before each measurement (dispatches
    /// of the same rays, passes of the same render), until the GPU's clocks settle: an
    /// idle H100 runs at 345 MHz and needs some load to return to 1 980 MHz
    /// (docs/results/gpu/h100-wave6). 0 measures cold. [default: 0.3 on GPUs, 0 on CPU
    /// devices, whose clocks need no such time]
    #[arg(long, value_name = "SECONDS", value_parser = parse_warm_up)]
    pub warm_up: Option<f64>,
    /// Only these scenes, comma-separated (cornell-box, sibenik, sponza-dabrovic,
    /// cornell-box-mcguire); default: all. An unknown or missing scene is an error.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub scenes: Option<Vec<String>>,
    /// Lanes of a megakernel batch (NO, PR) [default: by mode and device].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub lanes: Option<u64>,
    /// PR: which lanes of a batch start paths: every lane (off); in the first batch the
    /// lanes the GPU runs at once, and later batches have that many lanes
    /// (first-batch); or in every batch only those (every-batch) [default: first-batch on
    /// a GPU unless --lanes is given, else off].
    #[arg(long, value_enum, value_name = "WHICH")]
    pub resident_lanes: Option<ResidentLanesArg>,
    /// PR: whether the closing phase queues its live paths, compacted, every few
    /// bounces (the same image either way) [default: off: 3-7% slower on an H200].
    #[arg(long, value_name = "ON|OFF", value_parser = parse_on_off)]
    pub compact_closing: Option<bool>,
}

/// `on` or `off`.
fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("'{s}': expected on or off")),
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResidentLanesArg {
    Off,
    FirstBatch,
    EveryBatch,
}

impl SuiteArgs {
    /// The library's setting for `--resident-lanes` (`None`: the default).
    pub fn resident_lanes(&self) -> Option<ResidentLanes> {
        self.resident_lanes.map(|r| match r {
            ResidentLanesArg::Off => ResidentLanes::Off,
            ResidentLanesArg::FirstBatch => ResidentLanes::FirstBatch,
            ResidentLanesArg::EveryBatch => ResidentLanes::EveryBatch,
        })
    }
}

impl SuiteArgs {
    /// The shared folder and the chosen presets with their scene flags; an unknown name
    /// or a missing file is an error, before any device is opened.
    pub fn resolve(&self) -> Result<(PathBuf, Vec<(&'static Preset, SceneArgs)>)> {
        let shared = presets::shared_dir(&self.shared);
        let mut out = Vec::new();
        for p in presets::select(&self.scenes)? {
            out.push((p, p.scene_args(&shared, &self.device)?));
        }
        Ok((shared, out))
    }
}

#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    #[command(flatten)]
    pub common: SuiteArgs,
    /// Seconds per mode for the equal-time comparison.
    #[arg(long, default_value_t = 5.0)]
    pub time: f64,
    /// Write all figures as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Bounces of the PR regeneration phase (§3.1), as `render --tr`.
    #[arg(long, default_value_t = RenderSettings::default().tr,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub tr: u32,
    /// Rays traced by each measured traversal dispatch [default: 2^23 on a GPU, enough
    /// to fill a large one many times over so that launch and tail do not dominate;
    /// 2^20 on a CPU device, whose buffers are smaller].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub rays: Option<u64>,
    /// Measured repetitions of each traversal dispatch (min and median are reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    pub repeats: u64,
    /// Print each kernel's driver statistics (registers, spills, instructions) where the
    /// device offers VK_KHR_pipeline_executable_properties.
    #[arg(long)]
    pub kernel_stats: bool,
    /// Also measure the path tracer built with every shading feature, against the one
    /// specialized to the scene's features.
    #[arg(long)]
    pub all_features: bool,
    /// Instead of the shared scenes: generated scenes of about these many triangles
    /// (the Cornell box filled with spheres), e.g. 1e3,1e4,1e5,1e6,1e7: BVH build time
    /// and memory, random-ray and PR throughput.
    #[arg(long, value_delimiter = ',', value_name = "COUNTS", value_parser = parse_count)]
    pub scaling: Option<Vec<usize>>,
    /// Also trace the same primary and random rays with a peer, in the same process,
    /// and report its Grays/s beside ours: `driver-rt`, the driver's own ray tracing
    /// (VK_KHR_ray_tracing_pipeline over its acceleration structure of the same
    /// triangles). Where the device does not offer it, the bench says so and goes on.
    #[arg(long, value_enum, value_name = "PEER")]
    pub peer: Option<PeerArg>,
    /// Also trace each ray set with persistent threads: this many lanes in all, a lane
    /// taking the next ray inside the traversal loop as soon as its own ends (Aila and
    /// Laine 2009, §4), and report it beside one lane per ray.
    #[arg(long, value_name = "LANES", value_parser = clap::value_parser!(u32).range(1..))]
    pub persistent_lanes: Option<u32>,
    /// Also write each scene's traversal work to DIR/SCENE/: the BVH nodes and triangle
    /// records as the kernels read them, and each ray set with the hits our kernel
    /// found. scripts/gpu/cuda-twin/ traces the same work with a CUDA port of
    /// glsl/bvh.glsl, to time and profile it outside Vulkan.
    #[arg(long, value_name = "DIR")]
    pub export_traversal: Option<PathBuf>,
    /// The BVH builder's quality: auto (the renderer's choice by scene size), medium,
    /// slow (obvhs's slow preset, with large triangles split into several leaf
    /// references first) or very-slow (slow's splits, with reinsertion over every node).
    #[arg(long, value_enum, default_value_t = BvhBuildArg::Auto)]
    pub bvh_build: BvhBuildArg,
    /// The most triangles a BVH leaf holds (1 to 3; the default, 3, is obvhs's largest).
    #[arg(long, value_name = "N", default_value_t = MAX_LEAF_TRIANGLES,
          value_parser = clap::value_parser!(u32).range(1..=MAX_LEAF_TRIANGLES as i64))]
    pub bvh_leaf_triangles: u32,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BvhBuildArg {
    Auto,
    Medium,
    Slow,
    VerySlow,
}

impl BenchArgs {
    fn bvh_build_for(&self, scene: &Scene) -> BvhBuild {
        let preset = match self.bvh_build {
            BvhBuildArg::Auto => BvhBuild::for_triangles(scene.triangles.len()).preset,
            BvhBuildArg::Medium => BvhPreset::Medium,
            BvhBuildArg::Slow => BvhPreset::Slow,
            BvhBuildArg::VerySlow => BvhPreset::VerySlow,
        };
        BvhBuild {
            preset,
            leaf_triangles: self.bvh_leaf_triangles,
        }
    }
}

/// A traversal measured beside ours.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeerArg {
    /// The driver's ray tracing (VK_KHR_acceleration_structure + ray_tracing_pipeline).
    DriverRt,
}

fn parse_count(s: &str) -> Result<usize, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a triangle count (e.g. 1e6 or 250000)"))?;
    if !(1.0..=1e9).contains(&v) {
        return Err(format!("'{s}': a triangle count is between 1 and 1e9"));
    }
    Ok(v.round() as usize)
}

/// Min and median of a list of milliseconds.
fn min_median(ms: &[f64]) -> (f64, f64) {
    let mut v = ms.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let median = if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
    };
    (v[0], median)
}

pub fn parse_warm_up(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (0.0..=60.0).contains(&v) => Ok(v),
        _ => Err(format!("'{s}' is not a number of seconds from 0 to 60")),
    }
}

/// `--rays`' defaults, on a GPU and on a CPU device.
const RAYS: [u64; 2] = [1 << 23, 1 << 20];

/// `--warm-up`'s and `--spp`'s defaults, on a GPU and on a CPU device.
const WARM_UP_S: [f64; 2] = [0.3, 0.0];
const SPP: [u32; 2] = [64, 4];

/// A `--warm-up` flag on `ctx`'s device: its value, else the device's default.
pub fn warm_up_on(ctx: &Context, flag: Option<f64>) -> Duration {
    Duration::from_secs_f64(flag.unwrap_or(WARM_UP_S[ctx.info().is_cpu as usize]))
}

impl SuiteArgs {
    /// `--warm-up` on `ctx`'s device.
    pub fn warm_up(&self, ctx: &Context) -> Duration {
        warm_up_on(ctx, self.warm_up)
    }
    /// `--spp` on `ctx`'s device.
    pub fn spp(&self, ctx: &Context) -> u32 {
        self.spp.unwrap_or(SPP[ctx.info().is_cpu as usize])
    }
}

impl BenchArgs {
    /// Rays of a measured traversal dispatch (`--rays`; `run` sets the device's default).
    fn ray_count(&self) -> usize {
        self.rays.unwrap_or(RAYS[0]) as usize
    }

    /// How each measured dispatch set is repeated on `ctx` (`--repeats`, `--warm-up`).
    fn repetition(&self, ctx: &Context) -> Repetition {
        Repetition {
            measured: self.repeats as usize,
            warm_up: self.common.warm_up(ctx),
        }
    }
}

/// Traversal throughput of `rays`, traced in one dispatch each as `rep` says, and the
/// hits.
fn time_rays(
    renderer: &Renderer,
    rays: &[Ray],
    rep: Repetition,
) -> Result<(serde_json::Value, Vec<Hit>)> {
    time_rays_launched(renderer, rays, rep, TraceLaunch::LanePerRay)
}

/// As [`time_rays`], launched as `launch` says.
fn time_rays_launched(
    renderer: &Renderer,
    rays: &[Ray],
    rep: Repetition,
    launch: TraceLaunch,
) -> Result<(serde_json::Value, Vec<Hit>)> {
    let warm = &rays[..rays.len().min(4096)];
    let _ = renderer.trace_rays_repeated(warm, false, Repetition::cold(1), launch)?; // build the pipeline
    let (hits, times) = renderer.trace_rays_repeated(rays, false, rep, launch)?;
    warn_unsettled(&times);
    Ok((rays_json(rays.len(), &times), hits))
}

/// Says when a warm-up ended before two dispatches agreed: the figures may then be low.
fn warn_unsettled(times: &Repeated) {
    if !times.settled {
        eprintln!(
            "notice: the warm-up's last dispatches still differed by over {}% ({:?} ms); the GPU's clocks may not have settled",
            pathregen::render::repetition::SETTLED * 100.0,
            &times.warm_up_ms[times.warm_up_ms.len().saturating_sub(3)..]
        );
    }
}

/// Min, median and Mrays/s of `rays` traced in each measured dispatch of `times`, and
/// the warm-up before them.
fn rays_json(rays: usize, times: &Repeated) -> serde_json::Value {
    let (min, median) = min_median(&times.ms);
    let mrays = |ms: f64| rays as f64 / (ms * 1e3);
    json!({
        "rays": rays, "ms": times.ms, "min_ms": min, "median_ms": median,
        "mrays_per_s_best": mrays(min), "mrays_per_s_median": mrays(median),
        "warm_up_ms": times.warm_up_ms, "settled": times.settled,
    })
}

/// "best / median" Mrays/s of a [`time_rays`] result.
fn rays_cell(v: &serde_json::Value) -> String {
    format!(
        "{:.1} / {:.1}",
        v["mrays_per_s_best"].as_f64().unwrap_or(0.0),
        v["mrays_per_s_median"].as_f64().unwrap_or(0.0)
    )
}

/// `n` camera rays through jittered points of a `w` x `h` image, pixel after pixel.
fn primary_rays(scene: &Scene, w: u32, h: u32, n: usize) -> Result<Vec<Ray>> {
    let aspect = w as f32 / h as f32;
    let mut rng = Lcg(7);
    let pixels = (w * h) as usize;
    let mut rays = Vec::with_capacity(n);
    for i in 0..n {
        let p = i % pixels;
        let (x, y) = ((p as u32 % w) as f32, (p as u32 / w) as f32);
        let (jx, jy) = if i < pixels {
            (0.5, 0.5)
        } else {
            (rng.next_f32(), rng.next_f32())
        };
        let sx = 2.0 * (x + jx) / w as f32 - 1.0;
        let sy = 1.0 - 2.0 * (y + jy) / h as f32;
        let (origin, direction) = scene
            .camera
            .ray(aspect, sx, sy)
            .ok_or_else(|| anyhow::anyhow!("degenerate camera"))?;
        rays.push(Ray {
            origin: origin.into(),
            tmin: 0.0,
            direction: direction.into(),
            tmax: f32::INFINITY,
        });
    }
    Ok(rays)
}

/// `n` rays from uniform points in the scene's bounds in uniform directions.
fn random_rays(scene: &Scene, n: usize) -> Vec<Ray> {
    let (lo, hi) = scene.bounds();
    let mut rng = Lcg(1);
    (0..n)
        .map(|_| {
            let o = lo + (hi - lo) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let z = 2.0 * rng.next_f32() - 1.0;
            let phi = std::f32::consts::TAU * rng.next_f32();
            let s = (1.0 - z * z).max(0.0).sqrt();
            Ray {
                origin: o.into(),
                tmin: 0.0,
                direction: [s * phi.cos(), s * phi.sin(), z],
                tmax: f32::INFINITY,
            }
        })
        .collect()
}

/// `n` diffuse bounce rays, the set published CWBVH figures measure (Ylitie et al. 2017,
/// after Aila and Laine 2009): from where the primary `rays` hit (`hits`, in turn,
/// skipping misses), cosine-distributed about the geometric normal on the side the
/// camera sees. Origins are lifted off the surface by 1e-5 of the scene's diagonal.
/// Empty when no primary ray hits.
fn diffuse_rays(scene: &Scene, rays: &[Ray], hits: &[Hit], n: usize) -> Vec<Ray> {
    let (lo, hi) = scene.bounds();
    let lift = 1e-5 * (hi - lo).length();
    let surfaces: Vec<(Vec3, Vec3)> = rays
        .iter()
        .zip(hits)
        .filter(|(_, h)| h.triangle != u32::MAX && h.t.is_finite())
        .filter_map(|(r, h)| {
            let d = Vec3::from(r.direction);
            let ng = Vec3::from(h.normal);
            let n = if ng.dot(d) > 0.0 { -ng } else { ng };
            n.is_normalized()
                .then(|| (Vec3::from(r.origin) + h.t * d + lift * n, n))
        })
        .collect();
    if surfaces.is_empty() {
        return Vec::new();
    }
    let mut rng = Lcg(2);
    (0..n)
        .map(|i| {
            let (origin, n) = surfaces[i % surfaces.len()];
            let (t, b) = n.any_orthonormal_pair();
            let (u1, u2) = (rng.next_f32(), rng.next_f32());
            let r = u1.sqrt();
            let phi = std::f32::consts::TAU * u2;
            let d = r * phi.cos() * t + r * phi.sin() * b + (1.0 - u1).max(0.0).sqrt() * n;
            Ray {
                origin: origin.into(),
                tmin: 0.0,
                direction: d.normalize().into(),
                tmax: f32::INFINITY,
            }
        })
        .collect()
}

/// A ray set and the hits our kernel found for it.
type TracedRays = (Vec<Ray>, Vec<Hit>);

/// Writes a scene's traversal work for scripts/gpu/cuda-twin/, each file whole or not at
/// all, all little-endian: `nodes.bin` (obvhs's 80-byte CWBVH nodes), `triangles.bin`
/// (layout::Triangle, BVH order), `order.bin` (the scene triangle at each BVH slot, u32),
/// and per ray set `SET.rays` (layout::Ray) and `SET.hits` (t f32, scene triangle u32
/// or u32::MAX on a miss, as our closest-hit kernel found them).
fn export_traversal(
    dir: &std::path::Path,
    bvh: &SceneBvh,
    sets: &[(&str, &TracedRays)],
) -> Result<()> {
    use pathregen::output::write_file;
    let fail = |e: pathregen::output::OutputError| {
        anyhow::anyhow!("cannot export the traversal work: {e}")
    };
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    write_file(&dir.join("nodes.bin"), bytemuck::cast_slice(bvh.nodes())).map_err(fail)?;
    let triangles = pathregen::render::gpu_triangles(bvh);
    write_file(&dir.join("triangles.bin"), bytemuck::cast_slice(&triangles)).map_err(fail)?;
    write_file(&dir.join("order.bin"), bytemuck::cast_slice(&bvh.order)).map_err(fail)?;
    for (name, (rays, hits)) in sets {
        write_file(
            &dir.join(format!("{name}.rays")),
            bytemuck::cast_slice(rays),
        )
        .map_err(fail)?;
        let compact: Vec<[u32; 2]> = hits.iter().map(|h| [h.t.to_bits(), h.triangle]).collect();
        write_file(
            &dir.join(format!("{name}.hits")),
            bytemuck::cast_slice(&compact),
        )
        .map_err(fail)?;
    }
    println!(
        "exported {} nodes, {} triangles and {} ray sets to {}",
        bvh.nodes().len(),
        triangles.len(),
        sets.len(),
        dir.display()
    );
    Ok(())
}

/// Prints the kernels' driver statistics and returns them as JSON.
fn kernel_stats(scene: &str, renderer: &Renderer) -> Result<serde_json::Value> {
    let mut out = Vec::new();
    let kernels = renderer.kernel_statistics()?;
    if kernels.is_empty() {
        println!("{scene}: the device does not report kernel statistics (no VK_KHR_pipeline_executable_properties)");
    }
    for (kernel, exes) in kernels {
        for e in &exes {
            let stats: Vec<String> = e
                .statistics
                .iter()
                .map(|(n, v, _)| format!("{n} {v}"))
                .collect();
            println!(
                "{scene} {kernel} [{} subgroup {}]: {}",
                e.name,
                e.subgroup_size,
                stats.join(", ")
            );
        }
        out.push(json!({"kernel": kernel, "executables": exes.iter().map(|e| json!({
            "name": e.name, "description": e.description, "subgroup_size": e.subgroup_size,
            "statistics": e.statistics.iter().map(|(n, v, d)| json!({"name": n, "value": v, "description": d})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>()}));
    }
    Ok(json!(out))
}

pub fn run(mut b: BenchArgs) -> Result<i32> {
    super::check_seconds("--time", b.time)?;
    let a = &b.common;
    // The scaling run generates its scenes: it needs none of the shared folder's.
    let (shared, presets) = if b.scaling.is_some() {
        (PathBuf::new(), Vec::new())
    } else {
        a.resolve()?
    };
    if let Some(p) = &b.json {
        pathregen::output::check_writable(p)?;
    }
    let ctx = open_gpu_options(&GpuOptions {
        device: a.device.clone(),
        kernel_statistics: b.kernel_stats,
        ray_tracing: b.peer == Some(PeerArg::DriverRt),
        ..Default::default()
    })?;
    let info = ctx.info().clone();
    b.rays.get_or_insert(RAYS[info.is_cpu as usize]);
    let a = &b.common;
    if let Some(counts) = &b.scaling {
        if b.peer.is_some() || a.scenes.is_some() {
            eprintln!("notice: --peer and --scenes are for the shared scenes, not --scaling");
        }
        return run_scaling(&b, &ctx, counts);
    }
    // The driver-rt peer: said once whether the device offers it; never fails the bench.
    let peer_status = b.peer.map(|_| driver_rt_status(&ctx));
    if let Some(status) = &peer_status {
        eprintln!("{status}");
    }
    let reference_path = shared.join("reference/cornell-box/cornell-box-16k.exr");
    let reference = if presets.iter().any(|(p, _)| p.name == "cornell-box") {
        match Image::read_exr(&reference_path) {
            Ok(r) => Some(r),
            Err(e) => {
                eprintln!("notice: no equal-time comparison on cornell-box: {e}");
                None
            }
        }
    } else {
        None
    };
    let rep = b.repetition(&ctx);
    let spp = a.spp(&ctx);
    let mut results = Vec::new();
    let mut lines = Vec::new();
    let mut peer_rows = Vec::new();
    let mut peer_checks = Vec::new();
    let mut persistent_lines = Vec::new();
    lines.push(format!(
        "device: {} ({}), subgroup {}; {}x{}; scene arrays read as {} buffers",
        info.name,
        info.driver,
        info.subgroup_size,
        a.width,
        a.height,
        if ctx.texel_reads() {
            "texel"
        } else {
            "storage"
        }
    ));
    lines.push(format!(
        "traversal: {} a pass; {} rays a dispatch, {} repeats after {} s of warm-up (Mrays/s at the fastest / the median)",
        if ctx.traversal_if_if() {
            "one triangle test"
        } else {
            "a node's triangle tests"
        },
        b.ray_count(), b.repeats, rep.warm_up.as_secs_f64()
    ));
    lines.push(format!(
        "path tracers: {} spp, Tr = {}, lanes {}, resident lanes: {}",
        spp,
        b.tr,
        a.lanes
            .map_or("by mode and device".to_string(), |l| l.to_string()),
        a.resident_lanes
            .and_then(|r| r.to_possible_value())
            .map_or("by device".to_string(), |v| v.get_name().to_string())
    ));
    lines.push(format!(
        "PR's closing phase compacted: {}",
        match (
            a.compact_closing,
            compacts_closing_by_default(ctx.info().is_cpu)
        ) {
            (Some(true), _) => "on",
            (Some(false), _) => "off",
            (None, true) => "on (the default here)",
            (None, false) => "off (the default here)",
        }
    ));
    lines.push("| scene | tris | shading | BVH build ms | primary Mrays/s | diffuse Mrays/s | random Mrays/s | NO Mrays/s | PR Mrays/s | PR/NO | NO regen/close ms | PR regen/close ms | equal-time RMSE NO / PR |".into());
    lines.push("|---|---|---|---|---|---|---|---|---|---|---|---|---|".into());
    for (preset, sargs) in presets {
        let scene = load_scene(&sargs)?;
        let bvh = SceneBvh::build_with(&scene, b.bvh_build_for(&scene));
        let renderer = Renderer::with_bvh(&ctx, &scene, &bvh)?;
        let (w, h) = (a.width, a.height);
        let n = b.ray_count();
        let peer_on = *ctx.ray_tracing_support() == RayTracingSupport::Enabled;
        // With the peer, each set's rays and our hits are kept for it to trace the same.
        // Persistent threads on the same rays, when asked: (set, ours, persistent).
        let mut persistent = Vec::new();
        // Each entry also counts the records that differ from one lane per ray's.
        let mut persistent_of =
            |name: &str, rays: &[Ray], base: &serde_json::Value, hits: &[Hit]| -> Result<()> {
                if let Some(lanes) = b.persistent_lanes {
                    let launch = TraceLaunch::Persistent { lanes };
                    let (mut v, mine) = time_rays_launched(&renderer, rays, rep, launch)?;
                    let a = HitAgreement::of(hits, &mine);
                    v["against_one_lane_per_ray"] = json!({
                        "rays": a.rays, "hit_miss": a.hit_miss, "both_hit": a.both_hit,
                        "same_triangle": a.same_triangle, "unwritten": a.unwritten,
                    });
                    persistent.push((name.to_string(), base.clone(), v));
                }
                Ok(())
            };
        let rays = primary_rays(&scene, w, h, n)?;
        let (primary, hits) = time_rays(&renderer, &rays, rep)?;
        persistent_of("primary", &rays, &primary, &hits)?;
        let diffuse_set = diffuse_rays(&scene, &rays, &hits, n);
        // The rays and our hits stay for the peer and the export.
        let keep = peer_on || b.export_traversal.is_some();
        let primary_kept = keep.then_some((rays, hits));
        let (diffuse, diffuse_kept) = if diffuse_set.is_empty() {
            (serde_json::Value::Null, None)
        } else {
            let (v, hits) = time_rays(&renderer, &diffuse_set, rep)?;
            persistent_of("diffuse", &diffuse_set, &v, &hits)?;
            (v, keep.then_some((diffuse_set, hits)))
        };
        let rays = random_rays(&scene, n);
        let (random, hits) = time_rays(&renderer, &rays, rep)?;
        persistent_of("random", &rays, &random, &hits)?;
        let random_kept = keep.then_some((rays, hits));
        if let (Some(dir), Some(p), Some(r)) = (&b.export_traversal, &primary_kept, &random_kept) {
            let mut sets = vec![("primary", p)];
            sets.extend(diffuse_kept.as_ref().map(|d| ("diffuse", d)));
            sets.push(("random", r));
            export_traversal(&dir.join(preset.name), &bvh, &sets)?;
        }
        for (set, base, v) in &persistent {
            let agreement = &v["against_one_lane_per_ray"];
            let n = |k: &str| agreement[k].as_u64().unwrap_or(0);
            persistent_lines.push(format!(
                "| {} | {set} | {} | {} | {:.3} | {} | {} |",
                preset.name,
                rays_cell(base),
                rays_cell(v),
                v["mrays_per_s_best"].as_f64().unwrap_or(0.0)
                    / base["mrays_per_s_best"].as_f64().unwrap_or(0.0).max(1e-12),
                n("rays") - n("hit_miss"),
                n("both_hit") - n("same_triangle")
            ));
        }
        let persistent_json: Vec<_> = persistent
            .iter()
            .map(|(set, _, v)| json!({"set": set, "lanes": b.persistent_lanes, "timing": v}))
            .collect();
        let driver_rt = match (&primary_kept, &random_kept) {
            (Some(p), Some(r)) if peer_on => {
                let mut traced = vec![TracedSet {
                    name: "primary",
                    rays: &p.0,
                    hits: &p.1,
                    ours: &primary,
                }];
                if let Some(d) = &diffuse_kept {
                    traced.push(TracedSet {
                        name: "diffuse",
                        rays: &d.0,
                        hits: &d.1,
                        ours: &diffuse,
                    });
                }
                traced.push(TracedSet {
                    name: "random",
                    rays: &r.0,
                    hits: &r.1,
                    ours: &random,
                });
                let result = measure_driver_rt(&ctx, &bvh, &traced, rep);
                let (row, checks, value) =
                    driver_rt_report(preset.name, &scene, renderer.features, result);
                peer_rows.push(row);
                peer_checks.extend(checks);
                // With PATHREGEN_VALIDATION=1, what the layers said of the peer's run.
                let messages = ctx.take_validation_messages();
                if !messages.is_empty() {
                    peer_checks.push(format!(
                        "{} driver-rt: {} validation messages, the first: {}",
                        preset.name,
                        messages.len(),
                        messages
                            .iter()
                            .take(3)
                            .map(|m| m.chars().take(400).collect::<String>())
                            .collect::<Vec<_>>()
                            .join(" || ")
                    ));
                }
                value
            }
            _ => serde_json::Value::Null,
        };
        drop((primary_kept, diffuse_kept, random_kept));
        let stats = if b.kernel_stats {
            kernel_stats(preset.name, &renderer)?
        } else {
            serde_json::Value::Null
        };
        let mut modes = Vec::new();
        for mode in [Mode::No, Mode::Pr] {
            modes.push(measure_mode(
                &b,
                &renderer,
                &scene,
                mode,
                (w, h, spp),
                rep.warm_up,
            )?);
        }
        // The same PR render with every shading feature compiled in.
        let all_features = if b.all_features {
            let all = Renderer::with_features(&ctx, &scene, &bvh, ShadingFeatures::ALL)?;
            let st = measure_mode(&b, &all, &scene, Mode::Pr, (w, h, spp), rep.warm_up)?;
            lines.push(format!(
                "{}: PR {:.2} Mrays/s specialized ({}) vs {:.2} all features",
                preset.name,
                modes[1].mrays_per_s(),
                renderer.features,
                st.mrays_per_s()
            ));
            json!({"pr_mrays_per_s": st.mrays_per_s(), "kernel_statistics": if b.kernel_stats { kernel_stats(&format!("{} (all features)", preset.name), &all)? } else { serde_json::Value::Null }})
        } else {
            serde_json::Value::Null
        };
        // Equal time on the Cornell box at the reference's 256x256: RMSE against it.
        let mut equal_time = Vec::new();
        if preset.name == "cornell-box" {
            if let Some(reference) = &reference {
                for mode in [Mode::No, Mode::Pr] {
                    let s = RenderSettings {
                        mode,
                        width: reference.width,
                        height: reference.height,
                        ..Default::default()
                    };
                    let mut session = renderer.session(&s, &scene.camera)?;
                    let t0 = Instant::now();
                    while t0.elapsed() < Duration::from_secs_f64(b.time) {
                        session.run_pass(u32::MAX)?;
                    }
                    let img = session.image()?;
                    let cmp = img
                        .compare(reference)
                        .ok_or_else(|| anyhow::anyhow!("reference size mismatch"))?;
                    equal_time.push(json!({
                        "mode": mode.name(), "seconds": t0.elapsed().as_secs_f64(), "spp": session.samples_per_pixel(),
                        "rmse": cmp.rmse, "relative_bias": cmp.relative_bias,
                        "mrays_per_s": session.stats().mrays_per_s(),
                    }));
                }
            }
        }
        let (no, pr) = (&modes[0], &modes[1]);
        let rmse_cell = if equal_time.len() == 2 {
            format!(
                "{:.4} ({} spp) / {:.4} ({} spp)",
                equal_time[0]["rmse"].as_f64().unwrap_or(0.0),
                equal_time[0]["spp"],
                equal_time[1]["rmse"].as_f64().unwrap_or(0.0),
                equal_time[1]["spp"]
            )
        } else {
            "-".into()
        };
        lines.push(format!(
            "| {} | {} | {} | {:.1} {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.1} / {:.1} | {:.1} / {:.1} | {} |",
            preset.name,
            scene.triangles.len(),
            renderer.features,
            bvh.stats.build_time.as_secs_f64() * 1e3,
            bvh.stats.build.name(),
            rays_cell(&primary),
            if diffuse.is_null() {
                "-".into()
            } else {
                rays_cell(&diffuse)
            },
            rays_cell(&random),
            no.mrays_per_s(),
            pr.mrays_per_s(),
            pr.mrays_per_s() / no.mrays_per_s().max(1e-12),
            no.ms(pathregen::render::Scope::Regeneration),
            no.ms(pathregen::render::Scope::Closing),
            pr.ms(pathregen::render::Scope::Regeneration),
            pr.ms(pathregen::render::Scope::Closing),
            rmse_cell
        ));
        let mode_json = |st: &pathregen::render::RenderStats| {
            json!({
                "mrays_per_s": st.mrays_per_s(), "rays": {"camera": st.camera_rays, "extension": st.extension_rays, "shadow": st.shadow_rays},
                "gpu_ms": st.gpu_ms().iter().map(|(n, v)| json!({"name": n, "ms": v})).collect::<Vec<_>>(),
                "paths_completed": st.paths_completed, "mean_path_length": st.mean_path_length(),
                "dispatches": st.dispatches, "max_dispatch_ms": st.max_dispatch_ms, "spp": st.passes,
                "resident_lanes": st.resident_lanes,
                "lane_cap": st.lane_cap,
            })
        };
        results.push(json!({
            "scene": preset.name, "triangles": scene.triangles.len(), "bvh_nodes": bvh.stats.nodes, "bvh_depth": bvh.stats.depth, "bvh_stack_entries": bvh.stats.stack_entries,
            "bvh_build_ms": bvh.stats.build_time.as_secs_f64() * 1e3,
            "bvh_build": bvh.stats.build.name(), "bvh_references": bvh.stats.references,
            "shading": renderer.features.to_string(),
            "primary": primary, "diffuse": diffuse, "random": random, "driver_rt": driver_rt,
            "persistent": persistent_json,
            "kernel_statistics": stats, "all_features": all_features,
            "no": mode_json(no), "pr": mode_json(pr), "equal_time": equal_time, "rho_s": renderer.rho_s,
        }));
    }
    if let Some(lanes) = b.persistent_lanes {
        lines.push(String::new());
        lines.push(format!(
            "persistent threads, {lanes} lanes refilled inside the traversal loop, against one lane per ray (Mrays/s best / median):"
        ));
        lines.push("| scene | rays | one lane per ray | persistent | persistent / one lane (best) | hit or miss differs | other triangle |".into());
        lines.push("|---|---|---|---|---|---|---|".into());
        lines.append(&mut persistent_lines);
    }
    if let Some(status) = &peer_status {
        lines.push(String::new());
        lines.push(status.clone());
        if !peer_rows.is_empty() {
            lines.push(
                "| scene | tris | driver BLAS build ms | driver BLAS MiB | primary Grays/s ours | \
                 primary Grays/s driver | primary ours/driver | diffuse Grays/s ours | \
                 diffuse Grays/s driver | diffuse ours/driver | random Grays/s ours | \
                 random Grays/s driver | random ours/driver |"
                    .into(),
            );
            lines.push("|---|---|---|---|---|---|---|---|---|---|---|---|---|".into());
            lines.append(&mut peer_rows);
            lines.push(
                "(Grays/s at the fastest / the median dispatch; ours/driver > 1: ours is faster)"
                    .into(),
            );
            lines.append(&mut peer_checks);
        }
    }
    let doc = json!({
        "device": info.name, "driver": info.driver, "subgroup_size": info.subgroup_size,
        "texel_reads": ctx.texel_reads(), "traversal_if_if": ctx.traversal_if_if(),
        "compact_closing": a.compact_closing.unwrap_or(compacts_closing_by_default(info.is_cpu)),
        "width": a.width, "height": a.height, "spp": spp, "equal_time_seconds": b.time,
        "rays_per_dispatch": b.ray_count(), "repeats": b.repeats, "warm_up_s": rep.warm_up.as_secs_f64(),
        "peer": b.peer.map(|_| json!({
            "name": "driver-rt",
            "offered": *ctx.ray_tracing_support() == RayTracingSupport::Enabled,
            "status": peer_status,
        })),
        "command": std::env::args().collect::<Vec<_>>().join(" "), "scenes": results,
    });
    if let Some(p) = &b.json {
        super::profile::write_json(p, &doc)?;
    }
    for l in lines {
        println!("{l}");
    }
    Ok(0)
}

/// One line saying whether the device offers the driver-rt peer.
fn driver_rt_status(ctx: &Context) -> String {
    let name = &ctx.info().name;
    match ctx.ray_tracing_support() {
        RayTracingSupport::Enabled => format!(
            "driver-rt peer: {name} (VK_KHR_ray_tracing_pipeline over the driver's own \
             acceleration structure of the same triangles, same rays, same timing)"
        ),
        RayTracingSupport::NotOffered { missing } => {
            format!("driver-rt peer: not offered by {name} (missing {missing}); not measured")
        }
        RayTracingSupport::NotRequested => {
            format!("driver-rt peer: not offered by {name} (not requested); not measured")
        }
    }
}

/// The ray sets of the peer's table, in its column order.
const PEER_SETS: [&str; 3] = ["primary", "diffuse", "random"];

/// What the peer measured on one scene: its build, and per ray set (primary, random)
/// our timings, the driver's, and their hits' agreement.
struct DriverRtResult {
    build: pathregen::render::PeerBuild,
    sets: Vec<DriverRtSet>,
}

struct DriverRtSet {
    name: &'static str,
    ours: serde_json::Value,
    driver: serde_json::Value,
    agreement: HitAgreement,
}

/// Our rays of one set, their hits and our timings, for the peer to trace again.
struct TracedSet<'a> {
    name: &'static str,
    rays: &'a [Ray],
    hits: &'a [Hit],
    ours: &'a serde_json::Value,
}

/// The driver-rt peer on one scene: builds the driver's acceleration structure of the
/// BVH's triangles and traces each ray set as `time_rays` does (a warm-up, then
/// `repeats` dispatches of all its rays).
fn measure_driver_rt(
    ctx: &Context,
    bvh: &SceneBvh,
    traced: &[TracedSet<'_>],
    rep: Repetition,
) -> Result<Option<DriverRtResult>> {
    let Some(peer) = RtPeer::new(ctx, bvh)? else {
        return Ok(None);
    };
    let mut sets = Vec::new();
    for t in traced {
        let _ = peer.trace(&t.rays[..t.rays.len().min(4096)], Repetition::cold(1))?; // as time_rays builds the pipeline
        let (hits, times) = peer.trace(t.rays, rep)?;
        warn_unsettled(&times);
        sets.push(DriverRtSet {
            name: t.name,
            ours: t.ours.clone(),
            driver: rays_json(t.rays.len(), &times),
            agreement: HitAgreement::of(t.hits, &hits),
        });
    }
    Ok(Some(DriverRtResult {
        build: peer.build(),
        sets,
    }))
}

/// The peer's table row, its agreement lines and its JSON; a failure is reported in
/// all three, and the bench goes on.
fn driver_rt_report(
    scene_name: &str,
    scene: &Scene,
    features: ShadingFeatures,
    result: Result<Option<DriverRtResult>>,
) -> (String, Vec<String>, serde_json::Value) {
    let tris = scene.triangles.len();
    let failed = |msg: String| {
        (
            format!("| {scene_name} | {tris} | {msg} | | | | | | | | | | |"),
            vec![format!("{scene_name} driver-rt: {msg}")],
            json!({"error": msg}),
        )
    };
    let r = match result {
        Ok(Some(r)) => r,
        Ok(None) => return failed("the context has no driver ray tracing".into()),
        Err(e) => {
            let msg = format!("failed: {e:#}");
            eprintln!("driver-rt peer on {scene_name} {msg}");
            return failed(msg);
        }
    };
    let grays = |v: &serde_json::Value, key: &str| v[key].as_f64().unwrap_or(0.0) * 1e-3;
    let mut row = format!(
        "| {scene_name} | {tris} | {:.2} | {:.1} |",
        r.build.blas_build_ms,
        r.build.blas_bytes as f64 / 1048576.0
    );
    let mut checks = Vec::new();
    let mut sets = serde_json::Map::new();
    for name in PEER_SETS {
        let Some(set) = r.sets.iter().find(|s| s.name == name) else {
            row += " - | - | - |";
            continue;
        };
        let (ours_best, ours_median) = (
            grays(&set.ours, "mrays_per_s_best"),
            grays(&set.ours, "mrays_per_s_median"),
        );
        let (driver_best, driver_median) = (
            grays(&set.driver, "mrays_per_s_best"),
            grays(&set.driver, "mrays_per_s_median"),
        );
        let ratio = |a: f64, b: f64| a / b.max(1e-12);
        row += &format!(
            " {ours_best:.3} / {ours_median:.3} | {driver_best:.3} / {driver_median:.3} | {:.2} / {:.2} |",
            ratio(ours_best, driver_best),
            ratio(ours_median, driver_median)
        );
        let a = &set.agreement;
        checks.push(format!(
            "{scene_name} driver-rt check, {} rays: hit/miss agree on {:.4} % of {} \
             (both hit {}: same triangle {:.4} %, same t {:.4} %){}",
            set.name,
            100.0 * a.hit_miss_fraction(),
            a.rays,
            a.both_hit,
            100.0 * a.same_triangle_fraction(),
            100.0 * a.same_distance_fraction(),
            if a.unwritten > 0 {
                format!("; {} records never written", a.unwritten)
            } else {
                String::new()
            }
        ));
        let mut driver = set.driver.clone();
        driver["grays_per_s_best"] = json!(driver_best);
        driver["grays_per_s_median"] = json!(driver_median);
        sets.insert(
            set.name.to_string(),
            json!({
                "driver": driver,
                "ours_grays_per_s_best": ours_best, "ours_grays_per_s_median": ours_median,
                "ours_over_driver_best": ratio(ours_best, driver_best),
                "ours_over_driver_median": ratio(ours_median, driver_median),
                "agreement": {
                    "rays": a.rays, "hit_miss": a.hit_miss, "both_hit": a.both_hit,
                    "same_triangle": a.same_triangle, "same_distance": a.same_distance,
                    "unwritten": a.unwritten, "hit_miss_fraction": a.hit_miss_fraction(),
                },
            }),
        );
    }
    if features.alpha {
        checks.push(format!(
            "{scene_name} driver-rt: the scene has alpha-tested triangles, which our \
             traversal lets rays pass and the driver's opaque geometry does not: expect \
             disagreement there"
        ));
    }
    let value = json!({
        "triangles": r.build.triangles,
        "blas_build_ms": r.build.blas_build_ms, "tlas_build_ms": r.build.tlas_build_ms,
        "blas_bytes": r.build.blas_bytes, "tlas_bytes": r.build.tlas_bytes,
        "build_flags": "PREFER_FAST_TRACE, no compaction",
        "sets": sets,
    });
    (row, checks, value)
}

/// NO or PR at `spp` after a one-pass warm-up.
fn measure_mode(
    b: &BenchArgs,
    renderer: &Renderer,
    scene: &Scene,
    mode: Mode,
    (w, h, spp): (u32, u32, u32),
    warm_up: Duration,
) -> Result<pathregen::render::RenderStats> {
    let s = RenderSettings {
        mode,
        width: w,
        height: h,
        tr: b.tr,
        lanes: b.common.lanes,
        resident_lanes: b.common.resident_lanes(),
        compact_closing: b.common.compact_closing,
        ..Default::default()
    };
    Ok(renderer.render_warm(&s, &scene.camera, spp, warm_up)?)
}

/// The scaling run: generated scenes of `counts` triangles.
fn run_scaling(b: &BenchArgs, ctx: &pathregen::gpu::Context, counts: &[usize]) -> Result<i32> {
    let a = &b.common;
    let info = ctx.info();
    let (spp, rep) = (a.spp(ctx), b.repetition(ctx));
    let mut lines = vec![
        format!(
            "device: {} ({}); {}x{}, PR {} spp; {} random rays a dispatch, {} repeats after {} s of warm-up",
            info.name, info.driver, a.width, a.height, spp, b.ray_count(), b.repeats, rep.warm_up.as_secs_f64()
        ),
        "| triangles | BVH build s | BVH nodes | GPU scene MiB | random Mrays/s (best / median) | PR Mrays/s | PR Mpaths/s |".into(),
        "|---|---|---|---|---|---|---|".into(),
    ];
    let mut rows = Vec::new();
    for &n in counts {
        let scene = pathregen::scene::sphere_lattice(n);
        let bvh = SceneBvh::build_with(&scene, b.bvh_build_for(&scene));
        let renderer = match Renderer::with_bvh(ctx, &scene, &bvh) {
            Ok(r) => r,
            Err(e) => {
                lines.push(format!(
                    "| {} | {:.2} {} | {} | - | does not fit: {e} | - | - |",
                    scene.triangles.len(),
                    bvh.stats.build_time.as_secs_f64(),
                    bvh.stats.build.name(),
                    bvh.stats.nodes
                ));
                continue;
            }
        };
        if b.kernel_stats && rows.is_empty() {
            kernel_stats(&scene.name, &renderer)?; // the same kernels for every size
        }
        let mib = renderer.scene_bytes() as f64 / 1048576.0;
        let (random, _) = time_rays(&renderer, &random_rays(&scene, b.ray_count()), rep)?;
        let pr = measure_mode(
            b,
            &renderer,
            &scene,
            Mode::Pr,
            (a.width, a.height, spp),
            rep.warm_up,
        )?;
        let mpaths = pr.paths_completed as f64 / (pr.trace_ms() * 1e3).max(1e-12);
        lines.push(format!(
            "| {} | {:.2} {} | {} | {:.1} | {} | {:.1} | {:.2} |",
            scene.triangles.len(),
            bvh.stats.build_time.as_secs_f64(),
            bvh.stats.build.name(),
            bvh.stats.nodes,
            mib,
            rays_cell(&random),
            pr.mrays_per_s(),
            mpaths
        ));
        rows.push(json!({
            "triangles": scene.triangles.len(), "bvh_build_s": bvh.stats.build_time.as_secs_f64(),
            "bvh_nodes": bvh.stats.nodes, "bvh_depth": bvh.stats.depth, "bvh_stack_entries": bvh.stats.stack_entries, "gpu_scene_bytes": renderer.scene_bytes(),
            "random": random, "pr_mrays_per_s": pr.mrays_per_s(), "pr_mpaths_per_s": mpaths,
        }));
    }
    if let Some(p) = &b.json {
        super::profile::write_json(
            p,
            &json!({"device": info.name, "driver": info.driver, "width": a.width, "height": a.height,
                "spp": spp, "rays_per_dispatch": b.ray_count(), "repeats": b.repeats, "warm_up_s": rep.warm_up.as_secs_f64(),
                "command": std::env::args().collect::<Vec<_>>().join(" "), "scaling": rows}),
        )?;
    }
    for l in lines {
        println!("{l}");
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timings(mrays_best: f64, mrays_median: f64) -> serde_json::Value {
        json!({"rays": 1000, "mrays_per_s_best": mrays_best, "mrays_per_s_median": mrays_median})
    }

    #[test]
    fn the_driver_rt_row_puts_ours_beside_the_driver_with_the_ratio() {
        let scene = pathregen::scene::cornell_box();
        let agreement = HitAgreement {
            rays: 1000,
            hit_miss: 999,
            both_hit: 900,
            same_triangle: 899,
            same_distance: 900,
            unwritten: 0,
        };
        let set = |name, ours, driver| DriverRtSet {
            name,
            ours,
            driver,
            agreement,
        };
        let result = DriverRtResult {
            build: pathregen::render::PeerBuild {
                triangles: scene.triangles.len(),
                blas_build_ms: 1.5,
                tlas_build_ms: 0.1,
                blas_bytes: 2 << 20,
                tlas_bytes: 4096,
            },
            sets: vec![
                set("primary", timings(3000.0, 2900.0), timings(1500.0, 1450.0)),
                set("random", timings(1000.0, 900.0), timings(2000.0, 1800.0)),
            ],
        };
        let (row, checks, value) = driver_rt_report(
            "cornell-box",
            &scene,
            ShadingFeatures::of(&scene),
            Ok(Some(result)),
        );
        assert_eq!(row.matches('|').count(), 14, "{row}");
        assert!(row.contains("2.00 / 2.00 | - | - | - | 1.000"), "{row}");
        assert!(
            row.contains("| 3.000 / 2.900 | 1.500 / 1.450 | 2.00 / 2.00 |"),
            "{row}"
        );
        assert!(
            row.contains("| 1.000 / 0.900 | 2.000 / 1.800 | 0.50 / 0.50 |"),
            "{row}"
        );
        assert!(row.contains("| 1.50 | 2.0 |"), "{row}");
        assert_eq!(checks.len(), 2);
        assert!(checks[0].contains("99.9000 % of 1000"), "{}", checks[0]);
        assert_eq!(value["sets"]["random"]["ours_over_driver_best"], 0.5);
        assert_eq!(value["sets"]["primary"]["driver"]["grays_per_s_best"], 1.5);

        let (row, checks, value) = driver_rt_report(
            "cornell-box",
            &scene,
            ShadingFeatures::of(&scene),
            Err(anyhow::anyhow!("vkCreateRayTracingPipelinesKHR failed")),
        );
        assert_eq!(row.matches('|').count(), 14, "{row}");
        assert!(checks[0].contains("failed: vkCreate"), "{checks:?}");
        assert!(value["error"].as_str().unwrap().contains("failed"));
    }

    #[test]
    fn diffuse_rays_leave_the_seen_side_of_each_hit_cosine_distributed() {
        let scene = pathregen::scene::cornell_box();
        let ray = |o: [f32; 3], d: [f32; 3]| Ray {
            origin: o,
            tmin: 0.0,
            direction: d,
            tmax: f32::INFINITY,
        };
        let hit = |t: f32, normal: [f32; 3]| Hit {
            t,
            triangle: 7,
            normal,
            albedo: [0.0; 3],
        };
        // Two hits, one seen from behind its normal, and a miss that must be skipped.
        let rays = [
            ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
            ray([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ];
        let mut miss = hit(f32::INFINITY, [0.0; 3]);
        miss.triangle = u32::MAX;
        let hits = [hit(2.0, [0.0, 0.0, 1.0]), hit(3.0, [1.0, 0.0, 0.0]), miss];
        let n = 20000;
        let out = diffuse_rays(&scene, &rays, &hits, n);
        assert_eq!(out.len(), n);
        let facing = [Vec3::Z, -Vec3::X];
        let mut mean_cos = [0.0f64; 2];
        for (i, r) in out.iter().enumerate() {
            let (o, d) = (Vec3::from(r.origin), Vec3::from(r.direction));
            let k = i % 2;
            let at = [Vec3::new(0.0, 0.0, 3.0), Vec3::new(3.0, 0.0, 0.0)][k];
            assert!((o - at).length() < 1e-3, "{o} not at {at}");
            assert!(((o - at).dot(facing[k])) > 0.0, "origin not lifted");
            assert!((d.length() - 1.0).abs() < 1e-5);
            let c = d.dot(facing[k]);
            assert!(c >= 0.0, "direction {d} below the seen side");
            mean_cos[k] += c as f64 / (n / 2) as f64;
        }
        // E[cos] = 2/3 under a cosine distribution; sd of cos is sqrt(1/18) ~ 0.236.
        let tol = 5.0 * 0.236 / ((n / 2) as f64).sqrt();
        for m in mean_cos {
            assert!((m - 2.0 / 3.0).abs() < tol, "mean cosine {m}");
        }
        assert!(diffuse_rays(&scene, &rays[2..], &hits[2..], 10).is_empty());
    }
}
