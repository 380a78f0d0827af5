//! An edge-preserving joint (cross) bilateral filter for a noisy render (issue #12).
//!
//! A pixel becomes the weighted mean of the pixels of a (2r+1)² window around it, the
//! weight a spatial Gaussian times range Gaussians on the differences of the *guides*
//! of the two pixels: the normal, relative depth and albedo of their pixel-centre
//! primary hits (Eisemann and Durand 2004, Petschnigg et al. 2004: "joint" or "cross"
//! bilateral). The guides are noise-free, so the weights do not follow the noise of a
//! 1-spp image the way the colour's would; a colour term is available but off by
//! default (docs/results/lavapipe/filter.md measures it). Pixels mix only within one
//! class: misses, non-emitting surfaces, and each emitter apart; a pixel whose
//! footprint straddles an edge (found with 2x2 sub-pixel rays) mixes only with pixels
//! split the same way, since its colour belongs to both sides. With `demodulate` the
//! filter averages irradiance (radiance / albedo) and multiplies the albedo back.
//!
//! Filtering trades variance for bias: it helps at low spp and hurts once the raw
//! image is good (the filter.md tables). The raw image is never replaced.
//!
//! Nothing is compiled or dispatched until [`Filter::apply`] runs: the pipelines are
//! built on first use, one per specialization (demodulation, colour term).

use super::kernels;
use super::layout::{FilterDispatchParams, FilterGuide, Hit};
use super::renderer::check_image_size;
use super::shared::{binding as b, guide_class, FILTER_TILE};
use super::{RenderError, Renderer};
use crate::gpu::{BindGroup, Buffer, Context, Kernel};
use crate::output::Image;
use crate::scene::{Camera, Scene};
use std::cell::OnceCell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Largest window half-width: (2r+1)² = 4225 taps a pixel.
pub const MAX_RADIUS: u32 = 32;

/// Smallest range or spatial sigma: below it `1 / (2 sigma^2)` overflows to infinity
/// and `inf * 0` would poison the weights with NaN.
pub const MIN_SIGMA: f32 = 1e-6;

/// How strongly to filter. A sigma of `f32::INFINITY` switches its term off.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterSettings {
    /// Half-width of the square window in pixels.
    pub radius: u32,
    /// Standard deviation of the spatial Gaussian, in pixels.
    pub sigma_spatial: f32,
    /// Of the length of the difference of the two unit normals (0 to 2; 0.1 is about
    /// 6 degrees).
    pub sigma_normal: f32,
    /// Of the depth difference relative to the centre pixel's depth.
    pub sigma_depth: f32,
    /// Of the length of the RGB albedo difference.
    pub sigma_albedo: f32,
    /// Of the length of the (demodulated) colour difference; `None`: no colour term.
    pub sigma_color: Option<f32>,
    /// Filter irradiance (radiance / albedo) and multiply the albedo back.
    pub demodulate: bool,
    /// Window half-width for a pixel split by an edge, which mixes only with pixels
    /// split alike; its spatial sigma is half this (0: such pixels stay as they are).
    pub mixed_radius: u32,
}

impl Default for FilterSettings {
    /// Chosen by `pathregen filter-study --sweep` on four scenes at 1 to 64 spp
    /// (docs/results/lavapipe/filter.md): each setting varied alone around these, the
    /// geometric mean of filtered / raw RMSE is within 1 % of its lowest, except the
    /// mixed radius (3 or 4 gain 2.5 % at low spp but bring the ceiling lamp at 64 spp
    /// to 0.89 and 0.99 of the raw error).
    fn default() -> Self {
        Self {
            radius: 6,
            sigma_spatial: 3.0,
            sigma_normal: 0.1,
            sigma_depth: 0.02,
            sigma_albedo: 0.02,
            sigma_color: None,
            demodulate: true,
            mixed_radius: 2,
        }
    }
}

/// Which setting of [`FilterSettings`] an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterParam {
    Radius,
    MixedRadius,
    SigmaSpatial,
    SigmaNormal,
    SigmaDepth,
    SigmaAlbedo,
    SigmaColor,
}

