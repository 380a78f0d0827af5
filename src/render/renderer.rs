//! The host side of the integrators: uploads a scene, splits each pass into dispatches
//! and records them (regeneration then closing for PR, closing only for NO), reads the
//! counters and the f64 film.

use super::cut::{cut_depth, CutDepth};
use super::kernels;
use super::layout::{
    BounceCounters, Counters, DispatchParams, FilmPixel, FrameParams, Hit, Light, Material,
    PathState, Ray, SampleResult, Triangle, TriangleShading,
};
use super::shared::{
    binding as b, dispatch_flag, frame_flag, material_flag, PROFILE_MAX_BOUNCES,
    PROFILE_RESTART_BINS, WORKGROUP_SIZE,
};
use super::RenderError;
use crate::gpu::{BindGroup, Buffer, Context, Kernel, Readback};
use crate::output::Image;
use crate::scene::{Camera, Scene, SceneBvh};
use std::cell::OnceCell;
use std::time::{Duration, Instant};

/// Which integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The baseline: one path per lane per pass, cut at lm.
    No,
    /// Path regeneration: Tr bounces with restarts, then Tc = lm bounces without.
    Pr,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::No => "no",
            Mode::Pr => "pr",
        }
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub mode: Mode,
    pub width: u32,
    pub height: u32,
    /// Fraction of paths accepted to be cut at lm (§3.3).
    pub c: f64,
    /// Bounces of the regeneration phase (PR).
    pub tr: u32,
    pub seed: u32,
    /// PR restarts reuse the lane's primary hit (§3.2, the paper's per-lane variant)
    /// instead of taking the next pixel sample from the pool. Biased: see
    /// docs/estimator.md. Ignored with a thin lens, whose paths need new camera rays.
    pub reuse_primary: bool,
    /// Count per-bounce subgroup occupancy with the profiling kernels.
    pub profile: bool,
    /// Lane-bounces per dispatch (lanes x bounces); `None` picks by device type so a
    /// dispatch stays well under a watchdog (tens of ms on a GPU, < 2 s on lavapipe).
    pub dispatch_budget: Option<u64>,
    /// How primary-hit reuse normalizes a pixel (docs/estimator.md).
    pub normalization: Normalization,
    /// Index of every pixel's first sample: a render of samples `first_sample ..
    /// first_sample + spp` (each sample's random stream depends on its index only).
    pub first_sample: u32,
}

/// How completed paths become a pixel value under primary-hit reuse (the pool's
/// samples are always one path each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Normalization {
    /// Every completed path is a sample of its pixel: radiance sum / path count over all
    /// passes (the paper's).
    Pixel,
    /// Each lane contributes the mean of its paths with weight one.
    Lane,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            mode: Mode::Pr,
            width: 512,
            height: 512,
            c: 0.01,
            tr: 100,
            seed: 0,
            reuse_primary: false,
            profile: false,
            dispatch_budget: None,
            normalization: Normalization::Pixel,
            first_sample: 0,
        }
    }
}

/// Totals over a render.
#[derive(Clone, Debug, Default)]
pub struct RenderStats {
    pub passes: u32,
    /// Samples per pixel rendered (every pixel has the same number after each pass).
    pub samples_per_pixel: u32,
    pub camera_rays: u64,
    pub extension_rays: u64,
    pub shadow_rays: u64,
    pub paths_completed: u64,
    pub path_segments: u64,
    pub restarts: u64,
    pub nonfinite_paths: u64,
    /// GPU milliseconds per dispatch name (`regeneration`, `closing`, `accumulate`).
    pub gpu_ms: Vec<(String, f64)>,
    pub dispatches: u64,
    pub max_dispatch_ms: f64,
    pub wall: Duration,
}

impl RenderStats {
    pub fn rays(&self) -> u64 {
        self.camera_rays + self.extension_rays + self.shadow_rays
    }
    pub fn ms(&self, name: &str) -> f64 {
        self.gpu_ms
            .iter()
            .filter(|(n, _)| n == name)
            .fold(0.0, |a, (_, v)| a + v) // an empty f64 sum() is -0.0
    }
    /// GPU time of the path-tracing dispatches (regeneration + closing).
    pub fn trace_ms(&self) -> f64 {
        self.ms("regeneration") + self.ms("closing")
    }
    /// Rays of every kind per second of path-tracing GPU time, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        let ms = self.trace_ms();
        if ms > 0.0 {
            self.rays() as f64 / (ms * 1e3)
        } else {
            0.0
        }
    }
    /// Mean segments per completed path (la).
    pub fn mean_path_length(&self) -> f64 {
        if self.paths_completed > 0 {
            self.path_segments as f64 / self.paths_completed as f64
        } else {
            0.0
        }
    }
    fn add_ms(&mut self, name: &str, ms: f64) {
        if let Some(e) = self.gpu_ms.iter_mut().find(|(n, _)| n == name) {
            e.1 += ms;
        } else {
            self.gpu_ms.push((name.to_string(), ms));
        }
    }
}

