//! The BVH: obvhs's compressed wide BVH8 (CWBVH, Ylitie et al. 2017) built on the host,
//! and the CPU twin of the GPU traversal (glsl/bvh.glsl) for difftests: obvhs's own
//! traversal with the same watertight triangle test (Woop, Benthin, Wald 2013).

use super::Scene;
use glam::{Vec3, Vec3A};
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use std::time::{Duration, Instant};

/// How the CWBVH is built: an obvhs preset, which spends build time on tree quality,
/// and the largest leaf.
///
/// Measured (docs/results/gpu/h100-wave8, h200-wave9), PR Mrays/s:
/// - `Slow` against `Medium` on an H100: +10.9% on the Cornell box, +7.6% on Sibenik,
///   +5.0% on Sponza and +3-4% on the 1M and 10M-triangle lattices, for 2.1-2.5x the
///   build time (1M triangles 1.3 -> 2.4 s on 2 cores).
/// - `VerySlow` against `Slow` on an H200: +6.2% on Sponza, +1.2% on Sibenik, -0.5% on
///   the Cornell box, for 2.3-3x the build time (on 2 cores: Sibenik 0.15 -> 0.36 s,
///   200k triangles 0.38 -> 0.89 s, 500k 1.2 -> 3.6 s).
/// - Leaves of at most 2 triangles: within 1% of 3; of 1: up to 37% slower.
///
/// So the default, [`BvhBuild::for_triangles`], takes `VerySlow` up to
/// [`VERY_SLOW_BUILD_MAX_TRIANGLES`] and `Slow` up to [`SLOW_BUILD_MAX_TRIANGLES`],
/// where each adds at most about half a second to a 2-core build, and `Medium` above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhBuild {
    pub preset: BvhPreset,
    /// The most triangles a CWBVH leaf holds, 1 to 3 (obvhs's collapse weighs each
    /// against the node it would save by its SAH).
    pub leaf_triangles: u32,
}

/// obvhs's build presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BvhPreset {
    /// obvhs `medium_build`: PLOC with a medium search and some reinsertion.
    Medium,
    /// obvhs `slow_build`: a wider PLOC search, more reinsertion, and large triangles
    /// split into several references first (a triangle may then sit in several leaves).
    Slow,
    /// obvhs `very_slow_build`: `Slow`'s splits, reinsertion over every node, and a
    /// medium PLOC search.
    VerySlow,
}

/// The largest scene [`BvhBuild::for_triangles`] builds with [`BvhPreset::VerySlow`].
pub const VERY_SLOW_BUILD_MAX_TRIANGLES: usize = 200_000;

/// The largest scene [`BvhBuild::for_triangles`] builds with [`BvhPreset::Slow`].
pub const SLOW_BUILD_MAX_TRIANGLES: usize = 500_000;

/// The largest leaf obvhs's CWBVH allows, and the default.
pub const MAX_LEAF_TRIANGLES: u32 = 3;

impl BvhBuild {
    pub const MEDIUM: BvhBuild = BvhBuild::new(BvhPreset::Medium);
    pub const SLOW: BvhBuild = BvhBuild::new(BvhPreset::Slow);

    /// `preset` with leaves of up to [`MAX_LEAF_TRIANGLES`].
    pub const fn new(preset: BvhPreset) -> Self {
        BvhBuild {
            preset,
            leaf_triangles: MAX_LEAF_TRIANGLES,
        }
    }

    /// The default for a scene of `triangles`: `VerySlow` up to
    /// [`VERY_SLOW_BUILD_MAX_TRIANGLES`], `Slow` up to [`SLOW_BUILD_MAX_TRIANGLES`] and
    /// `Medium` above, where a slower build would delay the first image by seconds for a
    /// few percent.
    pub fn for_triangles(triangles: usize) -> Self {
        let preset = if triangles <= VERY_SLOW_BUILD_MAX_TRIANGLES {
            BvhPreset::VerySlow
        } else if triangles <= SLOW_BUILD_MAX_TRIANGLES {
            BvhPreset::Slow
        } else {
            BvhPreset::Medium
        };
        BvhBuild::new(preset)
    }

    /// The preset's name, with the leaf size where it is not the default.
    pub fn name(self) -> String {
        let preset = match self.preset {
            BvhPreset::Medium => "medium",
            BvhPreset::Slow => "slow",
            BvhPreset::VerySlow => "very-slow",
        };
        if self.leaf_triangles == MAX_LEAF_TRIANGLES {
            preset.to_string()
        } else {
            format!("{preset}/leaf{}", self.leaf_triangles)
        }
    }

