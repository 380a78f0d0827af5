//! The scene on the GPU: its buffers, the pipelines built on first use, and the ray
//! kernels (traversal tests, primary-hit AOVs). Integrators (`path_tracer`) start
//! sessions on it.

use super::cut::{cut_depth, CutDepth};
use super::kernels;
use super::layout::{
    DispatchParams, FrameParams, Hit, Light, Material, Ray, Triangle, TriangleShading,
};
use super::shared::{binding as b, material_flag, projection, scene_feature, WORKGROUP_SIZE};
use super::{RenderError, RenderSettings, RenderStats, Session};
use crate::gpu::{BindGroup, Buffer, Context, Kernel};
use crate::output::Image;
use crate::scene::{AlphaMode, Camera, Projection, Scene, SceneBvh, ShadingFeatures};
use std::cell::OnceCell;

/// The scene on the GPU, ready for any number of render sessions.
pub struct Renderer<'c> {
    pub(super) ctx: &'c Context,
    scene: SceneBuffers,
    pub bvh_stats: crate::scene::BvhStats,
    pub rho_s: f64,
    light_count: u32,
    scene_scale: f32,
    /// The features the kernels are specialized to (the scene's, or more).
    pub features: ShadingFeatures,
    /// Pipelines, built on first use and shared by every session (lavapipe compiles
    /// them on creation, which must not land in a measured pass).
    pub(super) kernels: KernelCache,
}

/// What every tracing kernel reads of the scene (bindings BVH_NODES .. LIGHTS).
struct SceneBuffers {
    bvh_nodes: Buffer,
    triangles: Buffer,
    triangle_shading: Buffer,
    materials: Buffer,
    lights: Buffer,
}

/// A pipeline per kernel variant, built on first use.
#[derive(Default)]
pub(super) struct KernelCache {
    pub(super) regenerate_paths: OnceCell<Kernel>,
    pub(super) close_paths: OnceCell<Kernel>,
    pub(super) regenerate_paths_profiled: OnceCell<Kernel>,
    pub(super) close_paths_profiled: OnceCell<Kernel>,
    pub(super) accumulate_film: OnceCell<Kernel>,
    /// BDPT: [regeneration, closing] of light subpaths; of eye subpaths, unprofiled and
    /// profiled.
    pub(super) bdpt_light_paths: [OnceCell<Kernel>; 2],
    pub(super) bdpt_eye_paths: [OnceCell<Kernel>; 2],
    pub(super) bdpt_eye_paths_profiled: [OnceCell<Kernel>; 2],
    trace_closest: OnceCell<Kernel>,
    trace_any: OnceCell<Kernel>,
    primary_aov: OnceCell<Kernel>,
}

pub(super) fn cached(
    cell: &OnceCell<Kernel>,
    make: impl FnOnce() -> crate::gpu::GpuResult<Kernel>,
) -> Result<&Kernel, RenderError> {
    if let Some(k) = cell.get() {
        return Ok(k);
    }
    let k = make()?;
    Ok(cell.get_or_init(|| k))
}

impl<'c> Renderer<'c> {
    /// Builds the BVH of `scene` and uploads everything the kernels read.
    pub fn new(ctx: &'c Context, scene: &Scene) -> Result<Self, RenderError> {
        let bvh = SceneBvh::build(scene);
        Self::with_bvh(ctx, scene, &bvh)
    }

    pub fn with_bvh(ctx: &'c Context, scene: &Scene, bvh: &SceneBvh) -> Result<Self, RenderError> {
        Self::with_features(ctx, scene, bvh, ShadingFeatures::of(scene))
    }

