//! Automatic framing of a scene without a camera: from inside when the scene encloses the
//! middle of its bounds (a building, a room), else from outside.
//!
//! The test casts rays on the CPU from probe points (the bounds' centre, then points
//! along the longest horizontal axis and lower down) in directions spread evenly over the
//! sphere, with the same watertight triangle test as the GPU, by brute force over the
//! triangles (no BVH: the loader stays independent of the BVH builder) within a fixed
//! budget of ray-triangle tests. A probe is inside when most rays hit the front of a
//! surface and few a back (from inside a solid object, such as a ball, every ray meets
//! a back face: no place to look from). The camera then stands on the longer horizontal
//! axis through the probe, looking at the farther wall that faces it, a third of the way
//! up from the floor.

use super::bvh::{intersect_triangle, WatertightRay};
use super::{Camera, Projection, SceneTriangle};
use glam::Vec3;

/// Rays per probe point (fewer for scenes so large that the budget runs out).
const PROBE_RAYS: usize = 256;
/// Fewest rays per probe for which the test is still worth making.
const MIN_PROBE_RAYS: usize = 32;
/// Ray-triangle tests the whole test may make (about a second on one core).
const TEST_BUDGET: usize = 1 << 27;
/// Share of rays that must hit a front face for a probe to be inside.
const INSIDE_FRACTION: f32 = 0.6;
/// Height of a camera placed inside, as a fraction of floor to ceiling.
const EYE_HEIGHT: f32 = 0.35;
/// Vertical field of view of a camera placed inside.
const INSIDE_YFOV_DEGREES: f32 = 60.0;

/// How an automatic camera was placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Framing {
    /// Inside: from `probe`, `front_fraction` of the rays hit the front of a surface;
    /// the camera stands on the longest horizontal axis through it, looking along it.
    Inside { probe: Vec3, front_fraction: f32 },
    /// Outside, on +z of the bounds: no probe saw enough front faces (the best saw
    /// `front_fraction`), or the scene is too large to test (`tested` false).
    Outside { front_fraction: f32, tested: bool },
}

/// What the rays from one probe point found.
struct Probe {
    point: Vec3,
    front: usize,
    back: usize,
    rays: usize,
}

impl Probe {
    fn front_fraction(&self) -> f32 {
        self.front as f32 / self.rays.max(1) as f32
    }
    fn inside(&self) -> bool {
        self.front_fraction() >= INSIDE_FRACTION && self.back * 4 < self.rays
    }
}

/// `n` unit directions spread evenly over the sphere (a Fibonacci lattice).
fn sphere_directions(n: usize) -> Vec<Vec3> {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = golden * i as f32;
            Vec3::new(r * phi.cos(), y, r * phi.sin())
        })
        .collect()
}

/// Closest hit along a ray: (distance, whether the ray meets the front of the surface,
/// by the geometric normal). Both sides of a double-sided material render, but a room is
/// modelled with its faces towards the inside and a solid object with its faces out,
/// whatever its material says; so the normal tells which side the probe is on.
fn closest_hit(triangles: &[SceneTriangle], origin: Vec3, direction: Vec3) -> Option<(f32, bool)> {
    let ray = WatertightRay::new(origin, direction);
    let mut best: Option<(f32, usize)> = None;
    for (i, t) in triangles.iter().enumerate() {
        let tmax = best.map_or(f32::INFINITY, |b| b.0);
        // Extreme coordinates can overflow the test to a non-finite distance: no hit.
        if let Some(d) = intersect_triangle(&ray, &t.positions, 0.0, tmax).filter(|d| d.is_finite())
        {
            best = Some((d, i));
        }
    }
    best.map(|(d, i)| (d, triangles[i].geometric_normal().dot(direction) < 0.0))
}

/// Distance from `p` (inside the bounds) along the axis direction `d` to their edge.
fn exit_distance(p: Vec3, d: Vec3, (lo, hi): (Vec3, Vec3)) -> f32 {
    (0..3)
        .filter(|&k| d[k] != 0.0)
        .map(|k| (if d[k] > 0.0 { hi[k] } else { lo[k] } - p[k]) / d[k])
        .fold(f32::INFINITY, f32::min)
}

fn probe(triangles: &[SceneTriangle], point: Vec3, directions: &[Vec3]) -> Probe {
    let mut p = Probe {
        point,
        front: 0,
        back: 0,
        rays: directions.len(),
    };
    for &d in directions {
        match closest_hit(triangles, point, d) {
            Some((_, true)) => p.front += 1,
            Some((_, false)) => p.back += 1,
            None => {}
        }
    }
    p
}