    fn params(self) -> obvhs::BvhBuildParams {
        let mut params = match self.preset {
            BvhPreset::Medium => obvhs::BvhBuildParams::medium_build(),
            BvhPreset::Slow => obvhs::BvhBuildParams::slow_build(),
            BvhPreset::VerySlow => obvhs::BvhBuildParams::very_slow_build(),
        };
        params.max_prims_per_leaf = self.leaf_triangles.clamp(1, MAX_LEAF_TRIANGLES);
        params
    }
}

/// A built BVH and the order of its primitives.
pub struct SceneBvh {
    pub cwbvh: CwBvh,
    /// `order[slot]` is the scene triangle at BVH primitive slot `slot`. A split build
    /// (`BvhPreset::Slow`) can give one triangle several slots.
    pub order: Vec<u32>,
    /// Triangle positions in BVH order (what the GPU reads).
    pub positions: Vec<[Vec3; 3]>,
    pub stats: BvhStats,
}

#[derive(Clone, Copy, Debug)]
pub struct BvhStats {
    /// How it was built.
    pub build: BvhBuild,
    pub build_time: Duration,
    pub nodes: usize,
    pub triangles: usize,
    /// Leaf references: more than `triangles` where a split build split some.
    pub references: usize,
    /// Levels of internal nodes on the longest root-to-leaf path (0 when empty).
    pub depth: u32,
    /// The most stack entries the GPU traversal can need: it holds one node group per
    /// ancestor of the node it visits that has more internal children left, so at most
    /// the number of ancestors with two or more.
    pub stack_entries: u32,
}

/// Per node, from the root down: its level (the root's 1) and how many of its proper
/// ancestors have two or more internal children (0 and 0 for a node never reached).
fn levels(nodes: &[CwBvhNode]) -> Vec<(u32, u32)> {
    let mut out = vec![(0u32, 0u32); nodes.len()];
    let mut pending = if nodes.is_empty() {
        vec![]
    } else {
        vec![(0u32, 1u32, 0u32)]
    };
    while let Some((node, level, branching)) = pending.pop() {
        out[node as usize] = (level, branching);
        let n = &nodes[node as usize];
        // obvhs marks an internal child by its slot, 24 + i, in the low five bits.
        let inner = |c: &usize| !n.is_child_empty(*c) && n.child_meta[*c] & 0b11111 >= 24;
        let below = branching + ((0..8).filter(inner).count() >= 2) as u32;
        pending.extend(
            (0..8)
                .filter(inner)
                .map(|c| (n.child_node_index(c), level + 1, below)),
        );
    }
    out
}

impl SceneBvh {
    /// Builds the CWBVH of the scene's triangles with the default build for its size.
    pub fn build(scene: &Scene) -> Self {
        Self::build_with(scene, BvhBuild::for_triangles(scene.triangles.len()))
    }

    pub fn build_with(scene: &Scene, build: BvhBuild) -> Self {
        let start = Instant::now();
        let tris: Vec<obvhs::triangle::Triangle> = scene
            .triangles
            .iter()
            .map(|t| obvhs::triangle::Triangle {
                v0: t.positions[0].into(),
                v1: t.positions[1].into(),
                v2: t.positions[2].into(),
            })
            .collect();
        let cwbvh = if tris.is_empty() {
            CwBvh::default()
        } else {
            let mut core = Duration::ZERO;
            obvhs::cwbvh::builder::build_cwbvh_from_tris(&tris, build.params(), &mut core)
        };
        let order = cwbvh.primitive_indices.clone();
        let positions = order
            .iter()
            .map(|&i| scene.triangles[i as usize].positions)
            .collect();
        let levels = levels(&cwbvh.nodes);
        let stats = BvhStats {
            build_time: start.elapsed(),
            build,
            nodes: cwbvh.nodes.len(),
            triangles: tris.len(),
            references: order.len(),
            depth: levels.iter().map(|l| l.0).max().unwrap_or(0),
            stack_entries: levels.iter().map(|l| l.1).max().unwrap_or(0),
        };
        Self {
            cwbvh,
            order,
            positions,
            stats,
        }
    }

