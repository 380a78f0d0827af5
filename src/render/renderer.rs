//! The scene on the GPU: its buffers, the pipelines built on first use, and the ray
//! kernels (traversal tests, primary-hit AOVs). Integrators (`path_tracer`) start
//! sessions on it.

use super::cut::{cut_depth, CutDepth};
use super::emitters::EmitterTables;
use super::kernels::{self, Profiling};
use super::layout::{
    DispatchParams, FrameParams, Hit, Material, Ray, TextureRef, Triangle, TriangleShading,
    TriangleUvs,
};
use super::path_tracer::ResidentMeasure;
use super::repetition::{repeat, Repeated, Repetition};
use super::shared::{
    binding as b, material_flag, projection, scene_feature, texture_flag, WORKGROUP_SIZE,
};
use super::{RenderError, RenderSettings, RenderStats, Session};
use crate::gpu::{BindGroup, Buffer, Context, Kernel};
use crate::output::Image;
use crate::scene::{
    AlphaMode, Camera, Projection, Scene, SceneBvh, ShadingFeatures, TriangleUv, Wrap,
};
use std::cell::{Cell, OnceCell};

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
    /// Bytes of the BVH nodes, triangles and shading records on the GPU.
    scene_bytes: u64,
    /// Pipelines, built on first use and shared by every session (lavapipe compiles
    /// them on creation, which must not land in a measured pass).
    pub(super) kernels: KernelCache,
    /// PR's resident lanes as first measured, for the regeneration kernel unprofiled
    /// and profiled (`ResidentLanes::FirstBatch`).
    pub(super) resident_measure: [Cell<Option<ResidentMeasure>>; 2],
}

/// What the tracing kernels read of the scene (bindings BVH_NODES .. LIGHTS,
/// TEXTURE_REFS, TEXTURES, TRIANGLE_UVS, and the emitters of `trace_paths`:
/// PUNCTUAL_LIGHTS, ENVIRONMENT_MAP, ENVIRONMENT_TABLES); each at least a few bytes
/// when the scene has none, so every set is complete.
struct SceneBuffers {
    bvh_nodes: Buffer,
    triangles: Buffer,
    triangle_shading: Buffer,
    materials: Buffer,
    lights: Buffer,
    /// One-element stand-ins when the scene has no textures (and no alpha or normal
    /// maps for the UVs), which the kernels then never read.
    texture_refs: Buffer,
    triangle_uvs: Buffer,
    /// Every texel of the scene's textures (one white texel when there are none).
    texels: Buffer,
    punctual_lights: Buffer,
    environment_map: Buffer,
    environment_tables: Buffer,
}

