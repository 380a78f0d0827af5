//! `pathregen bench`: BVH build time, closest-hit throughput for primary and random rays,
//! and NO vs PR at equal spp and at equal time (measured, never asserted).

use super::presets::{self, Preset};
use super::{load_scene, open_gpu, SceneArgs};
use anyhow::Result;
use clap::Args;
use glam::Vec3;
use pathregen::output::Image;
use pathregen::render::layout::Ray;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::SceneBvh;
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
    /// Passes per measured render.
    #[arg(long, default_value_t = 4)]
    pub spp: u32,
    /// Only these scenes, comma-separated (cornell-box, sibenik, sponza-dabrovic,
    /// cornell-box-mcguire); default: all. An unknown or missing scene is an error.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub scenes: Option<Vec<String>>,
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
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

pub fn run(b: BenchArgs) -> Result<i32> {
    let a = &b.common;
    let (shared, presets) = a.resolve()?;
    if let Some(p) = &b.json {
        pathregen::output::check_writable(p)?;
    }
    let ctx = open_gpu(&a.device)?;
    let info = ctx.info().clone();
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
    let mut results = Vec::new();
    let mut lines = Vec::new();
    lines.push(format!(
        "device: {} ({}), subgroup {}; {}x{}",
        info.name, info.driver, info.subgroup_size, a.width, a.height
    ));
    lines.push("| scene | tris | BVH ms | primary Mrays/s | random Mrays/s | NO Mrays/s | PR Mrays/s | PR/NO | NO regen/close ms | PR regen/close ms | equal-time RMSE NO / PR |".into());
    lines.push("|---|---|---|---|---|---|---|---|---|---|---|".into());
    for (preset, sargs) in presets {
        let scene = load_scene(&sargs)?;
        let bvh = SceneBvh::build(&scene);
        let renderer = Renderer::with_bvh(&ctx, &scene, &bvh)?;
        // Primary rays: pixel centres; random rays: uniform origins in the bounds,
        // uniform directions.
        let (w, h) = (a.width, a.height);
        let aspect = w as f32 / h as f32;
        let mut primary = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let sx = 2.0 * (x as f32 + 0.5) / w as f32 - 1.0;
                let sy = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
                let (origin, direction) = scene
                    .camera
                    .ray(aspect, sx, sy)
                    .ok_or_else(|| anyhow::anyhow!("degenerate camera"))?;
                primary.push(Ray {
                    origin: origin.into(),
                    tmin: 0.0,
                    direction: direction.into(),
                    tmax: f32::INFINITY,
                });
            }
        }
        let (lo, hi) = scene.bounds();
        let mut rng = Lcg(1);
        let random: Vec<Ray> = (0..w * h)
            .map(|_| {
                let o = lo + (hi - lo) * Vec3::new(rng.next(), rng.next(), rng.next());
                let z = 2.0 * rng.next() - 1.0;
                let phi = std::f32::consts::TAU * rng.next();
                let s = (1.0 - z * z).max(0.0).sqrt();
                Ray {
                    origin: o.into(),
                    tmin: 0.0,
                    direction: [s * phi.cos(), s * phi.sin(), z],
                    tmax: f32::INFINITY,
                }
            })
            .collect();
        let _ = renderer.trace_rays(&primary[..primary.len().min(4096)], false)?; // warm-up
        let (_, primary_ms) = renderer.trace_rays(&primary, false)?;
        let (_, random_ms) = renderer.trace_rays(&random, false)?;
        let primary_mrays = primary.len() as f64 / (primary_ms * 1e3);
        let random_mrays = random.len() as f64 / (random_ms * 1e3);

        let mut modes = Vec::new();
        for mode in [Mode::No, Mode::Pr] {
            let s = RenderSettings {
                mode,
                width: w,
                height: h,
                ..Default::default()
            };
            renderer.render(&s, &scene.camera, 1)?; // warm-up
            let (_, st) = renderer.render(&s, &scene.camera, a.spp)?;
            modes.push(st);
        }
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
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} | {:.2} | {:.1} / {:.1} | {:.1} / {:.1} | {} |",
            preset.name,
            scene.triangles.len(),
            bvh.stats.build_time.as_secs_f64() * 1e3,
            primary_mrays,
            random_mrays,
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
            })
        };
        results.push(json!({
            "scene": preset.name, "triangles": scene.triangles.len(), "bvh_nodes": bvh.stats.nodes,
            "bvh_build_ms": bvh.stats.build_time.as_secs_f64() * 1e3,
            "primary_rays": primary.len(), "primary_mrays_per_s": primary_mrays,
            "random_rays": random.len(), "random_mrays_per_s": random_mrays,
            "no": mode_json(no), "pr": mode_json(pr), "equal_time": equal_time, "rho_s": renderer.rho_s,
        }));
    }
    let doc = json!({
        "device": info.name, "driver": info.driver, "subgroup_size": info.subgroup_size,
        "width": a.width, "height": a.height, "spp": a.spp, "equal_time_seconds": b.time,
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
