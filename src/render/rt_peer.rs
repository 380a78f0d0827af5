//! The driver-rt benchmark peer (issue #13): the rays that `trace_rays` traces through
//! our CWBVH, traced instead through the driver's own acceleration structure
//! (VK_KHR_acceleration_structure + VK_KHR_ray_tracing_pipeline) over the same
//! triangles in the same order, and timed the same way (GPU timestamps around one
//! launch of every ray, repeated). It writes the same hit records, so
//! [`HitAgreement`] can tell whether both traversals saw the same scene.
//!
//! Only for measurement: nothing renders with it, and a context without the driver's
//! ray tracing (lavapipe, or one opened without `GpuOptions::ray_tracing`) has no peer.

use super::kernels;
use super::layout::{DispatchParams, Hit, Ray, Triangle, SENTINEL};
use super::renderer::{check_fits, gpu_triangles};
use super::repetition::{repeat, Repeated, Repetition};
use super::shared::binding as b;
use super::RenderError;
use crate::gpu::{Buffer, Context, RayTracingKernel, RayTracingSupport, TriangleAccel};
use crate::scene::SceneBvh;

/// The driver's acceleration structure of a scene and the pipeline that traces it.
pub struct RtPeer<'c> {
    ctx: &'c Context,
    accel: TriangleAccel,
    kernel: RayTracingKernel,
    /// BVH-order positions: the build's vertices and what hits take normals from.
    triangles: Buffer,
    /// The scene-order index of each BVH-order triangle (what a hit record names).
    sources: Buffer,
}

/// What the driver's acceleration structure cost to build (GPU time) and holds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PeerBuild {
    pub triangles: usize,
    pub blas_build_ms: f64,
    pub tlas_build_ms: f64,
    /// Bytes of the bottom and top levels as built (not compacted).
    pub blas_bytes: u64,
    pub tlas_bytes: u64,
}

impl<'c> RtPeer<'c> {
    /// Builds the driver's acceleration structure of `bvh`'s triangles in its order
    /// (the order our traversal reads them in), and the peer's pipeline. `Ok(None)`
    /// where the context has no driver ray tracing ([`Context::ray_tracing_support`]
    /// says why).
    pub fn new(ctx: &'c Context, bvh: &SceneBvh) -> Result<Option<Self>, RenderError> {
        if *ctx.ray_tracing_support() != RayTracingSupport::Enabled {
            return Ok(None);
        }
        let count = bvh.positions.len();
        if count == 0 || count > u32::MAX as usize / 3 {
            return Err(RenderError::Settings(format!(
                "the driver-rt peer needs between 1 and {} triangles, not {count}",
                u32::MAX / 3
            )));
        }
        let triangles = gpu_triangles(bvh);
        check_fits(
            ctx,
            "the driver-rt triangles",
            std::mem::size_of_val(triangles.as_slice()) as u64,
        )?;
        let triangles = ctx.create_accel_input_with("driver-rt triangles", &triangles)?;
        let sources = ctx.create_buffer_with("driver-rt triangle sources", &bvh.order)?;
        let accel = ctx.build_triangle_accel(
            "driver-rt scene",
            &triangles,
            count as u32,
            (std::mem::size_of::<Triangle>() / 3) as u64,
        )?;
        let kernel = kernels::driver_rt_trace_rays(ctx)?;
        Ok(Some(Self {
            ctx,
            accel,
            kernel,
            triangles,
            sources,
        }))
    }

    pub fn build(&self) -> PeerBuild {
        PeerBuild {
            triangles: (self.triangles.size() / std::mem::size_of::<Triangle>() as u64) as usize,
            blas_build_ms: self.accel.blas_build_ms,
            tlas_build_ms: self.accel.tlas_build_ms,
            blas_bytes: self.accel.blas_bytes(),
            tlas_bytes: self.accel.tlas_bytes(),
        }
    }