/// A pipeline per kernel variant, built on first use (the megakernels through
/// `Renderer::eye_path_kernel` and `light_path_kernel`).
#[derive(Default)]
pub(super) struct KernelCache {
    regenerate_paths: OnceCell<Kernel>,
    close_paths: OnceCell<Kernel>,
    regenerate_paths_profiled: OnceCell<Kernel>,
    close_paths_profiled: OnceCell<Kernel>,
    /// [regeneration, closing] by `CycleCounts::bits` (1 to 3).
    paths_cycles: [[OnceCell<Kernel>; 2]; 4],
    pub(super) accumulate_film: OnceCell<Kernel>,
    /// BDPT: [regeneration, closing] of light subpaths; of eye subpaths, unprofiled and
    /// profiled.
    bdpt_light_paths: [OnceCell<Kernel>; 2],
    bdpt_eye_paths: [OnceCell<Kernel>; 2],
    bdpt_eye_paths_profiled: [OnceCell<Kernel>; 2],
    /// The wavefront's stage kernels, indexed by `wave::GENERATE` .. `wave::ROTATE`.
    pub(super) wavefront: [OnceCell<Kernel>; super::shared::wave::STAGES as usize],
    /// `trace_rays`: closest hit, any hit, and both with persistent refilling lanes.
    trace_closest: OnceCell<Kernel>,
    trace_any: OnceCell<Kernel>,
    trace_closest_refill: OnceCell<Kernel>,
    trace_any_refill: OnceCell<Kernel>,
    primary_aov: OnceCell<Kernel>,
    pub(super) debug_stall: OnceCell<Kernel>,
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
        if bvh.stats.stack_entries > super::shared::MAX_BVH_STACK {
            return Err(RenderError::TooLarge(format!(
                "the scene's BVH ({} levels deep) can need {} entries of traversal stack; the GPU kernels hold at most {}",
                bvh.stats.depth,
                bvh.stats.stack_entries,
                super::shared::MAX_BVH_STACK
            )));
        }
        let mut slot_of = vec![0u32; scene.triangles.len()];
        for (slot, &tri) in bvh.order.iter().enumerate() {
            slot_of[tri as usize] = slot as u32;
        }
        let emitters = EmitterTables::new(scene, &slot_of);
        let light_pdf_area = &emitters.light_pdf_area;
        let triangles = gpu_triangles(bvh);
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
                    _pad: [0; 3],
                }
            })
            .collect();
        let (texels, texel_offsets) = pack_texels(scene);
        let mut texture_refs: Vec<TextureRef> = Vec::new();
        let mut bad_texture = None;
        let mut slot = |r: &Option<crate::scene::TextureRef>| -> i32 {
            let Some(r) = r else { return -1 };
            let Some(tex) = scene.textures.get(r.texture as usize) else {
                bad_texture = Some(r.texture);
                return -1;
            };
            let (m0, m1, offset) = r.transform.matrix();
            texture_refs.push(TextureRef {
                texel_offset: texel_offsets[r.texture as usize],
                width: tex.width,
                height: tex.height,
                flags: texture_flags(tex),
                texcoord: r.texcoord.min(1),
                m0: m0.into(),
                m1: m1.into(),
                offset: offset.into(),
                _pad: 0,
            });
            texture_refs.len() as i32 - 1
        };
        let materials: Vec<Material> = scene
            .materials
            .iter()
            .map(|m| {
                let mut flags = 0;
                if m.double_sided {
                    flags |= material_flag::DOUBLE_SIDED;
                }
                if m.is_volume() {
                    // Paths inside a closed solid reach its surfaces from the back.
                    flags |= material_flag::VOLUME | material_flag::DOUBLE_SIDED;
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
                    base_color_texture: slot(&m.base_color_texture),
                    metallic_roughness_texture: slot(&m.metallic_roughness_texture),
                    normal_texture: slot(&m.normal_texture),
                    emissive_texture: slot(&m.emissive_texture),
                    reflectance: m.reflectance(),
                    absorption: m.absorption().into(),
                    _pad: [0; 2],
                }
            })
            .collect();
        if let Some(bad) = bad_texture {
            return Err(RenderError::Settings(format!(
                "a material samples texture {bad} of {}",
                scene.textures.len()
            )));
        }
        // Texture coordinates, tangents and vertex alpha: only where a kernel reads them.
        let needs_uvs = features.textures || features.normal_maps || features.alpha;
        let uvs: Vec<TriangleUvs> = if needs_uvs {
            bvh.order
                .iter()
                .map(|&i| {
                    let t = scene
                        .triangle_uvs
                        .get(i as usize)
                        .copied()
                        .unwrap_or_default();
                    triangle_uvs(&t)
                })
                .collect()
        } else {
            vec![TriangleUvs::default()]
        };
        if texture_refs.is_empty() {
            texture_refs.push(TextureRef::default());
        }
        let node_bytes: &[u8] = bytemuck::cast_slice(bvh.nodes());
        let scene_bytes = node_bytes.len() as u64
            + (triangles.len() * std::mem::size_of::<Triangle>()) as u64
            + (shading.len() * std::mem::size_of::<TriangleShading>()) as u64;
        check_fits(ctx, "scene", scene_bytes)?;
        check_fits(
            ctx,
            "triangle uvs",
            (uvs.len() * std::mem::size_of::<TriangleUvs>()) as u64,
        )?;
        check_fits(ctx, "the scene's textures", (texels.len() * 4) as u64)?;
        check_fits(
            ctx,
            "the environment map",
            (emitters.environment_texels.len() * 12) as u64,
        )?;
        let scene_buffers = SceneBuffers {
            bvh_nodes: ctx.create_buffer_with("bvh nodes", node_bytes)?,
            triangles: ctx.create_buffer_with("triangles", &triangles)?,
            triangle_shading: ctx.create_buffer_with("triangle shading", &shading)?,
            materials: ctx.create_buffer_with("materials", &materials)?,
            texture_refs: ctx.create_buffer_with("texture refs", &texture_refs)?,
            triangle_uvs: ctx.create_buffer_with("triangle uvs", &uvs)?,
            texels: ctx.create_buffer_with("texels", &texels)?,
            lights: ctx.create_buffer_with("lights", &emitters.lights)?,
            punctual_lights: ctx.create_buffer_with("punctual lights", &emitters.punctual)?,
            environment_map: ctx
                .create_buffer_with("environment map", &emitters.environment_texels)?,
            environment_tables: ctx
                .create_buffer_with("environment tables", &emitters.environment_tables)?,
        };
        Ok(Self {
            ctx,
            scene: scene_buffers,
            bvh_stats: bvh.stats,
            rho_s: scene.mean_reflectance(),
            light_count: emitters.lights.len() as u32,
            scene_scale: scene.extent(),
            features,
            scene_bytes,
            kernels: KernelCache::default(),
            resident_measure: Default::default(),
        })
    }

    /// What this scene's kernels are specialized to: its shading features, the
    /// traversal stack its BVH can need (`shared::BVH_STACK_SIZE` at the least), and the
    /// traversal's pass (`Context::traversal_if_if`).
    pub(super) fn specialization(&self) -> kernels::SceneSpecialization {
        kernels::SceneSpecialization {
            features: feature_bits(self.features),
            stack_entries: self
                .bvh_stats
                .stack_entries
                .max(super::shared::BVH_STACK_SIZE),
            if_if: self.ctx.traversal_if_if(),
        }
    }

    /// Bytes of the scene's BVH nodes, triangles and shading records on the GPU.
    pub fn scene_bytes(&self) -> u64 {
        self.scene_bytes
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

    /// The frame and scene buffers at their binding slots (a kernel binds those it
    /// declares).
    pub(super) fn scene_bindings<'a>(&'a self, frame: &'a Buffer) -> Vec<(u32, &'a Buffer)> {
        let s = &self.scene;
        vec![
            (b::FRAME, frame),
            (b::BVH_NODES, &s.bvh_nodes),
            (b::TRIANGLES, &s.triangles),
            (b::TRIANGLE_SHADING, &s.triangle_shading),
            (b::MATERIALS, &s.materials),
            (b::LIGHTS, &s.lights),
            (b::TEXTURE_REFS, &s.texture_refs),
            (b::TEXTURES, &s.texels),
            (b::TRIANGLE_UVS, &s.triangle_uvs),
            (b::PUNCTUAL_LIGHTS, &s.punctual_lights),
            (b::ENVIRONMENT_MAP, &s.environment_map),
            (b::ENVIRONMENT_TABLES, &s.environment_tables),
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

    /// The eye-path megakernel of the path tracer (`bdpt` false) or of BDPT: the
    /// regeneration (§3.1) or the closing/NO pipeline, unprofiled or profiled (BDPT's
    /// with no cycle profile: it takes `Profiling::Lanes` for it).
    pub(super) fn eye_path_kernel(
        &self,
        bdpt: bool,
        regenerate: bool,
        profile: Profiling,
    ) -> Result<&Kernel, RenderError> {
        let (ctx, f, c) = (self.ctx, self.specialization(), &self.kernels);
        let i = usize::from(!regenerate);
        if bdpt {
            let profiled = profile != Profiling::Off;
            let cells = match profiled {
                true => &c.bdpt_eye_paths_profiled,
                false => &c.bdpt_eye_paths,
            };
            return cached(&cells[i], || {
                kernels::bdpt_trace_eye_paths(ctx, regenerate, profiled, f)
            });
        }
        let cell = match (regenerate, profile) {
            (true, Profiling::Off) => &c.regenerate_paths,
            (false, Profiling::Off) => &c.close_paths,
            (true, Profiling::Lanes) => &c.regenerate_paths_profiled,
            (false, Profiling::Lanes) => &c.close_paths_profiled,
            (_, Profiling::Cycles(counts)) => &c.paths_cycles[counts.bits() as usize & 3][i],
        };
        cached(cell, || kernels::trace_paths(ctx, regenerate, profile, f))
    }

    /// BDPT's light-subpath kernel, with regeneration (PR) or without.
    pub(super) fn light_path_kernel(&self, regenerate: bool) -> Result<&Kernel, RenderError> {
        let (ctx, f) = (self.ctx, self.specialization());
        let cell = &self.kernels.bdpt_light_paths[usize::from(!regenerate)];
        cached(cell, || kernels::bdpt_trace_light_paths(ctx, regenerate, f))
    }

    /// `trace_rays`: closest or any hit, one lane per ray or refilling lanes.
    fn trace_rays_kernel(&self, any_hit: bool, refill: bool) -> Result<&Kernel, RenderError> {
        let (ctx, f) = (self.ctx, self.specialization());
        let cell = match (any_hit, refill) {
            (true, false) => &self.kernels.trace_any,
            (false, false) => &self.kernels.trace_closest,
            (true, true) => &self.kernels.trace_any_refill,
            (false, true) => &self.kernels.trace_closest_refill,
        };
        cached(cell, || kernels::trace_rays(ctx, any_hit, refill, f))
    }

    /// The driver's statistics (registers, spills, instructions) of every tracing
    /// kernel as specialized for this scene, building them if needed: the path
    /// tracer's and BDPT's megakernels, BDPT's light subpaths, the wavefront's stages
    /// (on GPUs: a CPU device's refilling lanes depend on the render) and trace_rays.
    /// Empty, and nothing built, where the context does not report them
    /// (`Context::reports_kernel_statistics`).
    pub fn kernel_statistics(
        &self,
    ) -> Result<Vec<(String, Vec<crate::gpu::KernelExecutable>)>, RenderError> {
        if !self.ctx.reports_kernel_statistics() {
            return Ok(Vec::new());
        }
        let mut list = Vec::new();
        for bdpt in [false, true] {
            for regenerate in [true, false] {
                list.push(self.eye_path_kernel(bdpt, regenerate, Profiling::Off)?);
            }
        }
        for regenerate in [true, false] {
            list.push(self.light_path_kernel(regenerate)?);
        }
        if !self.ctx.info().is_cpu {
            list.extend(super::wavefront::stage_kernels(
                self,
                super::wavefront::GPU_REFILL_LANES,
            )?);
        }
        for (any_hit, refill) in [(false, false), (true, false), (false, true), (true, true)] {
            list.push(self.trace_rays_kernel(any_hit, refill)?);
        }
        let mut out = Vec::new();
        for k in list {
            if let Some(exes) = k.statistics()? {
                out.push((k.name().to_string(), exes));
            }
        }
        Ok(out)
    }

    /// Traces `rays` (closest or any hit) and returns the hits and the GPU milliseconds.
    pub fn trace_rays(&self, rays: &[Ray], any_hit: bool) -> Result<(Vec<Hit>, f64), RenderError> {
        let (hits, t) =
            self.trace_rays_repeated(rays, any_hit, Repetition::cold(1), TraceLaunch::LanePerRay)?;
        Ok((hits, t.ms[0]))
    }

    /// Uploads `rays` once and traces all of them in one dispatch, repeated as `rep`
    /// says: the hits and each dispatch's GPU milliseconds, for benchmarks.
    pub fn trace_rays_repeated(
        &self,
        rays: &[Ray],
        any_hit: bool,
        rep: Repetition,
        launch: TraceLaunch,
    ) -> Result<(Vec<Hit>, Repeated), RenderError> {
        let ctx = self.ctx;
        let refill = matches!(launch, TraceLaunch::Persistent { .. });
        let kernel = self.trace_rays_kernel(any_hit, refill)?;
        let frame = ctx.create_buffer_with(
            "frame",
            &[FrameParams {
                scene_scale: self.scene_scale,
                ..Default::default()
            }],
        )?;
        check_fits(ctx, "rays", std::mem::size_of_val(rays) as u64)?;
        let ray_buf = ctx.create_buffer_with("rays", rays)?;
        let hits = ctx.create_buffer("hits", (rays.len() * std::mem::size_of::<Hit>()) as u64)?;
        ctx.fill_buffer(&hits, super::layout::SENTINEL)?;
        let next_ray = ctx.create_buffer("ray fetch", 4)?;
        let mut bindings = self.scene_bindings(&frame);
        bindings.push((b::RAYS, &ray_buf));
        bindings.push((b::HITS, &hits));
        bindings.push((b::RAY_FETCH, &next_ray));
        let group = ctx.bind_group(kernel, &bindings)?;
        let max_lanes = ctx.info().max_workgroup_count_x as u64 * WORKGROUP_SIZE as u64;
        let items = rays.len() as u64;
        let (lanes, rays_per_lane) = match launch {
            TraceLaunch::LanePerRay => (items, 0),
            TraceLaunch::Persistent { lanes } if ctx.info().is_cpu => {
                cpu_persistent_lanes(items, lanes as u64, max_lanes)
            }
            TraceLaunch::Persistent { lanes } => (lanes.max(1) as u64, 0),
        };
        let launched = groups(lanes.min(items).min(max_lanes));
        let push = DispatchParams {
            lane_count: rays.len() as u32,
            rays_per_lane,
            ..Default::default()
        };
        let times = repeat(rep, || {
            let t = ctx.submit(|rec| {
                rec.fill(&next_ray, 0);
                rec.timed(kernel.name(), |rec| {
                    rec.dispatch(kernel, &group, bytemuck::bytes_of(&push), launched)
                });
                Ok(())
            })?;
            Ok(t.ms(kernel.name()))
        })?;
        Ok((ctx.download::<Hit>(&hits)?, times))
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
            kernels::primary_aov(ctx, self.specialization())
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

/// Runs a one-invocation-per-item kernel over items `first .. first + n` in dispatches
/// of at most 4M lanes (the workgroup-count limit), whose outputs start at index 0 of
/// their buffer (`pixel_offset = first`); returns the GPU milliseconds.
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

/// The GPU record of a triangle's texture coordinates, tangents and vertex alpha.
fn triangle_uvs(t: &TriangleUv) -> TriangleUvs {
    TriangleUvs {
        uv0: t.uv[0].map(|v| v.into()),
        uv1: t.uv[1].map(|v| v.into()),
        t0: t.tangents[0].into(),
        t1: t.tangents[1].into(),
        t2: t.tangents[2].into(),
        alpha: t.alpha,
        _pad: 0,
    }
}

/// Every texel of the scene's textures, RGBA8 packed little-endian in a u32, one
/// texture after another, and where each starts (one white texel when there are none,
/// as a buffer may not be empty).
fn pack_texels(scene: &Scene) -> (Vec<u32>, Vec<u32>) {
    let mut texels = Vec::new();
    let mut offsets = Vec::with_capacity(scene.textures.len());
    for t in &scene.textures {
        offsets.push(texels.len() as u32);
        texels.extend(t.rgba8.iter().map(|p| u32::from_le_bytes(*p)));
    }
    if texels.is_empty() {
        texels.push(u32::MAX);
    }
    // Whole 16-byte texels, for reading as a texel buffer (glsl/scene.glsl texel_word).
    texels.resize(texels.len().next_multiple_of(4), 0);
    (texels, offsets)
}

/// `texture_flag` bits of a texture: sRGB, nearest, wrap modes.
fn texture_flags(t: &crate::scene::Texture) -> u32 {
    use texture_flag as f;
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => f::WRAP_REPEAT,
        Wrap::MirroredRepeat => f::WRAP_MIRRORED_REPEAT,
        Wrap::ClampToEdge => f::WRAP_CLAMP,
    };
    let mut flags =
        wrap(t.sampler.wrap_s) << f::WRAP_S_SHIFT | wrap(t.sampler.wrap_t) << f::WRAP_T_SHIFT;
    if t.srgb {
        flags |= f::SRGB;
    }
    if !t.sampler.mag_linear {
        flags |= f::NEAREST;
    }
    flags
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

/// The most rays a persistent lane traces on a CPU device (trace_rays and the
/// wavefront's trace stages): some hundreds of traversal steps each stay far below
/// llvmpipe's 65 535 loop iterations an invocation.
const CPU_RAYS_PER_PERSISTENT_LANE: u64 = 16;

/// Persistent lanes for `items` rays on a CPU device, at least `lanes` and at most
/// `max_lanes` of them: how many, and the most rays each may take
/// (`DispatchParams::rays_per_lane`), CPU_RAYS_PER_PERSISTENT_LANE where `max_lanes`
/// allows, so that together they take all. llvmpipe stops a shader's loops after 65 535
/// iterations in all, and runs a workgroup's subgroups one after another, so that
/// without the cap its first subgroup would drain the pool.
pub(super) fn cpu_persistent_lanes(items: u64, lanes: u64, max_lanes: u64) -> (u64, u32) {
    let lanes = lanes
        .max(items.div_ceil(CPU_RAYS_PER_PERSISTENT_LANE))
        .clamp(1, max_lanes.max(1));
    (lanes, items.div_ceil(lanes) as u32)
}

/// How `Renderer::trace_rays_repeated` spreads rays over lanes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceLaunch {
    /// One lane per ray (grid-stride past the workgroup-count limit).
    LanePerRay,
    /// Persistent threads: `lanes` lanes that replace terminated rays inside the
    /// traversal loop, a subgroup claiming rays from a global counter once a quarter of
    /// its lanes are idle (Aila and Laine 2009, §4).
    Persistent { lanes: u32 },
}

/// The BVH-order triangles as the GPU reads them (binding TRIANGLES).
pub fn gpu_triangles(bvh: &crate::scene::SceneBvh) -> Vec<Triangle> {
    bvh.positions
        .iter()
        .map(|p| Triangle {
            v0: p[0].extend(0.0).into(),
            v1: p[1].extend(0.0).into(),
            v2: p[2].extend(0.0).into(),
        })
        .collect()
}

pub(super) fn groups(lanes: u64) -> u32 {
    lanes.div_ceil(WORKGROUP_SIZE as u64) as u32
}

/// Errors before any allocation if `bytes` cannot fit one storage buffer or the device.
pub(super) fn check_fits(ctx: &Context, what: &str, bytes: u64) -> Result<(), RenderError> {
    let info = ctx.info();
    let limit = info
        .max_storage_buffer_range
        .min(info.max_allocation_bytes)
        .min(info.device_local_bytes);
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