/// Per-bounce subgroup counters and the restart histogram (profiling kernels).
#[derive(Clone, Debug, Default)]
pub struct ProfileData {
    /// (active lanes, total lanes, active subgroups) per global bounce index.
    pub bounces: Vec<[u64; 3]>,
    pub restarts_histogram: Vec<u64>,
}

/// The scene on the GPU, ready for any number of render sessions.
pub struct Renderer<'c> {
    ctx: &'c Context,
    scene_buffers: [Buffer; 5],
    pub bvh_stats: crate::scene::BvhStats,
    pub rho_s: f64,
    light_count: u32,
    scene_scale: f32,
    /// Pipelines, built on first use and shared by every session (lavapipe compiles
    /// them on creation, which must not land in a measured pass).
    kernels: KernelCache,
}

#[derive(Default)]
struct KernelCache {
    /// [regenerate, close, regenerate (profile), close (profile)]
    trace: [OnceCell<Kernel>; 4],
    accumulate: OnceCell<Kernel>,
    /// [closest hit, any hit]
    trace_rays: [OnceCell<Kernel>; 2],
    primary_aov: OnceCell<Kernel>,
}

fn cached(
    cell: &OnceCell<Kernel>,
    make: impl FnOnce() -> crate::gpu::GpuResult<Kernel>,
) -> Result<&Kernel, RenderError> {
    if let Some(k) = cell.get() {
        return Ok(k);
    }
    let k = make()?;
    Ok(cell.get_or_init(|| k))
}

/// Lane-bounces per dispatch by default.
const GPU_BUDGET: u64 = 1 << 24;
const CPU_BUDGET: u64 = 1 << 18;
/// Lanes of one batch (path state is 132 bytes a lane). NO gives each lane one sample,
/// so it wants many; PR lanes take samples from the pool until it is empty, so about
/// as many as the device keeps resident do (persistent threads, Aila and Laine 2009).
const GPU_LANES_NO: u64 = 1 << 20;
const GPU_LANES_PR: u64 = 1 << 18;
const CPU_LANES: u64 = 1 << 15;
/// Sample results of one batch (16 bytes each): a PR batch holds about Tr / la samples
/// per lane, so its regeneration phase lasts about Tr bounces.
const GPU_SLOTS: u64 = 1 << 23;
const CPU_SLOTS: u64 = 1 << 20;

impl<'c> Renderer<'c> {
    /// Builds the BVH of `scene` and uploads everything the kernels read.
    pub fn new(ctx: &'c Context, scene: &Scene) -> Result<Self, RenderError> {
        let bvh = SceneBvh::build(scene);
        Self::with_bvh(ctx, scene, &bvh)
    }

    pub fn with_bvh(ctx: &'c Context, scene: &Scene, bvh: &SceneBvh) -> Result<Self, RenderError> {
        let total_power: f64 = scene.lights.iter().map(|l| l.power as f64).sum();
        let mut slot_of = vec![0u32; scene.triangles.len()];
        for (slot, &tri) in bvh.order.iter().enumerate() {
            slot_of[tri as usize] = slot as u32;
        }
        let mut light_pdf_area = vec![0f32; scene.triangles.len()];
        let mut lights = Vec::with_capacity(scene.lights.len());
        let mut cdf = 0f64;
        for l in &scene.lights {
            let p = (l.power as f64 / total_power) as f32;
            cdf += l.power as f64 / total_power;
            light_pdf_area[l.triangle as usize] = p / l.area;
            lights.push(Light {
                triangle: slot_of[l.triangle as usize],
                cdf: cdf as f32,
                pick_probability: p,
                area: l.area,
            });
        }
        if let Some(last) = lights.last_mut() {
            last.cdf = 1.0;
        }
        let triangles: Vec<Triangle> = bvh
            .positions
            .iter()
            .map(|p| Triangle {
                v0: p[0].into(),
                v1: p[1].into(),
                v2: p[2].into(),
            })
            .collect();
        let shading: Vec<TriangleShading> = bvh
            .order
            .iter()
            .map(|&i| {
                let t = &scene.triangles[i as usize];
                TriangleShading {
                    n0: t.normals[0].into(),
                    n1: t.normals[1].into(),
                    n2: t.normals[2].into(),
                    material: t.material,
                    light_pdf_area: light_pdf_area[i as usize],
                    source_index: i,
                }
            })
            .collect();
        let materials: Vec<Material> = scene
            .materials
            .iter()
            .map(|m| Material {
                base_color: m.base_color.into(),
                emission: m.emission.into(),
                reflectance: m.reflectance(),
                flags: if m.double_sided {
                    material_flag::DOUBLE_SIDED
                } else {
                    0
                },
            })
            .collect();
        let node_bytes: &[u8] = bytemuck::cast_slice(bvh.nodes());
        let scene_bytes = node_bytes.len() as u64
            + (triangles.len() * std::mem::size_of::<Triangle>()) as u64
            + (shading.len() * std::mem::size_of::<TriangleShading>()) as u64;
        check_fits(ctx, "scene", scene_bytes)?;
        let scene_buffers = [
            ctx.create_buffer_with("bvh nodes", node_bytes)?,
            ctx.create_buffer_with("triangles", &triangles)?,
            ctx.create_buffer_with("triangle shading", &shading)?,
            ctx.create_buffer_with("materials", &materials)?,
            ctx.create_buffer_with("lights", &lights)?,
        ];
        Ok(Self {
            ctx,
            scene_buffers,
            bvh_stats: bvh.stats,
            rho_s: scene.mean_reflectance(),
            light_count: lights.len() as u32,
            scene_scale: scene.extent(),
            kernels: KernelCache::default(),
        })
    }

