//! `pathregen profile` (Figures 1 and 2 of the paper: per-bounce subgroup occupancy and
//! restarts per lane) and `pathregen table1` (Table 1: NO vs PR Mrays/s per scene and its
//! darker and brighter variants).

use super::presets;
use super::{load_scene, open_gpu, ModeArg, SceneArgs};
use anyhow::Result;
use clap::Args;
use pathregen::gpu::Context;
use pathregen::output::{check_writable, write_file, BarChart};
use pathregen::render::{
    CycleCounts, CycleProfile, Mode, ProfileData, RenderSettings, RenderStats, Renderer,
};
use pathregen::scene::Scene;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

#[derive(Args, Debug, Clone)]
pub struct ProfileArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Integrator: pr (path regeneration), no (the baseline), bdpt (bidirectional with
    /// regeneration) or bdpt-no (the megakernels: per-bounce counters need them).
    #[arg(long, value_enum, default_value_t = ModeArg::Pr)]
    pub mode: ModeArg,
    /// Image width in pixels.
    #[arg(long, default_value_t = 256)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 256)]
    pub height: u32,
    /// Profiled passes (samples per pixel), after the warm-up.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..))]
    pub spp: u32,
    /// Bounces of the PR regeneration phase (Tr, §3.1).
    #[arg(long, default_value_t = 100)]
    pub tr: u32,
    /// Fraction of paths accepted to be cut at lm = log_rho_S(c) (§3.3), in (0, 1).
    #[arg(long, default_value_t = 0.01)]
    pub c: f64,
    /// JSON output (also the stem of the charts: FILE-fig1.png/.svg, FILE-fig2.png/.svg).
    #[arg(long, default_value = "profile.json")]
    pub json: PathBuf,
    /// Skip the unprofiled run that measures the cost of profiling.
    #[arg(long)]
    pub no_overhead: bool,
    /// Also time the path tracer's megakernels (no, pr) with the subgroup clock: the
    /// shares of their cycles in extension and shadow traversal, shading and the rest
    /// (VK_KHR_shader_clock).
    #[arg(long)]
    pub cycles: bool,
    /// Also count the path tracer's traversal steps: the lanes active per node visit
    /// and per triangle test (VK_KHR_shader_clock). Slows the traversal more than
    /// --cycles does, so that it is best measured apart.
    #[arg(long)]
    pub traversal_steps: bool,
    /// Seconds of GPU time of unmeasured passes before the profiled and the unprofiled
    /// render, as `bench --warm-up` [default: 0.3 on GPUs, 0 on CPU devices].
    #[arg(long, value_name = "SECONDS", value_parser = super::bench::parse_warm_up)]
    pub warm_up: Option<f64>,
    /// Folder of the named scenes (SCENE may be cornell-box, sibenik, sponza-dabrovic or
    /// cornell-box-mcguire, with its benchmark camera) [default: $PATHREGEN_SHARED if
    /// set, else ../shared beside the project].
    #[arg(long, value_name = "DIR")]
    pub shared: Option<PathBuf>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorArg {
    /// Path tracing: NO and PR.
    Pt,
    /// Bidirectional path tracing: BDPT NO and BDPT (PR).
    Bdpt,
}

#[derive(Args, Debug, Clone)]
pub struct Table1Args {
    #[command(flatten)]
    pub common: super::bench::SuiteArgs,
    /// Bounces of the PR regeneration phase (Tr, §3.1).
    #[arg(long, default_value_t = 100)]
    pub tr: u32,
    /// Fraction of paths accepted to be cut at lm = log_rho_S(c) (§3.3), in (0, 1).
    #[arg(long, default_value_t = 0.01)]
    pub c: f64,
    /// PR restarts reuse the primary hit (§3.2, the paper's per-lane variant) instead
    /// of taking the next pixel sample from the pool.
    #[arg(long)]
    pub reuse_primary: bool,
    /// The integrator whose NO and PR variants the rows compare: pt (path tracing) or
    /// bdpt (bidirectional, §3.4: bdpt-no against bdpt).
    #[arg(long, value_enum, default_value_t = IntegratorArg::Pt)]
    pub integrator: IntegratorArg,
    /// Accepted for compatibility: new camera rays are the default.
    #[arg(long, hide = true)]
    pub regen_camera: bool,
    /// Write the table as JSON here.
    #[arg(long, default_value = "table1.json")]
    pub json: PathBuf,
    /// Write the table as Markdown here (also printed).
    #[arg(long, default_value = "table1.md")]
    pub markdown: PathBuf,
}

/// Everything `profile` reports of one run.
#[allow(clippy::too_many_arguments)]
pub fn profile_json(
    ctx: &Context,
    scene: &Scene,
    settings: &RenderSettings,
    spp: u32,
    stats: &RenderStats,
    profile: &ProfileData,
    lm: u32,
    rho_s: f64,
) -> Value {
    let info = ctx.info();
    let bounces: Vec<Value> = profile
        .bounces
        .iter()
        .enumerate()
        .map(|(i, b)| json!({"index": i, "active_lanes": b[0], "total_lanes": b[1], "active_subgroups": b[2]}))
        .collect();
    let active: u64 = profile.bounces.iter().map(|b| b[0]).sum();
    let total: u64 = profile.bounces.iter().map(|b| b[1]).sum();
    let mut v = json!({
        "device": info.name, "driver": info.driver, "subgroup_size": info.subgroup_size,
        "scene": scene.name, "mode": settings.mode.name(), "width": settings.width, "height": settings.height,
        "spp": spp, "rho_s": rho_s, "lm": lm, "tr": settings.tr, "c": settings.c,
        "bounces": bounces,
        "utilization": if total > 0 { active as f64 / total as f64 } else { 0.0 },
        "dispatches": stats.gpu_ms().iter().map(|(n, ms)| json!({"name": n, "gpu_ms": ms})).collect::<Vec<_>>(),
        "rays": {"camera": stats.camera_rays, "extension": stats.extension_rays, "shadow": stats.shadow_rays},
        "mrays_per_s": stats.mrays_per_s(), "paths_completed": stats.paths_completed,
        "mean_path_length": stats.mean_path_length(), "restarts": stats.restarts,
        "longest_dispatch_ms": stats.max_dispatch_ms,
    });
    if settings.mode.regenerates() {
        v["restarts_histogram"] = json!(profile.restarts_histogram);
    }
    if let Some(cycles) = &profile.cycles {
        v["cycles"] = cycle_json(cycles);
    }
    v
}

fn stem_path(json: &Path, suffix: &str) -> PathBuf {
    let stem = json
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "profile".into());
    json.with_file_name(format!("{stem}-{suffix}"))
}

