//! Generated scenes of a chosen size for the scaling benchmark: the built-in Cornell
//! box (its light, walls and camera) filled with a lattice of tessellated spheres, so
//! rays bounce among many small triangles as in a detailed interior.

use super::{cornell_box, Scene, SceneTriangle};
use glam::Vec3;

/// A deterministic stream of uniform numbers (a 64-bit LCG, Knuth's MMIX constants) for
/// generated scenes, rays and tests: the same seed gives the same sequence everywhere.
#[derive(Clone, Debug)]
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number, uniform in [0, 1) at 24-bit resolution.
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }

    /// A uniform direction, by rejection from the unit ball.
    pub fn unit_vector(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.next_f32() * 2.0 - 1.0,
                self.next_f32() * 2.0 - 1.0,
                self.next_f32() * 2.0 - 1.0,
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// Triangles of a UV sphere of `segments` around and `segments / 2` rings.
fn sphere_triangles(segments: u32) -> usize {
    let rings = (segments / 2).max(2) as usize;
    // Two triangles per quad, one at each pole row.
    segments as usize * (2 * rings - 2)
}

fn push_sphere(
    out: &mut Vec<SceneTriangle>,
    centre: Vec3,
    radius: f32,
    segments: u32,
    material: u32,
) {
    let rings = (segments / 2).max(2);
    let point = |ring: u32, seg: u32| {
        let theta = std::f32::consts::PI * ring as f32 / rings as f32;
        let phi = std::f32::consts::TAU * seg as f32 / segments as f32;
        Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        )
    };
    for ring in 0..rings {
        for seg in 0..segments {
            let (a, b) = (point(ring, seg), point(ring, seg + 1));
            let (c, d) = (point(ring + 1, seg), point(ring + 1, seg + 1));
            // Counter-clockwise seen from outside; degenerate pole triangles skipped.
            let mut tri = |p: [Vec3; 3]| {
                out.push(SceneTriangle {
                    positions: p.map(|n| centre + n * radius),
                    normals: p,
                    colors: [Vec3::ONE; 3],
                    material,
                })
            };
            if ring > 0 {
                tri([a, b, c]);
            }
            if ring + 1 < rings {
                tri([b, d, c]);
            }
        }
    }
}

/// The Cornell box with spheres totalling about `triangles` triangles (at least the
/// box's own 36 and one small sphere) in a k x k x k lattice over the lower box.
pub fn sphere_lattice(triangles: usize) -> Scene {
    let mut scene = cornell_box();
    let budget = triangles.saturating_sub(scene.triangles.len()).max(64);
    // About 2000 triangles a sphere, fewer spheres with finer ones for small budgets.
    let segments = ((budget as f64 / 2.0).sqrt().clamp(8.0, 32.0)) as u32;
    let per_sphere = sphere_triangles(segments);
    let count = budget.div_ceil(per_sphere).max(1);
    let k = (count as f64).cbrt().ceil() as usize;
    let cell = 1.6 / k as f32;
    let radius = 0.42 * cell;
    let mut tris = std::mem::take(&mut scene.triangles);
    tris.reserve(count * per_sphere);
    let white = 1; // the box's white material
    'outer: for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                if tris.len() >= triangles.max(36 + per_sphere) {
                    break 'outer;
                }
                let c = Vec3::new(-0.8, -0.95, -0.8)
                    + Vec3::new(i as f32 + 0.5, j as f32 * 0.7 + 0.5, l as f32 + 0.5) * cell;
                push_sphere(&mut tris, c, radius, segments, white);
            }
        }
    }
    let mut out = Scene::new(
        &format!("sphere-lattice-{triangles}"),
        tris,
        scene.materials.clone(),
        Some(scene.camera),
    );
    out.cameras = scene.cameras.clone();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_sizes_are_near_the_request() {
        for n in [1_000usize, 10_000, 100_000] {
            let s = sphere_lattice(n);
            let got = s.triangles.len();
            assert!(got >= n && got < n + 2100, "{n}: {got}");
            assert_eq!(s.lights.len(), 2, "the box's light stays");
        }
    }
}