    /// lm for this scene and cut fraction c.
    pub fn cut_depth(&self, c: f64) -> Result<CutDepth, RenderError> {
        cut_depth(self.rho_s, c).map_err(RenderError::Settings)
    }

    fn frame_params(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        max_depth: u32,
        seed: u32,
        flags: u32,
    ) -> Result<FrameParams, RenderError> {
        let (forward, right, up) = camera
            .basis(width as f32 / height as f32)
            .ok_or_else(|| RenderError::Settings("the camera is degenerate (target at its position, up along the view, or a field of view outside (0, 180) degrees)".into()))?;
        Ok(FrameParams {
            camera_origin: camera.position.into(),
            camera_forward: forward.into(),
            camera_right: right.into(),
            camera_up: up.into(),
            lens_radius: camera.aperture_radius.max(0.0),
            focus_distance: camera.focus_distance,
            scene_scale: self.scene_scale,
            width,
            height,
            max_depth,
            light_count: self.light_count,
            seed,
            flags,
            lanes_per_pass: width * height,
        })
    }

    fn scene_bindings<'a>(&'a self, frame: &'a Buffer) -> Vec<(u32, &'a Buffer)> {
        let [nodes, tris, shading, materials, lights] = &self.scene_buffers;
        vec![
            (b::FRAME, frame),
            (b::BVH_NODES, nodes),
            (b::TRIANGLES, tris),
            (b::TRIANGLE_SHADING, shading),
            (b::MATERIALS, materials),
            (b::LIGHTS, lights),
        ]
    }

    /// Starts a progressive render; call [`Session::run_pass`] for each sample pass.
    pub fn session(
        &self,
        settings: &RenderSettings,
        camera: &Camera,
    ) -> Result<Session<'_, 'c>, RenderError> {
        Session::new(self, settings, camera)
    }

    /// Renders `spp` samples per pixel and returns the image with its statistics.
    pub fn render(
        &self,
        settings: &RenderSettings,
        camera: &Camera,
        spp: u32,
    ) -> Result<(Image, RenderStats), RenderError> {
        let mut s = self.session(settings, camera)?;
        s.run_until(spp)?;
        Ok((s.image()?, s.stats().clone()))
    }

    /// Traces `rays` (closest or any hit) and returns the hits and the GPU milliseconds.
    pub fn trace_rays(&self, rays: &[Ray], any_hit: bool) -> Result<(Vec<Hit>, f64), RenderError> {
        let ctx = self.ctx;
        let kernel = cached(&self.kernels.trace_rays[any_hit as usize], || {
            kernels::trace_rays(ctx, any_hit)
        })?;
        let frame = ctx.create_buffer_with(
            "frame",
            &[FrameParams {
                scene_scale: self.scene_scale,
                ..Default::default()
            }],
        )?;
        let ray_buf = ctx.create_buffer_with("rays", rays)?;
        let hits = ctx.create_buffer("hits", (rays.len() * std::mem::size_of::<Hit>()) as u64)?;
        ctx.fill_buffer(&hits, super::layout::SENTINEL)?;
        let mut bindings = self.scene_bindings(&frame);
        bindings.push((b::RAYS, &ray_buf));
        bindings.push((b::HITS, &hits));
        let group = ctx.bind_group(kernel, &bindings)?;
        let ms = dispatch_lanes(ctx, kernel, &group, rays.len())?;
        Ok((ctx.download::<Hit>(&hits)?, ms))
    }

    /// One camera ray through each pixel centre: the depth / normal / primid AOVs.
    pub fn primary_aov(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Vec<Hit>, RenderError> {
        check_image_size(self.ctx, width, height, std::mem::size_of::<Hit>() as u64)?;
        self.primary_aov_rows(camera, width, height, 0..height)
    }

    /// [`Self::primary_aov`] of the rows `rows` of a `width` x `height` image only, for
    /// images whose hits do not fit one buffer.
    pub fn primary_aov_rows(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        rows: std::ops::Range<u32>,
    ) -> Result<Vec<Hit>, RenderError> {
        if rows.start >= rows.end || rows.end > height {
            return Err(RenderError::Settings(format!(
                "rows {}..{} of a {width}x{height} image",
                rows.start, rows.end
            )));
        }
        let band = rows.end - rows.start;
        check_image_size(self.ctx, width, band, std::mem::size_of::<Hit>() as u64)?;
        let ctx = self.ctx;
        let kernel = cached(&self.kernels.primary_aov, || kernels::primary_aov(ctx))?;
        let frame = ctx.create_buffer_with(
            "frame",
            &[self.frame_params(camera, width, height, 1, 0, 0)?],
        )?;
        let first = rows.start as usize * width as usize;
        let n = band as usize * width as usize;
        let hits = ctx.create_buffer("aov hits", (n * std::mem::size_of::<Hit>()) as u64)?;
        let mut bindings = self.scene_bindings(&frame);
        bindings.push((b::HITS, &hits));
        let group = ctx.bind_group(kernel, &bindings)?;
        dispatch_lanes_from(ctx, kernel, &group, first, n)?;
        Ok(ctx.download::<Hit>(&hits)?)
    }
}