    pub fn nodes(&self) -> &[CwBvhNode] {
        &self.cwbvh.nodes
    }

    /// Closest hit in (tmin, tmax): (t, scene triangle index).
    pub fn trace_closest(
        &self,
        origin: Vec3,
        direction: Vec3,
        tmin: f32,
        tmax: f32,
    ) -> Option<(f32, u32)> {
        if self.cwbvh.nodes.is_empty() {
            return None;
        }
        // obvhs picks slab planes by `direction < 0` but inverts -0.0 to a negative
        // number, so a -0.0 component misses; adding +0.0 makes it +0.0.
        let ray = Ray::new(
            Vec3A::from(origin),
            Vec3A::from(direction + Vec3::ZERO),
            tmin,
            tmax,
        );
        let wray = WatertightRay::new(origin, direction);
        let mut hit = RayHit::none();
        let found = self.cwbvh.ray_traverse(ray, &mut hit, |r, slot| {
            intersect_triangle(&wray, &self.positions[slot], tmin, r.tmax).unwrap_or(f32::INFINITY)
        });
        found.then(|| (hit.t, self.order[hit.primitive_id as usize]))
    }

    /// Whether anything is hit in (tmin, tmax).
    pub fn trace_any(&self, origin: Vec3, direction: Vec3, tmin: f32, tmax: f32) -> bool {
        self.trace_closest(origin, direction, tmin, tmax).is_some()
    }
}

/// Per-ray constants of the watertight test: dominant axis kz and the shear.
pub struct WatertightRay {
    origin: Vec3,
    k: [usize; 3],
    shear: Vec3,
}

