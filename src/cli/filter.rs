//! `render --filter` (the joint bilateral filter's image beside the raw one) and
//! `render --preview-dir` (preview frames at growing intervals): flags and outputs.

use anyhow::{bail, Result};
use clap::{ArgAction, Args};
use pathregen::gpu::Context;
use pathregen::output::{check_writable, Exposure, Image};
use pathregen::render::filter::{FilterParam, InvalidFilterSetting};
use pathregen::render::{Filter, FilterSettings, Guides, PreviewSchedule, Renderer, Session};
use pathregen::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The filter's flags (defaults: `FilterSettings::default()`, chosen by measurement in
/// docs/results/lavapipe/filter.md).
#[derive(Args, Debug, Clone)]
pub struct FilterArgs {
    /// Also write the image through an edge-preserving joint bilateral filter (guided by
    /// the primary hit's normal, depth and albedo) as NAME.filtered.exr, and
    /// NAME.filtered.png beside the PNG. The raw image is written as always.
    #[arg(long)]
    pub filter: bool,
    /// Filter window half-width in pixels.
    #[arg(long, default_value_t = FilterSettings::default().radius, allow_hyphen_values = true)]
    pub filter_radius: u32,
    /// Spatial sigma in pixels.
    #[arg(long, default_value_t = FilterSettings::default().sigma_spatial, allow_hyphen_values = true)]
    pub filter_sigma_spatial: f32,
    /// Sigma of the normal difference |n_p - n_q| (inf: term off).
    #[arg(long, default_value_t = FilterSettings::default().sigma_normal, allow_hyphen_values = true)]
    pub filter_sigma_normal: f32,
    /// Sigma of the relative depth difference (inf: term off).
    #[arg(long, default_value_t = FilterSettings::default().sigma_depth, allow_hyphen_values = true)]
    pub filter_sigma_depth: f32,
    /// Sigma of the albedo difference (inf: term off).
    #[arg(long, default_value_t = FilterSettings::default().sigma_albedo, allow_hyphen_values = true)]
    pub filter_sigma_albedo: f32,
    /// Sigma of the (demodulated) colour difference [default: no colour term; the noisy
    /// colour is a poor guide at low spp].
    #[arg(long, allow_hyphen_values = true)]
    pub filter_sigma_color: Option<f32>,
    /// Filter irradiance (radiance / albedo) and multiply the albedo back.
    #[arg(long, value_name = "BOOL", default_value_t = FilterSettings::default().demodulate, action = ArgAction::Set)]
    pub filter_demodulate: bool,
    /// Window half-width for pixels split by an edge (mixed only with pixels split
    /// alike; 0: left unfiltered).
    #[arg(long, default_value_t = FilterSettings::default().mixed_radius, allow_hyphen_values = true)]
    pub filter_mixed_radius: u32,
}

/// Progressive preview frames.
#[derive(Args, Debug, Clone)]
pub struct PreviewArgs {
    /// Write numbered preview PNGs, raw and filtered, into DIR at render times 0.1, 0.2,
    /// 0.4, ... s, between passes: NNNN-T.TTs-Sspp.png and NNNN-T.TTs-Sspp.filtered.png,
    /// T the real render time of the frame and S its samples per pixel. Passes are sized
    /// to end near each time; a pass longer than an interval shows in T.
    #[arg(long, value_name = "DIR")]
    pub preview_dir: Option<PathBuf>,
}

impl FilterArgs {
    /// The settings, checked, with errors naming the flag.
    pub fn settings(&self) -> Result<FilterSettings> {
        let s = FilterSettings {
            radius: self.filter_radius,
            sigma_spatial: self.filter_sigma_spatial,
            sigma_normal: self.filter_sigma_normal,
            sigma_depth: self.filter_sigma_depth,
            sigma_albedo: self.filter_sigma_albedo,
            sigma_color: self.filter_sigma_color,
            demodulate: self.filter_demodulate,
            mixed_radius: self.filter_mixed_radius,
        };
        if let Err(InvalidFilterSetting { param, message }) = s.validate() {
            let (flag, value) = match param {
                FilterParam::Radius => ("--filter-radius", s.radius.to_string()),
                FilterParam::MixedRadius => ("--filter-mixed-radius", s.mixed_radius.to_string()),
                FilterParam::SigmaSpatial => {
                    ("--filter-sigma-spatial", s.sigma_spatial.to_string())
                }
                FilterParam::SigmaNormal => ("--filter-sigma-normal", s.sigma_normal.to_string()),
                FilterParam::SigmaDepth => ("--filter-sigma-depth", s.sigma_depth.to_string()),
                FilterParam::SigmaAlbedo => ("--filter-sigma-albedo", s.sigma_albedo.to_string()),
                FilterParam::SigmaColor => (
                    "--filter-sigma-color",
                    s.sigma_color.unwrap_or_default().to_string(),
                ),
            };
            bail!("{flag} {value}: {message}");
        }
        Ok(s)
    }
}

/// `out.exr` -> `out.filtered.exr`.
pub fn filtered_path(path: &Path) -> PathBuf {
    super::outputs::with_stem_suffix(path, ".filtered")
}

/// What `render` writes besides the raw image: the filtered image and preview frames.
/// Holds the filter and the guides (traced once, for the render's camera and size);
/// with neither --filter nor --preview-dir it holds nothing and does nothing.
pub struct Extras<'c> {
    filtered: Option<(Filter<'c>, Guides, FilterSettings)>,
    write_filtered: bool,
    previews: Option<Previews>,
}