/// Runs a one-invocation-per-item kernel over `n` items in dispatches the device's
/// workgroup-count limit allows; returns the GPU milliseconds.
fn dispatch_lanes(
    ctx: &Context,
    kernel: &Kernel,
    group: &BindGroup,
    n: usize,
) -> Result<f64, RenderError> {
    dispatch_lanes_from(ctx, kernel, group, 0, n)
}

/// Like [`dispatch_lanes`] over items `first .. first + n`, whose outputs start at
/// index 0 of their buffer (`pixel_offset = first`).
fn dispatch_lanes_from(
    ctx: &Context,
    kernel: &Kernel,
    group: &BindGroup,
    first: usize,
    n: usize,
) -> Result<f64, RenderError> {
    let max_lanes =
        (ctx.info().max_workgroup_count_x as u64 * WORKGROUP_SIZE as u64).min(1 << 22) as usize;
    let mut ms = 0.0;
    let mut offset = 0usize;
    while offset < n {
        let count = (n - offset).min(max_lanes);
        let push = DispatchParams {
            lane_offset: (first + offset) as u32,
            lane_count: count as u32,
            pixel_offset: first as u32,
            ..Default::default()
        };
        let t = ctx.submit(|rec| {
            rec.timed(kernel.name(), |rec| {
                rec.dispatch(
                    kernel,
                    group,
                    bytemuck::bytes_of(&push),
                    groups(count as u64),
                )
            });
            Ok(())
        })?;
        ms += t.ms(kernel.name());
        offset += count;
    }
    Ok(ms)
}

fn groups(lanes: u64) -> u32 {
    lanes.div_ceil(WORKGROUP_SIZE as u64) as u32
}

/// Errors before any allocation if `bytes` cannot fit one storage buffer or the device.
fn check_fits(ctx: &Context, what: &str, bytes: u64) -> Result<(), RenderError> {
    let info = ctx.info();
    let limit = info.max_storage_buffer_range.min(info.device_local_bytes);
    if bytes > limit {
        return Err(RenderError::TooLarge(format!(
            "{what} needs {:.1} MiB, more than the device allows in one buffer ({:.1} MiB on {})",
            bytes as f64 / 1048576.0,
            limit as f64 / 1048576.0,
            info.name
        )));
    }
    Ok(())
}

pub(super) fn check_image_size(
    ctx: &Context,
    width: u32,
    height: u32,
    bytes_per_pixel: u64,
) -> Result<(), RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::Settings(format!(
            "image size {width}x{height}: width and height must be at least 1"
        )));
    }
    let pixels = width as u64 * height as u64;
    if pixels > u32::MAX as u64 / 2 {
        return Err(RenderError::TooLarge(format!(
            "image size {width}x{height} has more than 2^31 pixels"
        )));
    }
    check_fits(
        ctx,
        &format!("a {width}x{height} image"),
        pixels * bytes_per_pixel,
    )
}

/// How one pass is cut into batches: every batch covers `block` pixels times
/// `samples` samples (the last block may be smaller).
#[derive(Clone, Copy, Debug)]
struct PassPlan {
    block: u32,
    samples: u32,
    /// Bounces of the regeneration phase under primary-hit reuse (Tr, or fewer in a
    /// last pass that needs fewer paths).
    reuse_bounces: u32,
}

/// Whether a pass ran to its end or was cancelled at a dispatch boundary (its partial
/// batch is then discarded, so the film holds only whole samples).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassOutcome {
    Completed,
    Cancelled,
}

