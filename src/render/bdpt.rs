//! Bidirectional path tracing with path regeneration (Novák et al. 2010 §3.4; the
//! estimator, its MIS weights and why the random pairing is unbiased: docs/bdpt.md).
//!
//! BDPT runs the path tracer's passes and batches (`path_tracer::Session`); a batch of
//! J pixel samples is these dispatches:
//! 1. `regenerate_light_paths` (PR) until the light pool is empty, then
//!    `close_light_paths` for lm - 1 bounces (BDPT NO: only these): J light subpaths,
//!    light subpath j seeded by job j's pixel and sample index. Their vertices go to
//!    LIGHT_VERTICES; each vertex is also joined to the camera (t = 1) and splatted
//!    into SPLAT_FILM.
//! 2. `regenerate_eye_paths` (PR) until the sample pool is empty, then
//!    `close_eye_paths` for lm bounces: the eye subpaths, each vertex joined to a light
//!    (s = 1) and to one light subpath of the batch picked at random (s >= 2).
//! 3. `accumulate_film`: the batch's sample results into the f64 film.
//!
//! The image is the film's per-sample mean plus the splat film times pixels / light
//! subpaths.

use super::layout::{BdptParams, LightVertex, SplatPixel, SubpathState};
use super::path_tracer::Tracer;
use super::renderer::{check_fits, Renderer};
use super::shared::{bdpt_flag, binding as b};
use super::{RenderError, RenderSettings, Scope};
use crate::gpu::{Buffer, Context, DeviceInfo};
use crate::scene::{Camera, Projection};

/// Bytes of light vertices one batch may hold: on lavapipe (whose memory is the host's)
/// CPU_LIGHT_VERTEX_BYTES; on a GPU a sixteenth of its memory, at least
/// GPU_LIGHT_VERTEX_BYTES, and at most what one storage buffer (and one allocation) can
/// hold. Each light subpath takes lm - 1 vertex slots, so this bounds the jobs of a
/// batch, and so how many jobs each lane draws from the pool: with too few, the
/// regeneration phase (§3.1) ends after a few paths a lane and the closing phase's lm
/// bounces take a large part of the batch. On an H200 (docs/results/gpu/h200-wave11) 4 GiB in place of 1 made BDPT
/// PR 12-32% faster on the Table 1 variants of lm 11-41, 1-6% on the darker ones.
const CPU_LIGHT_VERTEX_BYTES: u64 = 128 << 20;
const GPU_LIGHT_VERTEX_BYTES: u64 = 1 << 30;
const GPU_LIGHT_VERTEX_SHARE: u64 = 16;

fn light_vertex_bytes(info: &DeviceInfo) -> u64 {
    let bytes = if info.is_cpu {
        CPU_LIGHT_VERTEX_BYTES
    } else {
        (info.device_local_bytes / GPU_LIGHT_VERTEX_SHARE).max(GPU_LIGHT_VERTEX_BYTES)
    };
    let buffer = info.max_storage_buffer_range.min(info.max_allocation_bytes);
    bytes.min(buffer - std::mem::size_of::<BdptParams>() as u64)
}