    /// With kernels specialized to `features`, which must include the scene's own
    /// ([`ShadingFeatures::ALL`] measures what specialization saves).
    pub fn with_features(
        ctx: &'c Context,
        scene: &Scene,
        bvh: &SceneBvh,
        features: ShadingFeatures,
    ) -> Result<Self, RenderError> {
        let needed = ShadingFeatures::of(scene);
        if feature_bits(needed) & !feature_bits(features) != 0 {
            return Err(RenderError::Settings(format!(
                "kernels specialized to '{features}' cannot render a scene that needs '{needed}'"
            )));
        }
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
                    c0: t.colors[0].into(),
                    c1: t.colors[1].into(),
                    c2: t.colors[2].into(),
                }
            })
            .collect();
        let materials: Vec<Material> = scene
            .materials
            .iter()
            .map(|m| {
                let mut flags = 0;
                if m.double_sided {
                    flags |= material_flag::DOUBLE_SIDED;
                }
                let alpha_cutoff = match m.alpha_mode {
                    AlphaMode::Opaque => 0.0,
                    AlphaMode::Mask { cutoff } => {
                        flags |= material_flag::ALPHA_MASK;
                        cutoff
                    }
                    AlphaMode::Blend => {
                        flags |= material_flag::ALPHA_BLEND;
                        0.0
                    }
                };
                Material {
                    base_color: m.base_color.into(),
                    alpha: m.alpha,
                    emission: m.emission.into(),
                    metallic: m.metallic,
                    specular_color: m.specular_color.into(),
                    roughness: m.roughness,
                    ior: m.ior,
                    specular: m.specular,
                    transmission: m.transmission,
                    alpha_cutoff,
                    normal_scale: m.normal_scale,
                    flags,
                    base_color_texture: -1,
                    metallic_roughness_texture: -1,
                    normal_texture: -1,
                    emissive_texture: -1,
                    reflectance: m.reflectance(),
                    _pad: 0,
                }
            })
            .collect();
        let node_bytes: &[u8] = bytemuck::cast_slice(bvh.nodes());
        let scene_bytes = node_bytes.len() as u64
            + (triangles.len() * std::mem::size_of::<Triangle>()) as u64
            + (shading.len() * std::mem::size_of::<TriangleShading>()) as u64;
        check_fits(ctx, "scene", scene_bytes)?;
        let scene_buffers = SceneBuffers {
            bvh_nodes: ctx.create_buffer_with("bvh nodes", node_bytes)?,
            triangles: ctx.create_buffer_with("triangles", &triangles)?,
            triangle_shading: ctx.create_buffer_with("triangle shading", &shading)?,
            materials: ctx.create_buffer_with("materials", &materials)?,
            lights: ctx.create_buffer_with("lights", &lights)?,
        };
        Ok(Self {
            ctx,
            scene: scene_buffers,
            bvh_stats: bvh.stats,
            rho_s: scene.mean_reflectance(),
            light_count: lights.len() as u32,
            scene_scale: scene.extent(),
            features,
            kernels: KernelCache::default(),
        })
    }

    /// lm for this scene and cut fraction c.
    pub fn cut_depth(&self, c: f64) -> Result<CutDepth, RenderError> {
        cut_depth(self.rho_s, c).map_err(RenderError::Settings)
    }

    pub(super) fn frame_params(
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
            .ok_or_else(|| RenderError::Settings("the camera is degenerate (target at its position, up along the view, a field of view outside (0, 180) degrees, or an orthographic extent that is not positive)".into()))?;
        let orthographic = matches!(camera.projection, Projection::Orthographic { .. });
        Ok(FrameParams {
            camera_origin: camera.position.into(),
            camera_forward: forward.into(),
            camera_right: right.into(),
            camera_up: up.into(),
            lens_radius: if orthographic {
                0.0
            } else {
                camera.aperture_radius.max(0.0)
            },
            focus_distance: camera.focus_distance,
            scene_scale: self.scene_scale,
            width,
            height,
            max_depth,
            light_count: self.light_count,
            seed,
            flags,
            lanes_per_pass: width * height,
            projection: if orthographic {
                projection::ORTHOGRAPHIC
            } else {
                projection::PERSPECTIVE
            },
        })
    }

    /// The frame and scene buffers at their binding slots.
    pub(super) fn scene_bindings<'a>(&'a self, frame: &'a Buffer) -> Vec<(u32, &'a Buffer)> {
        let s = &self.scene;
        vec![
            (b::FRAME, frame),
            (b::BVH_NODES, &s.bvh_nodes),
            (b::TRIANGLES, &s.triangles),
            (b::TRIANGLE_SHADING, &s.triangle_shading),
            (b::MATERIALS, &s.materials),
            (b::LIGHTS, &s.lights),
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
        let cell = if any_hit {
            &self.kernels.trace_any
        } else {
            &self.kernels.trace_closest
        };
        let kernel = cached(cell, || {
            kernels::trace_rays(ctx, any_hit, feature_bits(self.features))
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
        let kernel = cached(&self.kernels.primary_aov, || {
            kernels::primary_aov(ctx, feature_bits(self.features))
        })?;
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

/// `scene_feature` bits of `f`: the SCENE_FEATURES specialization constant.
pub(super) fn feature_bits(f: ShadingFeatures) -> u32 {
    use scene_feature as s;
    [
        (f.textures, s::TEXTURES),
        (f.normal_maps, s::NORMAL_MAPS),
        (f.specular, s::SPECULAR),
        (f.alpha, s::ALPHA),
        (f.punctual_lights, s::PUNCTUAL_LIGHTS),
        (f.transmission, s::TRANSMISSION),
        (f.environment, s::ENVIRONMENT),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .fold(0, |bits, (_, bit)| bits | bit)
}

pub(super) fn groups(lanes: u64) -> u32 {
    lanes.div_ceil(WORKGROUP_SIZE as u64) as u32
}

/// Errors before any allocation if `bytes` cannot fit one storage buffer or the device.
pub(super) fn check_fits(ctx: &Context, what: &str, bytes: u64) -> Result<(), RenderError> {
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