/// A progressive render in progress: path state, the pool of pixel samples, the f64
/// film, counters.
///
/// Each pass adds the same number of samples to every pixel. A pass is cut into
/// batches; a batch is a pool of jobs (pixel samples). NO gives each lane one job; PR
/// lanes take the next job whenever a path ends (§3.1) until the pool is empty, then
/// the closing phase finishes the paths still alive (§3.3). Every job's result lands
/// in its own slot, so each pixel gets exactly its samples whatever the path lengths.
pub struct Session<'r, 'c> {
    renderer: &'r Renderer<'c>,
    settings: RenderSettings,
    pub cut: CutDepth,
    regenerate: Option<&'r Kernel>,
    close: &'r Kernel,
    accumulate: &'r Kernel,
    group_trace: BindGroup,
    group_accumulate: BindGroup,
    _buffers: Vec<Buffer>,
    film: Buffer,
    pool: Buffer,
    pool_readback: Readback,
    counters: Buffer,
    counters_readback: Readback,
    profile: Option<(Buffer, Readback)>,
    lane_cap: u32,
    slot_cap: u32,
    budget: u64,
    samples: u32,
    /// Paths summed into the film (under reuse, more than one per sample).
    film_paths: u64,
    pass: u32,
    /// PR restarts reuse the primary hit (§3.2) instead of drawing from the pool.
    reuse: bool,
    /// Under reuse: a lane's paths share one pixel sample; write their mean.
    lane_mean: bool,
    stats: RenderStats,
    profile_data: ProfileData,
    started: Instant,
}

impl<'r, 'c> Session<'r, 'c> {
    fn new(
        renderer: &'r Renderer<'c>,
        settings: &RenderSettings,
        camera: &Camera,
    ) -> Result<Self, RenderError> {
        let ctx = renderer.ctx;
        let info = ctx.info();
        let (w, h) = (settings.width, settings.height);
        check_image_size(ctx, w, h, std::mem::size_of::<FilmPixel>() as u64)?;
        if settings.mode == Mode::Pr && settings.tr == 0 {
            return Err(RenderError::Settings(
                "Tr 0: the regeneration phase needs at least one bounce".into(),
            ));
        }
        let cut = renderer.cut_depth(settings.c)?;
        let pixels = w as u64 * h as u64;
        let budget = settings
            .dispatch_budget
            .unwrap_or(if info.is_cpu { CPU_BUDGET } else { GPU_BUDGET })
            .max(WORKGROUP_SIZE as u64);
        // §3.2: reuse only if asked, and never with a thin lens, whose new paths need
        // new camera rays. Decided here once for the kernels.
        let reuse =
            settings.mode == Mode::Pr && settings.reuse_primary && camera.aperture_radius <= 0.0;
        let max_lanes = (info.max_workgroup_count_x as u64 * WORKGROUP_SIZE as u64).min(1 << 22);
        let lane_cap = match (info.is_cpu, settings.mode == Mode::Pr && !reuse) {
            (true, _) => CPU_LANES,
            (false, true) => GPU_LANES_PR,
            (false, false) => GPU_LANES_NO,
        }
        .min(max_lanes);
        // NO and reuse give each lane one job; the pool holds many jobs per lane.
        let slot_cap = if settings.mode == Mode::Pr && !reuse {
            let slots = if info.is_cpu { CPU_SLOTS } else { GPU_SLOTS };
            slots.max(lane_cap)
        } else {
            lane_cap
        };
        // No more lanes or slots than a render of this size can use.
        let lane_cap = lane_cap.min(pixels.max(1) * if reuse { 1 } else { 64 });
        let slot_cap = slot_cap
            .min(pixels * u32::MAX as u64 / pixels.max(1))
            .max(lane_cap);
        let state_bytes = lane_cap * std::mem::size_of::<PathState>() as u64;
        let slot_bytes = slot_cap * std::mem::size_of::<SampleResult>() as u64;
        let film_bytes = pixels * std::mem::size_of::<FilmPixel>() as u64;
        check_fits(ctx, "path states", state_bytes)?;
        check_fits(ctx, "sample results", slot_bytes)?;
        if state_bytes + slot_bytes + film_bytes > info.device_local_bytes {
            return Err(RenderError::TooLarge(format!(
                "a {w}x{h} render needs {:.1} MiB of GPU memory, more than {} has ({:.1} MiB)",
                (state_bytes + slot_bytes + film_bytes) as f64 / 1048576.0,
                info.name,
                info.device_local_bytes as f64 / 1048576.0
            )));
        }

        let flags = if reuse {
            frame_flag::REUSE_PRIMARY_HIT
        } else {
            0
        };
        let frame_params = renderer.frame_params(camera, w, h, cut.lm, settings.seed, flags)?;
        let frame = ctx.create_buffer_with("frame", &[frame_params])?;
        let states = ctx.create_buffer("path states", state_bytes)?;
        let results = ctx.create_buffer("sample results", slot_bytes)?;
        let pool = ctx.create_buffer("sample pool", 4)?;
        let pool_readback = ctx.create_readback("sample pool (readback)", 4)?;
        let film = ctx.create_buffer("film", film_bytes)?;
        ctx.fill_buffer(&film, 0)?;
        let counters = ctx.create_buffer("counters", std::mem::size_of::<Counters>() as u64)?;
        let counters_readback = ctx.create_readback(
            "counters (readback)",
            std::mem::size_of::<Counters>() as u64,
        )?;
        let profile = if settings.profile {
            let bytes = (PROFILE_MAX_BOUNCES as usize * std::mem::size_of::<BounceCounters>()
                + PROFILE_RESTART_BINS as usize * 4) as u64;
            let buf = ctx.create_buffer("profile counters", bytes)?;
            let rb = ctx.create_readback("profile counters (readback)", bytes)?;
            Some((buf, rb))
        } else {
            None
        };
        let cache = &renderer.kernels;
        let p = settings.profile as usize * 2;
        let regenerate = match settings.mode {
            Mode::Pr => Some(cached(&cache.trace[p], || {
                kernels::trace_paths(ctx, true, settings.profile)
            })?),
            Mode::No => None,
        };
        let close = cached(&cache.trace[p + 1], || {
            kernels::trace_paths(ctx, false, settings.profile)
        })?;
        let accumulate = cached(&cache.accumulate, || kernels::accumulate_film(ctx))?;
        let mut bindings = renderer.scene_bindings(&frame);
        bindings.push((b::PATH_STATES, &states));
        bindings.push((b::SAMPLE_RESULTS, &results));
        bindings.push((b::SAMPLE_POOL, &pool));
        bindings.push((b::COUNTERS, &counters));
        if let Some((p, _)) = &profile {
            bindings.push((b::PROFILE_COUNTERS, p));
        }
        // The two trace kernels have identically defined set layouts, so one
        // descriptor set serves both (Vulkan's layout compatibility).
        let group_trace = ctx.bind_group(close, &bindings)?;
        let group_accumulate = ctx.bind_group(
            accumulate,
            &[(b::SAMPLE_RESULTS, &results), (b::FILM, &film)],
        )?;
        Ok(Self {
            renderer,
            settings: settings.clone(),
            cut,
            regenerate,
            close,
            accumulate,
            group_trace,
            group_accumulate,
            _buffers: vec![frame, states, results],
            film,
            pool,
            pool_readback,
            counters,
            counters_readback,
            profile,
            lane_cap: lane_cap as u32,
            slot_cap: slot_cap as u32,
            budget,
            samples: 0,
            film_paths: 0,
            pass: 0,
            reuse,
            lane_mean: reuse && settings.normalization == Normalization::Lane,
            stats: RenderStats::default(),
            profile_data: ProfileData::default(),
            started: Instant::now(),
        })
    }