/// BDPT handles what the path tracer does except a thin lens or an orthographic
/// camera (light tracing needs the pinhole's importance and raster projection),
/// primary-hit reuse and emitters other than emissive triangles (light subpaths start on
/// triangles only; punctual lights and the environment are path tracing's).
pub(super) fn check_settings(
    settings: &RenderSettings,
    camera: &Camera,
    features: crate::scene::ShadingFeatures,
) -> Result<(), RenderError> {
    if features.punctual_lights || features.environment {
        return Err(RenderError::Settings(
            "BDPT starts light subpaths on emissive triangles only: this scene has punctual \
             lights or an environment; render it with --mode pr or no"
                .into(),
        ));
    }
    if camera.aperture_radius > 0.0 {
        return Err(RenderError::Settings(
            "BDPT needs a pinhole camera: this one has a thin lens (aperture radius > 0)".into(),
        ));
    }
    if matches!(camera.projection, Projection::Orthographic { .. }) {
        return Err(RenderError::Settings(
            "BDPT needs a perspective pinhole camera: this one is orthographic".into(),
        ));
    }
    if settings
        .bdpt_debug
        .and_then(|d| d.strategy)
        .is_some_and(|(_, t)| t == 0)
    {
        return Err(RenderError::Settings(
            "BDPT strategy (s, 0) does not exist with a pinhole camera: t is at least 1".into(),
        ));
    }
    if settings
        .bdpt_debug
        .is_some_and(|d| d.record_paths && d.strategy.is_none())
    {
        return Err(RenderError::Settings(
            "recording BDPT paths needs a strategy (s, t) to record".into(),
        ));
    }
    if settings.reuse_primary {
        return Err(RenderError::Settings(
            "primary-hit reuse is a path tracing variant; BDPT takes every sample from the pool"
                .into(),
        ));
    }
    Ok(())
}

/// Slots of one job's path record (debug, [`PathRecord`]; 0 unless recording): the
/// header, y_0 of the job's light subpath, the eye subpath's z_1 .. z_lm, then the
/// path's x_0 .. x_{lm-1}.
fn record_slots(settings: &RenderSettings, lm: u32) -> u64 {
    match settings.bdpt_debug.is_some_and(|d| d.record_paths) {
        true => 2 + 2 * lm as u64,
        false => 0,
    }
}

/// Vertex slots per light subpath: y_1 .. y_{lm-1}.
fn vertex_stride(lm: u32) -> u64 {
    lm.saturating_sub(1).max(1) as u64
}

/// The most light subpaths (so the most jobs) one batch may have.
pub(super) fn max_light_paths(info: &DeviceInfo, settings: &RenderSettings, lm: u32) -> u64 {
    let bytes = light_vertex_bytes(info);
    let per_path = (vertex_stride(lm) + record_slots(settings, lm))
        * std::mem::size_of::<LightVertex>() as u64;
    (bytes / per_path).max(crate::render::shared::WORKGROUP_SIZE as u64)
}

/// How a session's light subpaths are sized.
pub(super) struct LightPlan {
    /// Jobs (light subpaths) of the largest batch.
    pub slots: u64,
    pub lanes: u64,
    pub pixels: u64,
    pub lm: u32,
}

/// GPU memory of the light subpaths: vertices, lane states, splat film.
pub(super) fn buffer_bytes(slots: u64, lanes: u64, pixels: u64, lm: u32) -> u64 {
    std::mem::size_of::<BdptParams>() as u64
        + slots * vertex_stride(lm) * std::mem::size_of::<LightVertex>() as u64
        + lanes * std::mem::size_of::<SubpathState>() as u64
        + pixels * std::mem::size_of::<SplatPixel>() as u64
}

/// The light subpaths of a BDPT session: their kernels and pool, vertices, lane states
/// and the splat film of strategy t = 1.
pub(super) struct LightSubpaths<'r> {
    tracer: Tracer<'r>,
    vertices: Buffer,
    splat: Buffer,
    _states: Buffer,
    params: BdptParams,
    lm: u32,
    /// Light subpaths traced so far (all of them splatted): the light-tracing
    /// estimator's sample count.
    traced: u64,
    pixels: u64,
}