    /// As `Renderer::trace_rays_repeated` (closest hit): uploads `rays` once, traces
    /// all of them in one launch, repeated as `rep` says, and returns the hits of the
    /// last launch and each launch's GPU milliseconds.
    pub fn trace(
        &self,
        rays: &[Ray],
        rep: Repetition,
    ) -> Result<(Vec<Hit>, Repeated), RenderError> {
        let ctx = self.ctx;
        check_fits(ctx, "rays", std::mem::size_of_val(rays) as u64)?;
        let (width, height) = self.kernel.launch_size(rays.len() as u64)?;
        let ray_buf = ctx.create_buffer_with("driver-rt rays", rays)?;
        let hits = ctx.create_buffer(
            "driver-rt hits",
            (rays.len() * std::mem::size_of::<Hit>()) as u64,
        )?;
        ctx.fill_buffer(&hits, SENTINEL)?;
        let group = self.kernel.bind(
            &self.accel,
            &[
                (b::RAYS, &ray_buf),
                (b::HITS, &hits),
                (b::TRIANGLES, &self.triangles),
                (b::TRIANGLE_SOURCE, &self.sources),
            ],
        )?;
        let push = DispatchParams {
            lane_count: rays.len() as u32,
            ..Default::default()
        };
        let name = self.kernel.name();
        let times = repeat(rep, || {
            let t = ctx.submit(|rec| {
                rec.timed(name, |rec| {
                    rec.trace_rays(
                        &self.kernel,
                        &group,
                        bytemuck::bytes_of(&push),
                        width,
                        height,
                    )
                })
            })?;
            Ok(t.ms(name))
        })?;
        Ok((ctx.download::<Hit>(&hits)?, times))
    }
}

/// How far two traversals of the same rays agree (ours against the driver's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HitAgreement {
    /// Rays compared (the longer list's length: a missing record disagrees).
    pub rays: usize,
    /// Rays both call a hit, or both a miss.
    pub hit_miss: usize,
    /// Rays both call a hit.
    pub both_hit: usize,
    /// Of those, rays that name the same triangle.
    pub same_triangle: usize,
    /// Of those, rays whose distances differ by at most 1e-4 relative.
    pub same_distance: usize,
    /// Records of either list never written (still the sentinel: t is NaN).
    pub unwritten: usize,
}

impl HitAgreement {
    /// Compares hit records ray by ray.
    pub fn of(ours: &[Hit], peer: &[Hit]) -> Self {
        let is_hit = |h: &Hit| h.triangle != u32::MAX;
        let mut a = HitAgreement {
            rays: ours.len().max(peer.len()),
            ..Default::default()
        };
        for (o, p) in ours.iter().zip(peer) {
            if o.t.is_nan() || p.t.is_nan() {
                a.unwritten += 1;
                continue;
            }
            if is_hit(o) != is_hit(p) {
                continue;
            }
            a.hit_miss += 1;
            if is_hit(o) {
                a.both_hit += 1;
                if o.triangle == p.triangle {
                    a.same_triangle += 1;
                }
                if (o.t - p.t).abs() <= 1e-4 * o.t.abs().max(p.t.abs()).max(1e-30) {
                    a.same_distance += 1;
                }
            }
        }
        a
    }

    /// The fraction of rays whose hit or miss agrees.
    pub fn hit_miss_fraction(&self) -> f64 {
        self.hit_miss as f64 / self.rays.max(1) as f64
    }

    /// Of the rays both call a hit, the fraction on the same triangle.
    pub fn same_triangle_fraction(&self) -> f64 {
        self.same_triangle as f64 / self.both_hit.max(1) as f64
    }

    /// Of the rays both call a hit, the fraction at the same distance.
    pub fn same_distance_fraction(&self) -> f64 {
        self.same_distance as f64 / self.both_hit.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit(t: f32, triangle: u32) -> Hit {
        Hit {
            t,
            triangle,
            ..Default::default()
        }
    }

    #[test]
    fn agreement_counts_hits_misses_triangles_and_distances() {
        let miss = hit(f32::INFINITY, u32::MAX);
        let ours = [
            hit(1.0, 3),
            hit(2.0, 4),
            miss,
            miss,
            hit(5.0, 1),
            hit(1.0, 2),
        ];
        let peer = [
            hit(1.0, 3),
            hit(2.0, 5), // another triangle at the same distance (an edge)
            miss,
            hit(7.0, 9), // we missed, the driver hit
            hit(5.1, 1), // same triangle, other distance
            Hit {
                t: f32::from_bits(SENTINEL),
                triangle: SENTINEL,
                ..Default::default()
            },
        ];
        let a = HitAgreement::of(&ours, &peer);
        assert_eq!(
            a,
            HitAgreement {
                rays: 6,
                hit_miss: 4,
                both_hit: 3,
                same_triangle: 2,
                same_distance: 2,
                unwritten: 1,
            }
        );
        assert!((a.hit_miss_fraction() - 4.0 / 6.0).abs() < 1e-12);
        assert!((a.same_triangle_fraction() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(HitAgreement::of(&ours, &ours[..5]).rays, 6);
    }
}