    /// Passes run so far.
    pub fn passes(&self) -> u32 {
        self.pass
    }

    /// Samples every pixel has so far.
    pub fn samples_per_pixel(&self) -> u32 {
        self.samples
    }

    /// Whether restarts reuse the primary hit (the paper's per-lane variant).
    pub fn reuses_primary_hit(&self) -> bool {
        self.reuse
    }

    /// Mean segments per path so far, or an estimate from ρS before any path ended.
    fn mean_path_length(&self) -> f64 {
        if self.stats.paths_completed >= 1024 {
            return self.stats.mean_path_length().max(1.0);
        }
        (1.0 / (1.0 - self.cut.rho_used)).clamp(1.0, self.cut.lm as f64)
    }

    /// How the next pass is cut, adding at most `max_samples` samples per pixel.
    fn plan(&self, max_samples: u32) -> PassPlan {
        let pixels = self.settings.width as u64 * self.settings.height as u64;
        let lanes = self.lane_cap as u64;
        let max_samples = max_samples.max(1) as u64;
        let (block, samples) = if self.settings.mode == Mode::No || self.reuse {
            // One job per lane: as many samples per pixel as fill the lanes.
            let samples = (lanes / pixels).clamp(1, max_samples);
            (pixels.min(lanes / samples), samples)
        } else {
            // §3.1: enough jobs that the regeneration phase lasts about Tr bounces.
            let block = pixels.min(self.slot_cap as u64);
            let per_lane = self.settings.tr as f64 / self.mean_path_length();
            let wanted = (per_lane * lanes as f64 / block as f64).round() as u64;
            let samples = wanted.clamp(1, (self.slot_cap as u64 / block).max(1));
            (block, samples.min(max_samples))
        };
        // Under reuse every completed path counts as a sample of its pixel (the
        // paper's normalization): a last pass runs only as many bounces as the paths it
        // still needs take, about la each.
        let reuse_bounces = if self.lane_mean {
            self.settings.tr
        } else {
            // Before any path has ended, la is unknown: assume the shortest (one
            // segment) so the first pass never overshoots; later passes use the
            // measured la.
            let la = if self.stats.paths_completed > 0 {
                self.mean_path_length()
            } else {
                1.0
            };
            // The closing phase completes each lane's path in flight: one more.
            let needed = ((max_samples as f64 - 0.5).max(0.5) * la).ceil();
            (needed as u64).clamp(1, self.settings.tr as u64) as u32
        };
        PassPlan {
            block: block.max(1) as u32,
            samples: samples as u32,
            reuse_bounces,
        }
    }