impl<'r> LightSubpaths<'r> {
    pub(super) fn new(
        renderer: &'r Renderer<'_>,
        settings: &RenderSettings,
        frame: &Buffer,
        counters: &Buffer,
        plan: LightPlan,
    ) -> Result<Self, RenderError> {
        let ctx = renderer.ctx;
        let regenerate = match settings.mode.regenerates() {
            true => Some(renderer.light_path_kernel(true)?),
            false => None,
        };
        let close = renderer.light_path_kernel(false)?;
        let params = params(settings, &plan);
        let slots = plan.slots * (vertex_stride(plan.lm) + params.record_slots as u64);
        let vertex_bytes = slots * std::mem::size_of::<LightVertex>() as u64;
        let header = std::mem::size_of::<BdptParams>() as u64;
        check_fits(ctx, "light subpath vertices", header + vertex_bytes)?;
        let vertices = ctx.create_buffer("light vertices", header + vertex_bytes)?;
        if params.record_slots > 0 {
            ctx.fill_buffer(&vertices, 0)?;
        }
        ctx.upload(&vertices, 0, bytemuck::bytes_of(&params))?;
        let states = ctx.create_buffer(
            "light subpath states",
            plan.lanes * std::mem::size_of::<SubpathState>() as u64,
        )?;
        let splat = ctx.create_buffer(
            "splat film",
            plan.pixels * std::mem::size_of::<SplatPixel>() as u64,
        )?;
        ctx.fill_buffer(&splat, 0)?;
        let mut bindings = renderer.scene_bindings(frame);
        bindings.extend([
            (b::PATH_STATES, &states),
            (b::COUNTERS, counters),
            (b::LIGHT_VERTICES, &vertices),
            (b::SPLAT_FILM, &splat),
        ]);
        let tracer = Tracer::new(
            ctx,
            regenerate,
            close,
            &bindings,
            (Scope::LightRegeneration, Scope::LightClosing),
            false,
        )?;
        Ok(Self {
            tracer,
            vertices,
            splat,
            _states: states,
            params,
            lm: plan.lm,
            traced: 0,
            pixels: plan.pixels,
        })
    }

    pub(super) fn tracer(&self) -> &Tracer<'r> {
        &self.tracer
    }

    /// LIGHT_VERTICES, which the eye kernels read.
    pub(super) fn vertices(&self) -> &Buffer {
        &self.vertices
    }

    /// Bounces that end every light subpath: y_{lm-1} is the last vertex used.
    pub(super) fn max_segments(&self) -> u32 {
        self.lm.saturating_sub(1)
    }

    /// Light subpaths counted in the light-tracing normalization.
    pub(super) fn traced(&self) -> u64 {
        self.traced
    }

    pub(super) fn add_traced(&mut self, paths: u64) {
        self.traced += paths;
    }

    /// The recorded paths (debug, `BdptDebug::record_paths`), one per job slot at most.
    pub(super) fn path_records(&self, ctx: &Context) -> Result<Vec<PathRecord>, RenderError> {
        let (base, slots) = (
            self.params.record_base as usize,
            self.params.record_slots as usize,
        );
        if slots == 0 {
            return Ok(Vec::new());
        }
        let header = std::mem::size_of::<BdptParams>() as u64;
        let bytes = ctx.download_bytes(&self.vertices)?;
        let vertices: Vec<LightVertex> = bytemuck::pod_collect_to_vec(&bytes[header as usize..]);
        let first = 2 + self.lm as usize;
        Ok(vertices[base..]
            .chunks_exact(slots)
            .filter(|r| r[0].path_vertices > 0)
            .map(|r| PathRecord {
                s: r[0].triangle,
                t: r[0]._pad,
                weight: r[0].b1,
                contribution: r[0].position,
                vertices: r[first..first + r[0].path_vertices as usize]
                    .iter()
                    .map(|v| RecordedVertex {
                        triangle: v.triangle,
                        position: v.position,
                        barycentrics: [v.b1, v.b2],
                    })
                    .collect(),
            })
            .collect())
    }

    /// Per pixel, the light-tracing estimate: the splat sums times pixels / light
    /// subpaths (each splat carries the whole image's importance, docs/bdpt.md).
    pub(super) fn splat_means(&self, ctx: &Context) -> Result<Vec<[f64; 3]>, RenderError> {
        let film: Vec<SplatPixel> = ctx.download(&self.splat)?;
        let scale = if self.traced > 0 {
            self.pixels as f64 / self.traced as f64
        } else {
            0.0
        };
        Ok(film.iter().map(|p| p.value().map(|v| v * scale)).collect())
    }
}