/// The camera for a scene without one, and how it was placed.
pub fn frame(triangles: &[SceneTriangle], bounds: (Vec3, Vec3)) -> (Camera, Framing) {
    let outside = |front_fraction, tested| {
        (
            Camera::framing(bounds),
            Framing::Outside {
                front_fraction,
                tested,
            },
        )
    };
    let (lo, hi) = bounds;
    let size = hi - lo;
    if triangles.is_empty() || !size.is_finite() || size.max_element() <= 0.0 {
        return outside(0.0, false);
    }
    let centre = (lo + hi) * 0.5;
    // Up is +y (glTF); the longer horizontal axis first.
    let horizontal = if size.x >= size.z {
        [Vec3::X, Vec3::Z]
    } else {
        [Vec3::Z, Vec3::X]
    };
    let along = size.dot(horizontal[0]);
    let candidates = [
        centre,
        centre - horizontal[0] * along * 0.25,
        centre + horizontal[0] * along * 0.25,
        centre - Vec3::Y * size.y * 0.25,
    ];
    let rays = (TEST_BUDGET / (triangles.len() * candidates.len())).min(PROBE_RAYS);
    if rays < MIN_PROBE_RAYS {
        return outside(0.0, false);
    }
    let directions = sphere_directions(rays);
    let mut best: Option<Probe> = None;
    for point in candidates {
        let p = probe(triangles, point, &directions);
        let inside = p.inside();
        if best
            .as_ref()
            .is_none_or(|b| p.front_fraction() > b.front_fraction())
        {
            best = Some(p);
        }
        if inside {
            break;
        }
    }
    let best_fraction = best.as_ref().map_or(0.0, Probe::front_fraction);
    let Some(best) = best.filter(Probe::inside) else {
        return outside(best_fraction, true);
    };
    let hit = |from: Vec3, d: Vec3| closest_hit(triangles, from, d);
    // Look at the farther of the walls facing the probe along the longer horizontal
    // axis (else the other one): not out of an open side, as of a Cornell box.
    let facing = |d: Vec3| hit(best.point, d).filter(|h| h.1).map(|h| (d, h.0));
    let (look, ahead) = horizontal
        .iter()
        .find_map(|&a| match (facing(a), facing(-a)) {
            (Some(p), Some(n)) => Some(if p.1 >= n.1 { p } else { n }),
            (p, n) => p.or(n),
        })
        .unwrap_or((
            horizontal[0],
            exit_distance(best.point, horizontal[0], bounds),
        ));
    // Stand near what is behind (the edge of the bounds where that side is open).
    let behind =
        hit(best.point, -look).map_or_else(|| exit_distance(best.point, -look, bounds), |h| h.0);
    let mut position = best.point - look * behind * 0.8;
    // At a third of the height between floor and ceiling, level.
    if let (Some(down), Some(up)) = (hit(position, -Vec3::Y), hit(position, Vec3::Y)) {
        position.y += (down.0 + up.0) * EYE_HEIGHT - down.0;
    }
    let distance = ahead + behind * 0.8;
    if !position.is_finite() || !distance.is_finite() || distance <= 0.0 {
        return outside(best.front_fraction(), true);
    }
    let camera = Camera {
        position,
        target: position + look * distance,
        up: Vec3::Y,
        yfov: INSIDE_YFOV_DEGREES.to_radians(),
        aperture_radius: 0.0,
        focus_distance: distance,
        projection: Projection::Perspective,
    };
    (
        camera,
        Framing::Inside {
            probe: best.point,
            front_fraction: best.front_fraction(),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(tris: &mut Vec<SceneTriangle>, o: Vec3, u: Vec3, v: Vec3) {
        for positions in [[o, o + u, o + u + v], [o, o + u + v, o + v]] {
            tris.push(SceneTriangle {
                positions,
                normals: [Vec3::ZERO; 3],
                colors: [Vec3::ONE; 3],
                material: 0,
            });
        }
    }

    /// A box [-w,w] x [-1,1] x [-1,1], faces towards +inward or outward.
    fn room(w: f32, inward: bool) -> Vec<SceneTriangle> {
        let mut t = Vec::new();
        let (x, y, z) = (Vec3::X * 2.0 * w, Vec3::Y * 2.0, Vec3::Z * 2.0);
        let lo = Vec3::new(-w, -1.0, -1.0);
        let hi = Vec3::new(w, 1.0, 1.0);
        // (corner, u, v) with u x v pointing inwards.
        for (o, u, v) in [
            (lo, z, x),
            (hi, -x, -z),
            (lo, x, y),
            (hi, -y, -x),
            (lo, y, z),
            (hi, -z, -y),
        ] {
            if inward {
                quad(&mut t, o, u, v);
            } else {
                quad(&mut t, o, v, u);
            }
        }
        t
    }

    fn bounds(t: &[SceneTriangle]) -> (Vec3, Vec3) {
        let ps = t.iter().flat_map(|t| t.positions);
        let lo = ps.clone().fold(Vec3::INFINITY, Vec3::min);
        (lo, ps.fold(Vec3::NEG_INFINITY, Vec3::max))
    }

    #[test]
    fn a_closed_room_is_framed_from_inside_along_its_length() {
        let t = room(3.0, true);
        let (c, f) = frame(&t, bounds(&t));
        let Framing::Inside { front_fraction, .. } = f else {
            panic!("{f:?}");
        };
        assert!(front_fraction > 0.99, "{f:?}");
        assert!(c.position.abs().max_element() < 3.0, "{c:?}");
        let forward = (c.target - c.position).normalize();
        assert!(forward.x.abs() > 0.99, "looks along x: {forward}");
    }

    #[test]
    fn a_solid_object_or_an_open_surface_is_framed_from_outside() {
        let closed = room(1.0, false);
        let (_, f) = frame(&closed, bounds(&closed));
        assert!(matches!(f, Framing::Outside { tested: true, .. }), "{f:?}");
        let mut floor = Vec::new();
        quad(
            &mut floor,
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::Z * 2.0,
            Vec3::X * 2.0,
        );
        let (c, f) = frame(&floor, bounds(&floor));
        assert!(matches!(f, Framing::Outside { .. }), "{f:?}");
        assert!(c.position.z > 1.0, "{c:?}");
    }
}