pub fn write_charts(json_path: &Path, profile: &ProfileData, mode: Mode) -> Result<()> {
    let total: Vec<f64> = profile.bounces.iter().map(|b| b[1] as f64).collect();
    let active: Vec<f64> = profile.bounces.iter().map(|b| b[0] as f64).collect();
    let fig1 = BarChart {
        title: &format!(
            "Figure 1: lanes of running subgroups per bounce ({})",
            mode.name()
        ),
        x_label: "bounce",
        y_label: "lanes",
        series: vec![
            ("all lanes", [190, 190, 190], total),
            ("active lanes", [40, 90, 200], active),
        ],
    };
    write_chart(&fig1, json_path, "fig1")?;
    if mode.regenerates() {
        let mut hist: Vec<f64> = profile
            .restarts_histogram
            .iter()
            .map(|&v| v as f64)
            .collect();
        while hist.len() > 1 && hist.last() == Some(&0.0) {
            hist.pop();
        }
        let fig2 = BarChart {
            title: "Figure 2: restarts per lane",
            x_label: "restarts",
            y_label: "lanes",
            series: vec![("lanes", [200, 80, 40], hist)],
        };
        write_chart(&fig2, json_path, "fig2")?;
    }
    Ok(())
}

/// `STEM-NAME.png` and `STEM-NAME.svg`, one "wrote" line each.
fn write_chart(chart: &BarChart, json_path: &Path, name: &str) -> Result<()> {
    let png = stem_path(json_path, &format!("{name}.png"));
    chart.write_png(&png, 800, 400)?;
    eprintln!("wrote {}", png.display());
    let svg = stem_path(json_path, &format!("{name}.svg"));
    chart.write_svg(&svg)?;
    eprintln!("wrote {}", svg.display());
    Ok(())
}