/// A path that strategy (s, t) made, as recorded for tests (`BdptDebug::record_paths`):
/// x_0 (on an emitter) .. x_{k-1}, the camera being x_k (the notation of docs/bdpt.md),
/// and the MIS weight the kernel gave it.
///
/// On the GPU a record is `record_slots` [`LightVertex`] slots per job after the light
/// vertices: slot 0 the header (`path_vertices` = k, 0 while empty; `triangle` = s,
/// `_pad` = t, `b1` = the weight, `position` = the contribution), slot 1 the y_0 of
/// the job's light subpath, slots 2 .. 2 + lm the eye subpath's z_1 .. z_lm (as it
/// goes), then x_0 .. x_{k-1}
/// (`position`, `triangle` in scene order, `b1`, `b2`).
#[derive(Clone, Debug, PartialEq)]
pub struct PathRecord {
    pub s: u32,
    pub t: u32,
    pub weight: f32,
    /// The MIS-weighted contribution to the pixel's estimate (light tracing's before
    /// its pixels / light subpaths scale).
    pub contribution: [f32; 3],
    pub vertices: Vec<RecordedVertex>,
}

/// A surface point of a [`PathRecord`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordedVertex {
    /// Scene-order triangle index.
    pub triangle: u32,
    pub position: [f32; 3],
    pub barycentrics: [f32; 2],
}

/// The header of LIGHT_VERTICES.
fn params(settings: &RenderSettings, plan: &LightPlan) -> BdptParams {
    let debug = settings.bdpt_debug.unwrap_or_default();
    let (s, t) = debug.strategy.unwrap_or((0, 0));
    let stride = vertex_stride(plan.lm);
    let records = record_slots(settings, plan.lm);
    let record_base = if records > 0 { plan.slots * stride } else { 0 };
    BdptParams {
        vertex_stride: stride as u32,
        strategy_s: s,
        strategy_t: t,
        path_length: debug.path_length.unwrap_or(0),
        flags: if debug.unweighted {
            bdpt_flag::UNWEIGHTED
        } else {
            0
        },
        record_base: record_base as u32,
        record_slots: records as u32,
        _pad: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn device(is_cpu: bool, device_local_bytes: u64) -> DeviceInfo {
        DeviceInfo {
            index: 0,
            name: "test".into(),
            device_type: String::new(),
            driver: String::new(),
            api_version: String::new(),
            subgroup_size: 32,
            timestamp_period_ns: 1.0,
            max_storage_buffer_range: u32::MAX as u64,
            max_allocation_bytes: 1 << 40,
            max_texel_buffer_elements: 1 << 27,
            max_workgroup_count_x: 1 << 31,
            device_local_bytes,
            is_cpu,
        }
    }

    #[test]
    fn light_vertices_take_a_share_of_a_gpu_within_one_buffer() {
        let header = std::mem::size_of::<BdptParams>() as u64;
        // An 8 GiB GPU keeps the 1 GiB floor; a 32 GiB one gets its sixteenth.
        assert_eq!(light_vertex_bytes(&device(false, 8 << 30)), 1 << 30);
        assert_eq!(light_vertex_bytes(&device(false, 32 << 30)), 2 << 30);
        // An 80 GiB H100's sixteenth is more than one storage buffer addresses.
        assert_eq!(
            light_vertex_bytes(&device(false, 80 << 30)),
            u32::MAX as u64 - header
        );
        // lavapipe's memory is the host's: a fixed share.
        assert_eq!(light_vertex_bytes(&device(true, 64 << 30)), 128 << 20);
        // A driver whose allocations are smaller than its storage buffers.
        let small = DeviceInfo {
            max_allocation_bytes: 2 << 30,
            ..device(false, 80 << 30)
        };
        assert_eq!(light_vertex_bytes(&small), (2 << 30) - header);
    }
}