    /// Renders one more pass: the same number of samples (at least one, at most
    /// `max_samples`) for every pixel.
    pub fn run_pass(&mut self, max_samples: u32) -> Result<(), RenderError> {
        self.run_pass_cancellable(max_samples, &|| false)
            .map(|_| ())
    }

    /// Runs passes until every pixel has `spp` samples.
    pub fn run_until(&mut self, spp: u32) -> Result<(), RenderError> {
        while self.samples < spp {
            self.run_pass(spp - self.samples)?;
        }
        Ok(())
    }

    /// Like [`Self::run_pass`], but checks `cancel` before every dispatch and, once it
    /// returns true, stops there and drops the unfinished batch.
    pub fn run_pass_cancellable(
        &mut self,
        max_samples: u32,
        cancel: &dyn Fn() -> bool,
    ) -> Result<PassOutcome, RenderError> {
        let plan = self.plan(max_samples);
        let pixels = self.settings.width * self.settings.height;
        let sample_base = self
            .settings
            .first_sample
            .checked_add(self.samples)
            .and_then(|b| b.checked_add(plan.samples))
            .map(|end| end - plan.samples)
            .ok_or_else(|| {
                RenderError::Settings("sample indices past 2^32: too many samples".into())
            })?;
        let mut offset = 0u32;
        while offset < pixels {
            let block = (pixels - offset).min(plan.block);
            let batch = DispatchParams {
                pixel_offset: offset,
                pixel_count: block,
                sample_base,
                sample_count: plan.samples,
                ..Default::default()
            };
            let paths_before = self.stats.paths_completed;
            if self.run_batch(batch, plan.reuse_bounces, cancel)? == PassOutcome::Cancelled {
                return Ok(PassOutcome::Cancelled);
            }
            self.film_paths += self.stats.paths_completed - paths_before;
            offset += block;
        }
        self.samples = if self.reuse && !self.lane_mean {
            // Mean completed paths per pixel: each is a sample under this normalization.
            (self.film_paths as f64 / pixels as f64).round() as u32
        } else {
            self.samples + plan.samples
        };
        self.pass += 1;
        self.stats.passes = self.pass;
        self.stats.samples_per_pixel = self.samples;
        self.stats.wall = self.started.elapsed();
        Ok(PassOutcome::Completed)
    }

    /// One batch: its dispatches, each its own submission so that a cancel lands
    /// within one dispatch, then the accumulation into the film.
    fn run_batch(
        &mut self,
        mut batch: DispatchParams,
        reuse_bounces: u32,
        cancel: &dyn Fn() -> bool,
    ) -> Result<PassOutcome, RenderError> {
        let jobs = batch.pixel_count as u64 * batch.sample_count as u64;
        let lanes = jobs.min(self.lane_cap as u64) as u32;
        batch.lane_count = lanes;
        let per = (self.budget / lanes as u64).clamp(1, u32::MAX as u64) as u32;
        let lm = self.cut.lm;
        let mut bounce = 0u32;
        let mut first = true;
        // The regeneration phase (§3.1): Tr bounces under reuse; from the pool, until
        // the pool is empty.
        if let Some(regenerate) = self.regenerate {
            let mut done = 0u32;
            loop {
                if cancel() {
                    return Ok(PassOutcome::Cancelled);
                }
                let n = if self.reuse {
                    (reuse_bounces - done).min(per)
                } else {
                    per
                };
                let push = DispatchParams {
                    bounce_base: bounce,
                    bounce_count: n,
                    flags: if first { dispatch_flag::START_PATHS } else { 0 },
                    ..batch
                };
                let fetched = self.submit_trace(regenerate, "regeneration", push, first, false)?;
                first = false;
                bounce += n;
                done += n;
                let finished = if self.reuse {
                    done >= reuse_bounces
                } else {
                    fetched as u64 >= jobs
                };
                if finished {
                    break;
                }
            }
        }
        // The closing phase (§3.3): lm bounces end every path still alive; for NO,
        // the only phase.
        let mut done = 0u32;
        while done < lm {
            if cancel() {
                return Ok(PassOutcome::Cancelled);
            }
            let n = (lm - done).min(per);
            let last = done + n >= lm;
            let mut flags = if first { dispatch_flag::START_PATHS } else { 0 };
            if last {
                flags |= dispatch_flag::FINISH_BATCH;
                if self.lane_mean {
                    flags |= dispatch_flag::LANE_MEAN;
                }
            }
            let push = DispatchParams {
                bounce_base: bounce,
                bounce_count: n,
                flags,
                ..batch
            };
            self.submit_trace(self.close, "closing", push, first, last)?;
            first = false;
            bounce += n;
            done += n;
        }
        Ok(PassOutcome::Completed)
    }