impl FilterParam {
    pub fn name(self) -> &'static str {
        match self {
            FilterParam::Radius => "radius",
            FilterParam::MixedRadius => "mixed_radius",
            FilterParam::SigmaSpatial => "sigma_spatial",
            FilterParam::SigmaNormal => "sigma_normal",
            FilterParam::SigmaDepth => "sigma_depth",
            FilterParam::SigmaAlbedo => "sigma_albedo",
            FilterParam::SigmaColor => "sigma_color",
        }
    }
}

/// A filter setting out of its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("filter {}: {message}", param.name())]
pub struct InvalidFilterSetting {
    pub param: FilterParam,
    pub message: String,
}

impl FilterSettings {
    pub fn validate(&self) -> Result<(), InvalidFilterSetting> {
        for (param, r) in [
            (FilterParam::Radius, self.radius),
            (FilterParam::MixedRadius, self.mixed_radius),
        ] {
            if r > MAX_RADIUS {
                return Err(InvalidFilterSetting {
                    param,
                    message: format!("{r} is more than {MAX_RADIUS} pixels"),
                });
            }
        }
        let sigmas = [
            (FilterParam::SigmaSpatial, Some(self.sigma_spatial)),
            (FilterParam::SigmaNormal, Some(self.sigma_normal)),
            (FilterParam::SigmaDepth, Some(self.sigma_depth)),
            (FilterParam::SigmaAlbedo, Some(self.sigma_albedo)),
            (FilterParam::SigmaColor, self.sigma_color),
        ];
        for (param, sigma) in sigmas {
            if let Some(s) = sigma {
                if s.is_nan() || s < MIN_SIGMA {
                    return Err(InvalidFilterSetting {
                        param,
                        message: format!(
                            "{s} must be at least {MIN_SIGMA} (inf switches the term off)"
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// One line for logs and EXR headers.
    pub fn describe(&self) -> String {
        format!(
            "joint bilateral: radius {} sigma_spatial {} sigma_normal {} sigma_depth {} sigma_albedo {} sigma_color {} demodulate {} mixed_radius {}",
            self.radius,
            self.sigma_spatial,
            self.sigma_normal,
            self.sigma_depth,
            self.sigma_albedo,
            self.sigma_color
                .map_or_else(|| "off".to_string(), |s| s.to_string()),
            self.demodulate,
            self.mixed_radius
        )
    }

    fn push(&self, width: u32, height: u32, tiles_x: u32) -> FilterDispatchParams {
        // exp(-d² / (2 sigma²)); an infinite sigma gives k = 0, the term off.
        let k = |sigma: f32| 1.0 / (2.0 * sigma * sigma);
        FilterDispatchParams {
            width,
            height,
            radius: self.radius,
            tiles_x,
            tile_offset: 0,
            k_spatial: k(self.sigma_spatial),
            k_normal: k(self.sigma_normal),
            k_depth: k(self.sigma_depth),
            k_albedo: k(self.sigma_albedo),
            k_color: self.sigma_color.map_or(0.0, k),
            mixed_radius: self.mixed_radius,
            // Only the centre is in a window of radius 0: any k will do, but not inf.
            k_spatial_mixed: if self.mixed_radius == 0 {
                0.0
            } else {
                k(self.mixed_radius as f32 / 2.0)
            },
        }
    }
}

static NEXT_GUIDES_ID: AtomicU64 = AtomicU64::new(1);

/// The filter's guides of every pixel, made once per camera and image size.
#[derive(Clone, Debug)]
pub struct Guides {
    width: u32,
    height: u32,
    texels: Vec<FilterGuide>,
    /// Tells a [`Filter`] whether it holds these guides on the GPU already.
    id: u64,
}

impl Guides {
    /// Traces one pixel-centre ray per pixel and makes the guides of its hits, then four
    /// more per pixel (a 2x2 grid) to mark the pixels whose footprint straddles an edge.
    pub fn trace(
        renderer: &Renderer,
        scene: &Scene,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let hits = primary_hits(renderer, camera, width, height)?;
        let mut guides = Self::from_primary_hits(scene, &hits, width, height)?;
        let (w2, h2) = (width.saturating_mul(2), height.saturating_mul(2));
        let sub = primary_hits(renderer, camera, w2, h2)?;
        guides.mark_mixed(scene, &sub)?;
        Ok(guides)
    }

    /// Flags `guide_class::MIXED` on every pixel whose footprint may straddle an edge:
    /// one of its 2x2 sub-pixel hits (`sub_hits`, a primary AOV at twice the width and
    /// height) differs from its centre guide by the thresholds of [`Self::edges`]
    /// (which ones go into the class, bits `SPLIT_SHIFT..`), or a pixel of its 3x3
    /// block is of another class. Call it once, on guides made from centre hits.
    pub fn mark_mixed(&mut self, scene: &Scene, sub_hits: &[Hit]) -> Result<(), RenderError> {
        let (w, h) = (self.width as usize, self.height as usize);
        if sub_hits.len() != 4 * w * h {
            return Err(RenderError::Settings(format!(
                "{} sub-pixel hits for a {w}x{h} image (needs {})",
                sub_hits.len(),
                4 * w * h
            )));
        }
        let centre = self.texels.clone();
        for y in 0..h {
            for x in 0..w {
                let c = &centre[y * w + x];
                let mut split = 0u32;
                for (k, (i, j)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                    let s = guide_of(scene, &sub_hits[(2 * y + j) * 2 * w + 2 * x + i]);
                    if differs(c, &s) {
                        split |= 1 << k;
                    }
                }
                // A class edge (a light's outline, a silhouette against a miss) can
                // cover a sliver of the pixel that no sub-pixel ray sees, and its
                // contrast is the largest: mark both sides of it outright.
                let beside_class_edge = (y.saturating_sub(1)..(y + 2).min(h)).any(|qy| {
                    (x.saturating_sub(1)..(x + 2).min(w))
                        .any(|qx| centre[qy * w + qx].guide_class != c.guide_class)
                });
                if split != 0 || beside_class_edge {
                    self.texels[y * w + x].guide_class |=
                        guide_class::MIXED | split << guide_class::SPLIT_SHIFT;
                }
            }
        }
        // New contents: a filter holding the old ones uploads these.
        self.id = NEXT_GUIDES_ID.fetch_add(1, Ordering::Relaxed);
        Ok(())
    }

    /// The guides of pixel-centre hits (`Renderer::primary_aov`): normal, depth, the
    /// material's base colour, and the class (miss, surface, emitter + material).
    pub fn from_primary_hits(
        scene: &Scene,
        hits: &[Hit],
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let texels = hits.iter().map(|h| guide_of(scene, h)).collect();
        Self::from_texels(width, height, texels)
    }

    /// Guides given pixel by pixel, row 0 at the top.
    pub fn from_texels(
        width: u32,
        height: u32,
        texels: Vec<FilterGuide>,
    ) -> Result<Self, RenderError> {
        if texels.len() as u64 != width as u64 * height as u64 {
            return Err(RenderError::Settings(format!(
                "{} guides for a {width}x{height} image",
                texels.len()
            )));
        }
        Ok(Self {
            width,
            height,
            texels,
            id: NEXT_GUIDES_ID.fetch_add(1, Ordering::Relaxed),
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn texels(&self) -> &[FilterGuide] {
        &self.texels
    }

    /// Pixels next to a discontinuity of the guides: a pixel of their 3x3 block is of
    /// another class, or its normal differs by more than 0.1 (about 6 degrees), its
    /// depth by more than 2 %, or its albedo by more than 0.01. Where the filter can
    /// hurt most: a pixel there averages colours across the edge while its guide,
    /// from the pixel centre, sees one side only.
    pub fn edges(&self) -> Vec<bool> {
        let (w, h) = (self.width as i64, self.height as i64);
        let g = &self.texels;
        let mut out = vec![false; g.len()];
        for y in 0..h {
            for x in 0..w {
                let p = &g[(y * w + x) as usize];
                out[(y * w + x) as usize] = (-1..=1).any(|dy| {
                    (-1..=1).any(|dx| {
                        let (qx, qy) = (x + dx, y + dy);
                        qx >= 0
                            && qy >= 0
                            && qx < w
                            && qy < h
                            && differs(p, &g[(qy * w + qx) as usize])
                    })
                });
            }
        }
        out
    }
}

/// `Renderer::primary_aov` in bands of rows of at most 32 MiB of hits each, so a
/// large image (or the 2x2 sub-pixel grid of one) fits the device's buffers.
fn primary_hits(
    renderer: &Renderer,
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<Vec<Hit>, RenderError> {
    const BAND_BYTES: u64 = 32 << 20;
    if width == 0 || height == 0 {
        return renderer.primary_aov(camera, width, height); // names the bad size
    }
    let row_bytes = width as u64 * std::mem::size_of::<Hit>() as u64;
    let band = (BAND_BYTES / row_bytes.max(1)).clamp(1, height as u64) as u32;
    let mut hits = Vec::with_capacity(width as usize * height as usize);
    let mut row = 0;
    while row < height {
        let end = (row + band).min(height);
        hits.extend(renderer.primary_aov_rows(camera, width, height, row..end)?);
        row = end;
    }
    Ok(hits)
}

/// Whether two guides lie on two sides of an edge (the thresholds of `Guides::edges`);
/// the MIXED flags are ignored.
fn differs(a: &FilterGuide, b: &FilterGuide) -> bool {
    let d2 = |x: [f32; 3], y: [f32; 3]| (0..3).map(|c| (x[c] - y[c]) * (x[c] - y[c])).sum::<f32>();
    let (ca, cb) = (
        a.guide_class & !guide_class::FLAGS,
        b.guide_class & !guide_class::FLAGS,
    );
    ca != cb
        || (ca != guide_class::MISS
            && (d2(a.normal, b.normal) > 0.01
                || (a.depth - b.depth).abs() > 0.02 * a.depth.max(b.depth)
                || d2(a.albedo, b.albedo) > 1e-4))
}

/// The guide of one primary hit: normal, depth, the material's base colour and class.
fn guide_of(scene: &Scene, h: &Hit) -> FilterGuide {
    let Some(t) = scene.triangles.get(h.triangle as usize) else {
        return miss_guide();
    };
    let Some(m) = scene.materials.get(t.material as usize) else {
        return miss_guide();
    };
    let albedo = m
        .base_color
        .to_array()
        .map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
    FilterGuide {
        normal: h.normal,
        depth: h.t,
        albedo,
        guide_class: if m.is_emissive() {
            // Below the flag bits for any material count a glTF can hold (2^27).
            (guide_class::EMITTER + t.material) & !guide_class::FLAGS
        } else {
            guide_class::SURFACE
        },
    }
}

fn miss_guide() -> FilterGuide {
    FilterGuide {
        normal: [0.0; 3],
        depth: 1.0,
        albedo: [1.0; 3],
        guide_class: guide_class::MISS,
    }
}

/// A filtered image and what it cost.
#[derive(Clone, Debug)]
pub struct Filtered {
    pub image: Image,
    /// GPU time of the filter's dispatches (timestamps).
    pub gpu_ms: f64,
    /// Host time of the whole call: upload, dispatch, download.
    pub wall: Duration,
}

/// The filter's pipelines (built on first use) and its GPU buffers (kept for the
/// next image of the same size).
pub struct Filter<'c> {
    ctx: &'c Context,
    /// Indexed by demodulate + 2 * colour term.
    kernels: [OnceCell<Kernel>; 4],
    buffers: Option<FilterBuffers>,
}

struct FilterBuffers {
    pixels: u64,
    group: BindGroup,
    input: Buffer,
    guides: Buffer,
    output: Buffer,
    /// `Guides::id` of what `guides` holds.
    guides_id: u64,
}

impl FilterBuffers {
    fn new(ctx: &Context, kernel: &Kernel, pixels: u64) -> Result<Self, RenderError> {
        let bytes = pixels * std::mem::size_of::<[f32; 3]>() as u64;
        let input = ctx.create_buffer("filter input", bytes)?;
        let output = ctx.create_buffer("filter output", bytes)?;
        let guides = ctx.create_buffer(
            "filter guides",
            pixels * std::mem::size_of::<FilterGuide>() as u64,
        )?;
        // The four specializations have identically defined set layouts, so one
        // descriptor set serves them all (Vulkan's layout compatibility).
        let group = ctx.bind_group(
            kernel,
            &[
                (b::FILTER_INPUT, &input),
                (b::FILTER_GUIDES, &guides),
                (b::FILTER_OUTPUT, &output),
            ],
        )?;
        Ok(Self {
            pixels,
            group,
            input,
            guides,
            output,
            guides_id: 0,
        })
    }
}

impl<'c> Filter<'c> {
    /// A filter on `ctx`. Builds nothing: the first [`Self::apply`] compiles the pipeline.
    pub fn new(ctx: &'c Context) -> Self {
        Self {
            ctx,
            kernels: Default::default(),
            buffers: None,
        }
    }

    /// Filters `image` under `guides` (same size). The image must be finite.
    pub fn apply(
        &mut self,
        image: &Image,
        guides: &Guides,
        settings: &FilterSettings,
    ) -> Result<Filtered, RenderError> {
        settings.validate()?;
        let (w, h) = (image.width, image.height);
        if (w, h) != (guides.width, guides.height) {
            return Err(RenderError::Settings(format!(
                "the image is {w}x{h} but its guides are {}x{}",
                guides.width, guides.height
            )));
        }
        check_image_size(self.ctx, w, h, std::mem::size_of::<FilterGuide>() as u64)?;
        let started = Instant::now();
        let ctx = self.ctx;
        let color = settings.sigma_color.is_some();
        let cell = &self.kernels[settings.demodulate as usize + 2 * color as usize];
        let kernel = match cell.get() {
            Some(k) => k,
            None => {
                let k = kernels::bilateral_filter(ctx, settings.demodulate, color)?;
                cell.get_or_init(|| k)
            }
        };
        let pixels = w as u64 * h as u64;
        let bufs = match &mut self.buffers {
            Some(b) if b.pixels == pixels => b,
            slot => {
                *slot = None; // free the old ones first
                slot.insert(FilterBuffers::new(ctx, kernel, pixels)?)
            }
        };
        if bufs.guides_id != guides.id {
            ctx.upload(&bufs.guides, 0, bytemuck::cast_slice(&guides.texels))?;
            bufs.guides_id = guides.id;
        }
        ctx.upload(&bufs.input, 0, bytemuck::cast_slice(&image.pixels))?;
        let tiles_x = w.div_ceil(FILTER_TILE);
        let tiles = tiles_x as u64 * h.div_ceil(FILTER_TILE) as u64;
        let max_groups = ctx.info().max_workgroup_count_x.max(1) as u64;
        let base = settings.push(w, h, tiles_x);
        let group = &bufs.group;
        let timings = ctx.submit(|rec| {
            rec.timed("bilateral_filter", |rec| {
                let mut offset = 0u64;
                while offset < tiles {
                    let n = (tiles - offset).min(max_groups);
                    let push = FilterDispatchParams {
                        tile_offset: offset as u32,
                        ..base
                    };
                    rec.dispatch(kernel, group, bytemuck::bytes_of(&push), n as u32);
                    offset += n;
                }
            });
            Ok(())
        })?;
        let pixels_out: Vec<[f32; 3]> = ctx.download(&bufs.output)?;
        Ok(Filtered {
            image: Image {
                width: w,
                height: h,
                pixels: pixels_out,
            },
            gpu_ms: timings.ms("bilateral_filter"),
            wall: started.elapsed(),
        })
    }
}