struct Previews {
    dir: PathBuf,
    schedule: PreviewSchedule,
    exposure: Exposure,
    /// Host time spent taking and writing frames.
    spent: Duration,
}

impl<'c> Extras<'c> {
    /// Checks the flags and that every output can be written, before any rendering.
    pub fn check(
        filter: &FilterArgs,
        preview: &PreviewArgs,
        exr: Option<&Path>,
        png: Option<&Path>,
    ) -> Result<()> {
        filter.settings()?;
        if filter.filter {
            if let Some(e) = exr {
                check_writable(&filtered_path(e))?;
            }
            if let Some(p) = png {
                check_writable(&filtered_path(p))?;
            }
        }
        if let Some(dir) = &preview.preview_dir {
            std::fs::create_dir_all(dir)
                .map_err(|e| anyhow::anyhow!("--preview-dir {}: {e}", dir.display()))?;
            check_writable(&dir.join("0000-0.00s-0spp.png"))?;
        }
        Ok(())
    }

    /// Traces the guides if the filter is used at all.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        filter: &FilterArgs,
        preview: &PreviewArgs,
        ctx: &'c Context,
        renderer: &Renderer,
        scene: &Scene,
        width: u32,
        height: u32,
        exposure: Exposure,
    ) -> Result<Self> {
        let used = filter.filter || preview.preview_dir.is_some();
        let filtered = if used {
            let guides = Guides::trace(renderer, scene, &scene.camera, width, height)?;
            Some((Filter::new(ctx), guides, filter.settings()?))
        } else {
            None
        };
        Ok(Self {
            filtered,
            write_filtered: filter.filter,
            previews: preview.preview_dir.as_ref().map(|dir| Previews {
                dir: dir.clone(),
                schedule: PreviewSchedule::doubling(),
                exposure,
                spent: Duration::ZERO,
            }),
        })
    }

    /// Samples per pixel for the next pass (at most `max`) after `done`: with previews,
    /// about enough to reach the next frame's time (`PreviewSchedule`).
    pub fn max_samples(&self, started: Instant, done: u32, max: u32) -> u32 {
        match &self.previews {
            Some(p) => {
                let t = started.elapsed().as_secs_f64();
                max.min(p.schedule.samples_for_next_pass(t, done))
            }
            None => max,
        }
    }

    /// After each completed pass (`samples` added in `pass_time`): writes a preview
    /// frame if one is due. Only whole passes reach here, so every pixel has the same
    /// samples.
    pub fn after_pass(
        &mut self,
        session: &Session,
        started: Instant,
        pass_time: Duration,
        samples: u32,
    ) -> Result<()> {
        let Some(p) = &mut self.previews else {
            return Ok(());
        };
        p.schedule.pass_done(pass_time.as_secs_f64(), samples);
        let t = started.elapsed().as_secs_f64();
        if !p.schedule.due(t) {
            return Ok(());
        }
        let took = Instant::now();
        let index = p.schedule.taken(t);
        let img = session.image()?;
        let name = format!("{index:04}-{t:.2}s-{}spp", session.samples_per_pixel());
        // The filtered frame at the raw frame's exposure, so that the two compare.
        let stops = p.exposure.stops_for(&img);
        img.write_png(&p.dir.join(format!("{name}.png")), stops)?;
        if let Some((filter, guides, settings)) = &mut self.filtered {
            let f = filter.apply(&img, guides, settings)?;
            f.image
                .write_png(&p.dir.join(format!("{name}.filtered.png")), stops)?;
        }
        p.spent += took.elapsed();
        Ok(())
    }

    /// With --filter: writes the filtered image beside the raw one.
    pub fn write_filtered(
        &mut self,
        img: &Image,
        exr: Option<&Path>,
        png: Option<&Path>,
        exposure: f32,
        metadata: &[(String, String)],
    ) -> Result<()> {
        if !self.write_filtered {
            return Ok(());
        }
        let Some((filter, guides, settings)) = &mut self.filtered else {
            return Ok(());
        };
        let f = filter.apply(img, guides, settings)?;
        let mut meta = metadata.to_vec();
        meta.push(("pathregen:filter".into(), settings.describe()));
        if let Some(exr) = exr {
            let path = filtered_path(exr);
            f.image.write_exr_with_metadata(&path, &meta)?;
            eprintln!(
                "wrote {} ({:.2} ms on the GPU, {:.1} ms in all)",
                path.display(),
                f.gpu_ms,
                f.wall.as_secs_f64() * 1e3
            );
        }
        if let Some(p) = png {
            let path = filtered_path(p);
            f.image.write_png(&path, exposure)?;
            eprintln!("wrote {}", path.display());
        }
        Ok(())
    }

    /// A line on the previews, if any were asked for.
    pub fn print_summary(&self, render_time: Duration) {
        if let Some(p) = &self.previews {
            println!(
                "previews:          {} frames in {}, {:.3} s writing them ({:.1}% of {:.2} s)",
                p.schedule.frames(),
                p.dir.display(),
                p.spent.as_secs_f64(),
                100.0 * p.spent.as_secs_f64() / render_time.as_secs_f64().max(1e-9),
                render_time.as_secs_f64()
            );
        }
    }
}