pub fn run_profile(a: ProfileArgs) -> Result<i32> {
    let sargs = presets::resolve_scene(&a.scene, &presets::shared_dir(&a.shared))?;
    check_writable(&a.json)?;
    let scene = load_scene(&sargs)?;
    let ctx = open_gpu(&a.scene.device)?;
    let renderer = Renderer::new(&ctx, &scene)?;
    let settings = RenderSettings {
        mode: a.mode.into(),
        width: a.width,
        height: a.height,
        tr: a.tr,
        c: a.c,
        profile: true,
        profile_cycles: CycleCounts {
            sections: a.cycles,
            steps: a.traversal_steps,
        },
        ..Default::default()
    };
    let warm_up = super::bench::warm_up_on(&ctx, a.warm_up);
    renderer.render_warm(&settings, &scene.camera, 1, warm_up)?; // pipelines, caches, clocks
    let mut session = renderer.session(&settings, &scene.camera)?;
    session.run_until(a.spp)?;
    let profile = session.profile();
    let lm = session.cut.lm;
    let mut doc = profile_json(
        &ctx,
        &scene,
        &settings,
        a.spp,
        session.stats(),
        &profile,
        lm,
        renderer.rho_s,
    );
    if !a.no_overhead {
        let plain = RenderSettings {
            profile: false,
            profile_cycles: CycleCounts::default(),
            ..settings.clone()
        };
        let st = renderer.render_warm(&plain, &scene.camera, a.spp, warm_up)?;
        doc["unprofiled_mrays_per_s"] = json!(st.mrays_per_s());
        doc["profiling_overhead"] =
            json!(st.mrays_per_s() / session.stats().mrays_per_s().max(1e-12) - 1.0);
    }
    write_json(&a.json, &doc)?;
    write_charts(&a.json, &profile, settings.mode)?;
    println!(
        "{} {}: utilization {:.1}%, {:.2} Mrays/s profiled{}, la {:.3}, lm {lm}",
        scene.name,
        settings.mode.name(),
        doc["utilization"].as_f64().unwrap_or(0.0) * 100.0,
        session.stats().mrays_per_s(),
        doc.get("unprofiled_mrays_per_s")
            .and_then(|v| v.as_f64())
            .map(|v| format!(" ({v:.2} unprofiled)"))
            .unwrap_or_default(),
        session.stats().mean_path_length()
    );
    if let Some(cycles) = &profile.cycles {
        println!("{}", cycle_table(cycles, ctx.info().subgroup_size));
    }
    Ok(0)
}

const PHASES: [(&str, Option<usize>); 3] = [
    ("regeneration", Some(0)),
    ("closing", Some(1)),
    ("all", None),
];

/// The cycle profile as JSON: each phase's counters, shares and traversal widths.
fn cycle_json(cycles: &CycleProfile) -> Value {
    use pathregen::render::shared::profile_cycles as c;
    let mut v = json!({});
    for (name, phase) in PHASES {
        let s = cycles.shares(phase);
        let (node, triangle) = cycles.traversal_widths(phase);
        if s.is_none() && node.is_none() {
            continue;
        }
        let n = |k| cycles.counter(phase, k);
        let s = s.map(|s| json!({"extension": s.extension, "shadow": s.shadow, "shading": s.shading, "restart": s.restart, "other": s.other}));
        v[name] = json!({
            "dispatch_cycles": n(c::DISPATCH), "vertex_cycles": n(c::VERTEX),
            "extension_cycles": n(c::EXTENSION), "shadow_cycles": n(c::SHADOW), "restart_cycles": n(c::RESTART),
            "node_steps": n(c::NODE_STEPS), "node_lanes": n(c::NODE_LANES),
            "triangle_steps": n(c::TRIANGLE_STEPS), "triangle_lanes": n(c::TRIANGLE_LANES),
            "dropped_readings": n(c::DROPPED_READINGS),
            "shares": s,
            "node_visit_lanes": node, "triangle_test_lanes": triangle,
        });
    }
    v
}

/// The cycle profile as a Markdown table, a row per phase that ran.
fn cycle_table(cycles: &CycleProfile, subgroup: u32) -> String {
    let pct = |x: f64| format!("{:.1}%", 100.0 * x);
    let width = |w: Option<f64>| w.map_or("-".into(), |w| format!("{w:.1} of {subgroup}"));
    let mut out = vec![
        "cycle profile: shares of each phase's dispatch cycles (subgroup clock), lanes active per traversal step:".to_string(),
        "| phase | extension traversal | shadow traversal | shading | restarts | other | lanes a node visit | lanes a triangle test |".into(),
        "|---|---|---|---|---|---|---|---|".into(),
    ];
    for (name, phase) in PHASES {
        let shares = cycles.shares(phase);
        let (node, triangle) = cycles.traversal_widths(phase);
        if shares.is_none() && node.is_none() {
            continue;
        }
        let cells = match shares {
            Some(s) => [s.extension, s.shadow, s.shading, s.restart, s.other].map(pct),
            None => ["-"; 5].map(String::from),
        };
        out.push(format!(
            "| {name} | {} | {} | {} |",
            cells.join(" | "),
            width(node),
            width(triangle)
        ));
    }
    let dropped = cycles.dropped_readings();
    if dropped > 0 {
        out.push(format!(
            "note: {dropped} timed sections left out: the subgroup clock went backwards or jumped \
             by 2^30 cycles or more within them"
        ));
    }
    out.join("\n")
}