impl WatertightRay {
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        let a = direction.abs();
        let kz = if a.x > a.y {
            if a.x > a.z {
                0
            } else {
                2
            }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if direction[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let shear = Vec3::new(direction[kx], direction[ky], 1.0) / direction[kz];
        Self {
            origin,
            k: [kx, ky, kz],
            shear,
        }
    }
}

/// Hit distance in (tmin, tmax), or `None`. The same arithmetic as glsl/bvh.glsl
/// (no fused multiply-adds; edges on zero decided in f64), so both agree bit for bit.
pub fn intersect_triangle(r: &WatertightRay, tri: &[Vec3; 3], tmin: f32, tmax: f32) -> Option<f32> {
    let [kx, ky, kz] = r.k;
    let a = tri[0] - r.origin;
    let b = tri[1] - r.origin;
    let c = tri[2] - r.origin;
    let ax = a[kx] - r.shear.x * a[kz];
    let ay = a[ky] - r.shear.y * a[kz];
    let bx = b[kx] - r.shear.x * b[kz];
    let by = b[ky] - r.shear.y * b[kz];
    let cx = c[kx] - r.shear.x * c[kz];
    let cy = c[ky] - r.shear.y * c[kz];
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let d = |x: f32| x as f64;
        u = (d(cx) * d(by) - d(cy) * d(bx)) as f32;
        v = (d(ax) * d(cy) - d(ay) * d(cx)) as f32;
        w = (d(bx) * d(ay) - d(by) * d(ax)) as f32;
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let az = r.shear.z * a[kz];
    let bz = r.shear.z * b[kz];
    let cz = r.shear.z * c[kz];
    let t_scaled = u * az + v * bz + w * cz;
    let sign = if det < 0.0 { -1.0 } else { 1.0 };
    let ts = t_scaled * sign;
    let ad = det * sign;
    if ts <= tmin * ad || ts >= tmax * ad {
        return None;
    }
    Some(t_scaled * (1.0 / det))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every node is reached once from the root, one level below its parent, so the
    /// depth and the stack entries the GPU is checked against are the tree's.
    #[test]
    fn every_node_has_a_level_and_the_depth_is_the_deepest() {
        assert!(levels(&[]).is_empty());
        for n in [1, 12, 5000, 60000] {
            let scene = crate::scene::sphere_lattice(n);
            let bvh = SceneBvh::build(&scene);
            let levels = levels(bvh.nodes());
            assert!(
                levels.iter().all(|l| l.0 >= 1),
                "{n}: a node is never reached"
            );
            assert_eq!(levels[0], (1, 0));
            let children: usize = bvh
                .nodes()
                .iter()
                .map(|node| node.imask.count_ones() as usize)
                .sum();
            assert_eq!(
                children + 1,
                bvh.nodes().len(),
                "{n}: a node is reached twice"
            );
            assert_eq!(bvh.stats.depth, levels.iter().map(|l| l.0).max().unwrap());
            assert!(levels.iter().all(|l| l.1 < l.0.max(1)), "{levels:?}");
            assert!(bvh.stats.stack_entries < bvh.stats.depth.max(1));
            if bvh.nodes().len() > 1 {
                assert!(bvh.stats.depth >= 2 && bvh.stats.stack_entries >= 1);
            }
        }
    }

    /// The split build gives large triangles several leaf references, keeps every
    /// triangle, and finds what the default build finds: the same closest distance for
    /// every ray, to the bit, on the same triangle or on one hit at that distance too.
    #[test]
    fn every_build_references_every_triangle_keeps_its_leaf_size_and_finds_the_same_hits() {
        // The lattice's walls are axis-aligned: thin slivers across the box are what
        // a split build splits.
        let lattice = crate::scene::sphere_lattice(5000);
        let mut triangles = lattice.triangles.clone();
        for i in 0..24 {
            let f = i as f32 / 24.0;
            let mut t = triangles[0];
            t.positions = [
                Vec3::new(-1.0, -1.0 + 2.0 * f, -1.0),
                Vec3::new(1.0, 1.0 - 2.0 * f, 1.0),
                Vec3::new(1.0, 1.0 - 2.0 * f + 0.01, 0.98),
            ];
            triangles.push(t);
        }
        let scene = Scene::new("slivers", triangles, lattice.materials.clone(), None);
        let medium = SceneBvh::build_with(&scene, BvhBuild::MEDIUM);
        assert_eq!(medium.order.len(), scene.triangles.len());
        let builds = [
            BvhBuild::SLOW,
            BvhBuild::new(BvhPreset::VerySlow),
            BvhBuild {
                preset: BvhPreset::Slow,
                leaf_triangles: 2,
            },
            BvhBuild {
                preset: BvhPreset::VerySlow,
                leaf_triangles: 1,
            },
        ];
        for build in builds {
            check_build_against(&scene, &medium, build);
        }
    }

    /// `build` (a split build) references every triangle of `scene`, keeps its leaves
    /// within its size, and finds, bit for bit, the closest distances `medium` finds.
    fn check_build_against(scene: &Scene, medium: &SceneBvh, build: BvhBuild) {
        let split = SceneBvh::build_with(scene, build);
        let name = build.name();
        for node in split.nodes() {
            for c in (0..8).filter(|&c| !node.is_child_empty(c) && node.is_leaf(c)) {
                let (_, count) = node.child_primitives(c);
                assert!(count <= build.leaf_triangles, "{name}: a leaf of {count}");
            }
        }
        assert!(
            split.order.len() > scene.triangles.len(),
            "{name}: nothing was split: a weak test"
        );
        let mut seen = vec![false; scene.triangles.len()];
        for (slot, &t) in split.order.iter().enumerate() {
            seen[t as usize] = true;
            assert_eq!(split.positions[slot], scene.triangles[t as usize].positions);
        }
        assert!(
            seen.iter().all(|&s| s),
            "{name}: a triangle lost its reference"
        );
        let (lo, hi) = scene.bounds();
        let mut rng = crate::scene::Lcg(1);
        let mut next = || rng.next_f32();
        let mut hits = 0;
        for _ in 0..4000 {
            let o = lo + (hi - lo) * Vec3::new(next(), next(), next());
            let d = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::X);
            let a = medium.trace_closest(o, d, 0.0, f32::INFINITY);
            let b = split.trace_closest(o, d, 0.0, f32::INFINITY);
            match (a, b) {
                (None, None) => {}
                (Some((ta, ia)), Some((tb, ib))) => {
                    hits += 1;
                    assert_eq!(
                        ta.to_bits(),
                        tb.to_bits(),
                        "{name}: ray {o} {d}: {ta} against {tb}"
                    );
                    if ia != ib {
                        let w = WatertightRay::new(o, d);
                        let positions = scene.triangles[ia as usize].positions;
                        assert_eq!(
                            intersect_triangle(&w, &positions, 0.0, f32::INFINITY),
                            Some(tb)
                        );
                    }
                }
                _ => panic!("{name}: ray {o} {d}: {a:?} against {b:?}"),
            }
        }
        assert!(hits > 3000, "{name}: only {hits} hits");
    }
}