    /// Submits one trace dispatch (and, after the batch's last, the accumulation), reads
    /// back the counters; returns how many jobs the pool has handed out.
    fn submit_trace(
        &mut self,
        kernel: &Kernel,
        name: &'static str,
        push: DispatchParams,
        start: bool,
        accumulate: bool,
    ) -> Result<u32, RenderError> {
        let ctx = self.renderer.ctx;
        let (counters, counters_rb) = (&self.counters, &self.counters_readback);
        let (pool, pool_rb) = (&self.pool, &self.pool_readback);
        let profile = &self.profile;
        let group_trace = &self.group_trace;
        let (acc_kernel, group_acc) = (self.accumulate, &self.group_accumulate);
        let timings = ctx.submit(|rec| {
            rec.fill(counters, 0);
            if start {
                // Lane i starts with job i; restarts take jobs from lane_count on.
                rec.fill(pool, push.lane_count);
            }
            if let Some((p, _)) = profile {
                rec.fill(p, 0);
            }
            rec.timed(name, |rec| {
                rec.dispatch(
                    kernel,
                    group_trace,
                    bytemuck::bytes_of(&push),
                    groups(push.lane_count as u64),
                )
            });
            if accumulate {
                rec.timed("accumulate", |rec| {
                    rec.dispatch(
                        acc_kernel,
                        group_acc,
                        bytemuck::bytes_of(&push),
                        groups(push.pixel_count as u64),
                    )
                });
            }
            rec.read_back(counters, counters_rb);
            rec.read_back(pool, pool_rb);
            if let Some((p, rb)) = profile {
                rec.read_back(p, rb);
            }
            Ok(())
        })?;
        for (scope, ms) in &timings.scopes {
            self.stats.add_ms(scope, *ms);
            if scope != "accumulate" {
                self.stats.dispatches += 1;
                self.stats.max_dispatch_ms = self.stats.max_dispatch_ms.max(*ms);
            }
        }
        let c: Counters = self.counters_readback.read::<Counters>()[0];
        self.stats.camera_rays += c.camera_rays as u64;
        self.stats.extension_rays += c.extension_rays as u64;
        self.stats.shadow_rays += c.shadow_rays as u64;
        self.stats.paths_completed += c.paths_completed as u64;
        self.stats.path_segments += c.path_segments as u64;
        self.stats.restarts += c.restarts as u64;
        self.stats.nonfinite_paths += c.nonfinite_paths as u64;
        if let Some((_, rb)) = &self.profile {
            let words: Vec<u32> = rb.read();
            let nb = PROFILE_MAX_BOUNCES as usize;
            let pd = &mut self.profile_data;
            if pd.bounces.is_empty() {
                pd.bounces = vec![[0; 3]; nb];
                pd.restarts_histogram = vec![0; PROFILE_RESTART_BINS as usize];
            }
            for i in 0..nb {
                for k in 0..3 {
                    pd.bounces[i][k] += words[i * 3 + k] as u64;
                }
            }
            for i in 0..PROFILE_RESTART_BINS as usize {
                pd.restarts_histogram[i] += words[nb * 3 + i] as u64;
            }
        }
        Ok(self.pool_readback.read::<u32>()[0])
    }

    /// The image so far: per pixel, the radiance sum of its samples over their number.
    pub fn image(&self) -> Result<Image, RenderError> {
        let film: Vec<FilmPixel> = self.renderer.ctx.download(&self.film)?;
        let mut img = Image::new(self.settings.width, self.settings.height);
        for (p, f) in img.pixels.iter_mut().zip(&film) {
            if f.paths > 0.0 {
                *p = f.radiance_sum.map(|s| (s / f.paths) as f32);
            }
        }
        Ok(img)
    }

    /// Per pixel, the f64 radiance sum and the number of samples (paths, under reuse).
    pub fn film(&self) -> Result<Vec<FilmPixel>, RenderError> {
        Ok(self.renderer.ctx.download(&self.film)?)
    }

    pub fn stats(&self) -> &RenderStats {
        &self.stats
    }

    /// Profiling counters (empty unless `settings.profile`), trimmed to the bounces used.
    pub fn profile(&self) -> ProfileData {
        let mut p = self.profile_data.clone();
        while p.bounces.last().is_some_and(|b| b[1] == 0) {
            p.bounces.pop();
        }
        p
    }
}