/// Writes `v` as pretty JSON, whole or not at all, and says so.
pub fn write_json(path: &Path, v: &Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v)? + "\n";
    write_file(path, text.as_bytes())?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Reflectance factor of a variant: darker halves every albedo (ρS about 0.5x), brighter
/// scales ρS to about 0.8 (or half-way to 1 if it is already above 0.8).
fn variant_factor(variant: &str, rho_s: f64) -> f32 {
    match variant {
        "darker" => 0.5,
        "brighter" => {
            let target = if rho_s < 0.78 {
                0.8
            } else {
                (rho_s + 1.0) / 2.0
            };
            (target / rho_s.max(1e-6)) as f32
        }
        _ => 1.0,
    }
}

pub fn run_table1(t: Table1Args) -> Result<i32> {
    let a = &t.common;
    let (_, presets) = a.resolve()?;
    check_writable(&t.json)?;
    check_writable(&t.markdown)?;
    let ctx = open_gpu(&a.device)?;
    let info = ctx.info().clone();
    let (spp, warm_up) = (a.spp(&ctx), a.warm_up(&ctx));
    let bdpt = t.integrator == IntegratorArg::Bdpt;
    let modes = if bdpt {
        [Mode::BdptNo, Mode::Bdpt]
    } else {
        [Mode::No, Mode::Pr]
    };
    let mut rows = Vec::new();
    let mut md = vec![
        format!(
            "Table 1{} on {} ({}), subgroup size {}, {}x{}, {} spp per mode after {} s of warm-up, c = {}, Tr = {}, PR regenerates from {}",
            if bdpt { " (BDPT: NO = bdpt-no, PR = bdpt)" } else { "" },
            info.name,
            info.driver,
            info.subgroup_size,
            a.width,
            a.height,
            spp,
            warm_up.as_secs_f64(),
            t.c,
            t.tr,
            if t.reuse_primary { "the cached primary hit" } else { "new camera rays (the sample pool)" }
        ),
        String::new(),
        "| scene | variant | rho_S | la (NO) | la (PR) | lm | NO Mrays/s | PR Mrays/s | S = PR/NO | NO util. | PR util. | PR regen. util. | NO ms/spp | PR ms/spp |".into(),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|".into(),
    ];
    if !bdpt {
        // The wavefront (Laine et al. 2013) beside them: the same samples as PR.
        md[2].push_str(
            " wavefront Mrays/s | WF/PR | WF util. (extend, shade, shadow, refill) | WF ms/spp |",
        );
        md[3].push_str("---|---|---|---|");
    }
    for (preset, sargs) in presets {
        let base = load_scene(&sargs)?;
        let rho_base = base.mean_reflectance();
        for variant in ["darker", "scene", "brighter"] {
            // The variants scale the loaded scene: loading it again would repeat its
            // warnings.
            let mut scene = base.clone();
            if variant != "scene" {
                scene.scale_reflectance(
                    variant_factor(variant, rho_base),
                    super::MAX_VARIANT_ALBEDO,
                );
            }
            let renderer = Renderer::new(&ctx, &scene)?;
            let mut per_mode = Vec::new();
            for mode in modes {
                let settings = RenderSettings {
                    mode,
                    width: a.width,
                    height: a.height,
                    tr: t.tr,
                    c: t.c,
                    reuse_primary: t.reuse_primary && !bdpt,
                    lanes: a.lanes,
                    resident_lanes: a.resident_lanes(),
                    compact_closing: a.compact_closing,
                    ..Default::default()
                };
                // Unprofiled for the throughput (after the warm-up), profiled (one
                // pass) for utilization.
                let st = renderer.render_warm(&settings, &scene.camera, spp, warm_up)?;
                let prof_settings = RenderSettings {
                    profile: true,
                    ..settings.clone()
                };
                let mut ps = renderer.session(&prof_settings, &scene.camera)?;
                ps.run_pass(spp)?;
                let p = ps.profile();
                per_mode.push((st, p.utilization(), p.regeneration_utilization(), ps.cut.lm));
            }
            let (no, no_util, _, lm) = &per_mode[0];
            let (pr, pr_util, pr_regen_util, _) = &per_mode[1];
            let regen_cell =
                pr_regen_util.map_or("-".to_string(), |u| format!("{:.1}%", u * 100.0));
            let s = pr.mrays_per_s() / no.mrays_per_s().max(1e-12);
            let wavefront = if bdpt {
                None
            } else {
                let settings = RenderSettings {
                    mode: Mode::Wavefront,
                    width: a.width,
                    height: a.height,
                    c: t.c,
                    ..Default::default()
                };
                Some(renderer.render_warm(&settings, &scene.camera, spp, warm_up)?)
            };
            let wf_cells = wavefront.as_ref().map_or(String::new(), |wf| {
                let stages: Vec<String> = wf
                    .stage_utilizations()
                    .iter()
                    .filter(|(name, _)| *name != "generate")
                    .map(|(_, u)| format!("{:.1}%", 100.0 * u))
                    .collect();
                format!(
                    " {:.2} | {:.2} | {} | {:.1} |",
                    wf.mrays_per_s(),
                    wf.mrays_per_s() / pr.mrays_per_s().max(1e-12),
                    stages.join(", "),
                    wf.trace_ms() / spp as f64
                )
            });
            md.push(format!(
                "| {} | {} | {:.3} | {:.2} | {:.2} | {} | {:.2} | {:.2} | {:.2} | {:.0}% | {:.0}% | {} | {:.1} | {:.1} |{wf_cells}",
                preset.name,
                variant,
                renderer.rho_s,
                no.mean_path_length(),
                pr.mean_path_length(),
                lm,
                no.mrays_per_s(),
                pr.mrays_per_s(),
                s,
                no_util * 100.0,
                pr_util * 100.0,
                regen_cell,
                no.trace_ms() / spp as f64,
                pr.trace_ms() / spp as f64,
            ));
            rows.push(json!({
                "scene": preset.name, "variant": variant, "reflectance_scale": variant_factor(variant, rho_base),
                "rho_s": renderer.rho_s, "lm": lm, "la_no": no.mean_path_length(), "la_pr": pr.mean_path_length(),
                "no": {"mrays_per_s": no.mrays_per_s(), "rays": no.rays(), "shadow_rays": no.shadow_rays, "gpu_ms": no.trace_ms(), "paths": no.paths_completed, "utilization": no_util},
                "pr": {"mrays_per_s": pr.mrays_per_s(), "rays": pr.rays(), "shadow_rays": pr.shadow_rays, "gpu_ms": pr.trace_ms(), "paths": pr.paths_completed, "utilization": pr_util, "regeneration_utilization": pr_regen_util},
                "speedup": s,
                "wavefront": wavefront.as_ref().map(|wf| json!({
                    "mrays_per_s": wf.mrays_per_s(), "rays": wf.rays(), "gpu_ms": wf.trace_ms(),
                    "paths": wf.paths_completed, "waves": wf.waves,
                    "utilization": wf.wave_utilization(),
                    "stage_utilization": wf.stage_utilizations().into_iter().collect::<std::collections::BTreeMap<_, _>>(),
                    "stage_ms": wf.gpu_ms().into_iter().collect::<std::collections::BTreeMap<_, _>>(),
                })),
            }));
        }
    }
    md.push(String::new());
    md.push(
        "Mrays/s counts every ray traced (camera, extension and shadow) over the GPU time of the \
         path-tracing dispatches. Utilization is active over total lanes per bounce, over the whole \
         pass (util.) and over the regeneration dispatches alone (regen. util., §3.1). Quality: both modes run the same spp; PR completes more paths per \
         pixel sample (see la and paths), so at equal spp it is the less noisy; the paper instead \
         adjusted spp for similar quality and compared throughput, as the S column does."
            .into(),
    );
    if !bdpt {
        md.push(String::new());
        md.push(
            "The wavefront (`--mode wavefront`, Laine, Karras and Aila 2013) renders PR's samples \
             (regeneration as the refill of its queues) with one kernel per stage; WF util. is \
             active over launched lanes per stage, its queues compacted by subgroup ballots and \
             each dispatch sized to its queue on the GPU; for extend and shadow, whose \
             persistent lanes refill inside the traversal loop, lanes tracing over lanes per step."
                .into(),
        );
    }
    let doc = json!({
        "device": info.name, "driver": info.driver, "subgroup_size": info.subgroup_size,
        "width": a.width, "height": a.height, "spp": spp, "warm_up_s": warm_up.as_secs_f64(), "c": t.c, "tr": t.tr, "reuse_primary": t.reuse_primary,
        "integrator": if bdpt { "bdpt" } else { "pt" },
        "command": std::env::args().collect::<Vec<_>>().join(" "), "rows": rows,
    });
    write_json(&t.json, &doc)?;
    let text = md.join("\n") + "\n";
    write_file(&t.markdown, text.as_bytes())?;
    eprintln!("wrote {}", t.markdown.display());
    println!("{text}");
    Ok(0)
}
