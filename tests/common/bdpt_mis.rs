//! A CPU reference of BDPT's MIS weights (docs/bdpt.md "MIS weights"), for Lambert
//! scenes with a pinhole camera: the power heuristic written out in full,
//! w_{s,t} = p_{s,t}^2 / sum_i p_{i,k+1-i}^2, from explicit per-vertex area pdfs in both
//! directions, and a port of the kernels' recursive d_vcm / d_vc evaluation (Georgiev
//! 2012, merging off), so that tests can check one against the other, that the weights
//! of each path sum to 1, and the GPU's weights against both.
//!
//! A path is x_0 (on an emitter) .. x_{k-1} (surface points), x_k the camera. Strategy
//! (s, t), s + t = k + 1: light vertices x_0 .. x_{s-1}, eye vertices x_k .. x_s.
//! Kept strategies (the kernels'): k = 1 only (0, 2); k >= 2 every s in 0..=k (t = 1 is
//! light tracing, s = k). n_1 = 1 light subpath per pixel sample.
#![allow(dead_code)]

use glam::DVec3;
use std::f64::consts::FRAC_1_PI;

/// A surface vertex as the kernels' `surface_at` makes it.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceVertex {
    pub position: DVec3,
    /// Unit geometric normal (as wound: the Cornell box is one-sided).
    pub geometric_normal: DVec3,
    /// Unit shading normal, in the geometric normal's hemisphere.
    pub shading_normal: DVec3,
    /// Russian roulette's continuation probability: the albedo's largest channel.
    pub q: f64,
    /// Light sampling's area pdf of this point (pick probability / area; 0 if it does
    /// not emit).
    pub light_pdf_area: f64,
    pub double_sided: bool,
    /// Lambert albedo (base colour x COLOR_0) and emitted radiance.
    pub albedo: DVec3,
    pub emission: DVec3,
}

/// The pinhole: origin, unit forward, the image plane's area at unit distance.
#[derive(Clone, Copy, Debug)]
pub struct Pinhole {
    pub origin: DVec3,
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
}

impl Pinhole {
    pub fn of(camera: &pathregen::scene::Camera, aspect: f32) -> Self {
        let (f, r, u) = camera.basis(aspect).expect("camera basis");
        Self {
            origin: camera.position.as_dvec3(),
            forward: f.as_dvec3(),
            right: r.as_dvec3(),
            up: u.as_dvec3(),
        }
    }

    /// glsl/camera.glsl `camera_importance`: the solid-angle pdf of a camera ray.
    pub fn pdf_solid_angle(&self, w: DVec3) -> f64 {
        let c = w.dot(self.forward);
        let area = 4.0 * self.right.length() * self.up.length();
        if c > 0.0 {
            1.0 / (area * c * c * c)
        } else {
            0.0
        }
    }

    /// Whether the camera sees point p inside its image (`camera_raster`).
    pub fn sees(&self, p: DVec3) -> bool {
        let v = p - self.origin;
        let z = v.dot(self.forward);
        if z <= 0.0 {
            return false;
        }
        let x = v.dot(self.right) / (z * self.right.length_squared());
        let y = v.dot(self.up) / (z * self.up.length_squared());
        x.abs() < 1.0 && y.abs() < 1.0
    }
}

/// A full path x_0 .. x_{k-1} (surfaces; x_0 emits), the camera being x_k.
#[derive(Clone, Debug)]
pub struct FullPath {
    pub vertices: Vec<SurfaceVertex>,
    pub camera: Pinhole,
}

fn mis(x: f64) -> f64 {
    x * x
}

/// glsl/bsdf.glsl `lambert_pdf`: cosine-weighted about the shading normal.
fn lambert_pdf(v: &SurfaceVertex, wi: DVec3) -> f64 {
    let c = v.shading_normal.dot(wi);
    if c > 0.0 && v.geometric_normal.dot(wi) > 0.0 {
        c * FRAC_1_PI
    } else {
        0.0
    }
}

/// glsl/lights.glsl `light_emission_direction_pdf`.
fn emission_pdf(cos: f64, double_sided: bool) -> f64 {
    if cos > 0.0 {
        cos * FRAC_1_PI * if double_sided { 0.5 } else { 1.0 }
    } else {
        0.0
    }
}

impl FullPath {
    /// Segments k.
    pub fn length(&self) -> usize {
        self.vertices.len()
    }

    fn position(&self, i: usize) -> DVec3 {
        if i == self.length() {
            self.camera.origin
        } else {
            self.vertices[i].position
        }
    }

    /// Unit direction from x_i to x_j and their squared distance.
    fn dir(&self, i: usize, j: usize) -> (DVec3, f64) {
        let d = self.position(j) - self.position(i);
        let d2 = d.length_squared();
        (d / d2.sqrt(), d2)
    }

    /// |cos| at surface vertex x_j of the segment toward x_i (geometric normal).
    fn cos_at(&self, j: usize, i: usize) -> f64 {
        self.vertices[j]
            .geometric_normal
            .dot(self.dir(j, i).0)
            .abs()
    }

    /// The area pdfs with which the light side generates x_0 .. x_{k-1}: light
    /// sampling's (= the emission point's) for x_0, the emission's cosine lobe for x_1,
    /// then the Lambert pdf times q at each scattering vertex.
    pub fn light_pdfs(&self) -> Vec<f64> {
        let k = self.length();
        let mut p = vec![self.vertices[0].light_pdf_area];
        for i in 1..k {
            let (w, d2) = self.dir(i - 1, i);
            let prev = &self.vertices[i - 1];
            let pw = if i == 1 {
                emission_pdf(prev.geometric_normal.dot(w), prev.double_sided)
            } else {
                lambert_pdf(prev, w) * prev.q
            };
            p.push(pw * self.cos_at(i, i - 1) / d2);
        }
        p
    }

    /// The area pdfs with which the eye side generates x_{k-1} .. x_0 (index j is
    /// x_j's): the camera ray's for x_{k-1}, the Lambert pdf times q at each
    /// scattering vertex below it.
    pub fn eye_pdfs(&self) -> Vec<f64> {
        let k = self.length();
        let mut p = vec![0.0; k];
        let (w, d2) = self.dir(k, k - 1);
        p[k - 1] = self.camera.pdf_solid_angle(w) * self.cos_at(k - 1, k) / d2;
        for j in (0..k - 1).rev() {
            let (w, d2) = self.dir(j + 1, j);
            let v = &self.vertices[j + 1];
            p[j] = lambert_pdf(v, w) * v.q * self.cos_at(j, j + 1) / d2;
        }
        p
    }

    /// The strategies the kernels keep for this path's length, as s.
    pub fn strategies(&self) -> std::ops::RangeInclusive<usize> {
        let k = self.length();
        if k == 1 {
            0..=0
        } else {
            0..=k
        }
    }

    /// p_{s,t}: the light side's pdfs of x_0 .. x_{s-1} times the eye side's of
    /// x_s .. x_{k-1} (the pinhole's position is a delta common to every strategy).
    pub fn strategy_pdf(&self, s: usize) -> f64 {
        let (pl, pe) = (self.light_pdfs(), self.eye_pdfs());
        pl[..s].iter().product::<f64>() * pe[s..].iter().product::<f64>()
    }

    /// The smallest |cos| of any segment at any surface vertex: near 0 a segment
    /// grazes a surface, and a ray origin offset from the surface (as the kernels
    /// offset theirs) changes that cosine by a large fraction.
    pub fn min_cos(&self) -> f64 {
        let k = self.length();
        (0..k)
            .flat_map(|i| {
                [
                    self.cos_at(i, i + 1),
                    if i > 0 { self.cos_at(i, i - 1) } else { 1.0 },
                ]
            })
            .fold(1.0, f64::min)
    }

    /// The path's measurement contribution over strategy s's pdf, f / p_{s,t}, per
    /// channel: the emitted radiance of x_0, Lambert's albedo / pi at x_1 .. x_{k-1},
    /// the geometry terms of the segments and, toward the pinhole, its importance
    /// (the camera ray's solid-angle pdf) times |cos| / d^2 at x_{k-1}, in the same
    /// measure as `eye_pdfs` (what an eye sample's weight 1 / pdf cancels).
    pub fn contribution(&self, s: usize) -> DVec3 {
        let k = self.length();
        let mut f = self.vertices[0].emission;
        for v in &self.vertices[1..] {
            f *= v.albedo * FRAC_1_PI;
        }
        for i in 0..k {
            let (w, d2) = self.dir(i, i + 1);
            let g = if i + 1 < k {
                self.cos_at(i, i + 1) * self.vertices[i + 1].geometric_normal.dot(w).abs() / d2
            } else {
                self.camera.pdf_solid_angle(-w) * self.cos_at(i, i + 1) / d2
            };
            f *= g;
        }
        f / self.strategy_pdf(s)
    }

    /// The power heuristic written out: w_{s,t} for every kept s (index s - first).
    pub fn explicit_weights(&self) -> Vec<(usize, f64)> {
        let p2: Vec<(usize, f64)> = self
            .strategies()
            .map(|s| (s, mis(self.strategy_pdf(s))))
            .collect();
        let sum: f64 = p2.iter().map(|x| x.1).sum();
        p2.into_iter().map(|(s, p)| (s, p / sum)).collect()
    }

    /// (d_vcm, d_vc) of the light subpath after its hit at x_i (i >= 1), as
    /// bdpt_trace_light_paths.comp carries them.
    fn light_partials(&self, i: usize) -> (f64, f64) {
        let v0 = &self.vertices[0];
        let (w01, _) = self.dir(0, 1);
        let cos0 = v0.geometric_normal.dot(w01);
        let pa = v0.light_pdf_area;
        let emission = pa * emission_pdf(cos0, v0.double_sided);
        let (mut d_vcm, mut d_vc) = (mis(pa / emission), mis(cos0 / emission));
        for j in 1..=i {
            let (_, d2) = self.dir(j - 1, j);
            let cos_in = self.cos_at(j, j - 1);
            d_vcm *= mis(d2) / mis(cos_in);
            d_vc /= mis(cos_in);
            if j < i {
                let v = &self.vertices[j];
                let w_out = self.dir(j, j + 1).0;
                let w_light = self.dir(j, j - 1).0;
                let pf = lambert_pdf(v, w_out) * v.q;
                let pr = lambert_pdf(v, w_light) * v.q;
                let cos_out = v.geometric_normal.dot(w_out).abs();
                d_vc = mis(cos_out / pf) * (d_vc * mis(pr) + d_vcm);
                d_vcm = mis(1.0 / pf);
            }
        }
        (d_vcm, d_vc)
    }

    /// (d_vcm, d_vc) of the eye subpath after its hit at x_j (j <= k - 1), as
    /// bdpt_trace_eye_paths.comp carries them.
    fn eye_partials(&self, j: usize) -> (f64, f64) {
        let k = self.length();
        let (w, _) = self.dir(k, k - 1);
        let (mut d_vcm, mut d_vc) = (mis(1.0 / self.camera.pdf_solid_angle(w)), 0.0);
        for i in (j..k).rev() {
            let (_, d2) = self.dir(i + 1, i);
            let cos_in = self.cos_at(i, i + 1);
            d_vcm *= mis(d2) / mis(cos_in);
            d_vc /= mis(cos_in);
            if i > j {
                let v = &self.vertices[i];
                let wi = self.dir(i, i - 1).0;
                let wo = self.dir(i, i + 1).0;
                let pf = lambert_pdf(v, wi) * v.q;
                let pr = lambert_pdf(v, wo) * v.q;
                let cos_out = v.geometric_normal.dot(wi).abs();
                d_vc = mis(cos_out / pf) * (d_vc * mis(pr) + d_vcm);
                d_vcm = mis(1.0 / pf);
            }
        }
        (d_vcm, d_vc)
    }

    /// Strategy s's weight by the kernels' formulas (docs/bdpt.md), evaluated in f64
    /// from this path's vertices.
    pub fn recursive_weight(&self, s: usize) -> f64 {
        let k = self.length();
        if k == 1 {
            return if s == 0 { 1.0 } else { 0.0 };
        }
        if s == 0 {
            // The eye subpath hits the emitter x_0 (t = k + 1 > 2).
            let (d_vcm, d_vc) = self.eye_partials(0);
            let z = &self.vertices[0];
            let pa = z.light_pdf_area;
            let emitted = pa * emission_pdf(self.cos_at(0, 1), z.double_sided);
            return 1.0 / (1.0 + mis(pa) * d_vcm + mis(emitted) * d_vc);
        }
        if s == k {
            // t = 1: x_{k-1} seen by the camera.
            let (d_vcm, d_vc) = self.light_partials(k - 1);
            let y = &self.vertices[k - 1];
            let (w_camera, d2) = self.dir(k - 1, k);
            let camera_pdf_area =
                self.camera.pdf_solid_angle(-w_camera) * self.cos_at(k - 1, k) / d2;
            let w_light = self.dir(k - 1, k - 2).0;
            let rev = lambert_pdf(y, w_light) * y.q;
            return 1.0 / (1.0 + mis(camera_pdf_area) * (d_vcm + d_vc * mis(rev)));
        }
        let z = &self.vertices[s];
        let wo = self.dir(s, s + 1).0;
        let (w_zy, d2) = self.dir(s, s - 1);
        let (zd_vcm, zd_vc) = self.eye_partials(s);
        if s == 1 {
            // Next-event estimation at z = x_1 of the light point x_0.
            let light = &self.vertices[0];
            let cos_light = light.geometric_normal.dot(-w_zy).abs();
            let light_pdf = light.light_pdf_area * d2 / cos_light;
            let bsdf_dir = lambert_pdf(z, w_zy) * z.q;
            let bsdf_rev = lambert_pdf(z, wo) * z.q;
            let light_side = mis(bsdf_dir / light_pdf);
            let emitted_pdf_area = emission_pdf(cos_light, light.double_sided)
                * z.geometric_normal.dot(w_zy).abs()
                / d2;
            let eye_side = mis(emitted_pdf_area) * (zd_vcm + zd_vc * mis(bsdf_rev));
            return 1.0 / (light_side + 1.0 + eye_side);
        }
        // A connection of eye vertex z = x_s to light vertex y = x_{s-1}.
        let y = &self.vertices[s - 1];
        let (yd_vcm, yd_vc) = self.light_partials(s - 1);
        let w_light = self.dir(s - 1, s - 2).0;
        let cos_z = z.geometric_normal.dot(w_zy).abs();
        let cos_y = y.geometric_normal.dot(w_zy).abs();
        let eye_pdf_area = lambert_pdf(z, w_zy) * z.q * cos_y / d2;
        let light_pdf_area = lambert_pdf(y, -w_zy) * y.q * cos_z / d2;
        let eye_rev = lambert_pdf(z, wo) * z.q;
        let light_rev = lambert_pdf(y, w_light) * y.q;
        let light_side = mis(eye_pdf_area) * (yd_vcm + yd_vc * mis(light_rev));
        let eye_side = mis(light_pdf_area) * (zd_vcm + zd_vc * mis(eye_rev));
        1.0 / (light_side + 1.0 + eye_side)
    }
}

/// The surface vertices of a Lambert scene: triangle `index` (scene order) at
/// barycentrics (b1, b2).
pub fn surface_vertex(
    scene: &pathregen::scene::Scene,
    light_pdf_area: &[f64],
    index: usize,
    b1: f64,
    b2: f64,
) -> SurfaceVertex {
    let tri = &scene.triangles[index];
    let [v0, v1, v2] = tri.positions.map(|p| p.as_dvec3());
    let [n0, n1, n2] = tri.normals.map(|n| n.as_dvec3());
    let b0 = 1.0 - b1 - b2;
    let ng = (v1 - v0).cross(v2 - v0).normalize();
    let mut ns = (n0 * b0 + n1 * b1 + n2 * b2).normalize_or_zero();
    if ns == DVec3::ZERO {
        ns = ng;
    }
    if ns.dot(ng) < 0.0 {
        ns = -ns;
    }
    let m = &scene.materials[tri.material as usize];
    assert!(
        m.metallic == 0.0 && m.specular == 0.0 && m.transmission == 0.0 && !m.double_sided,
        "the reference is for one-sided Lambert materials"
    );
    // COLOR_0 interpolated as glsl/surface.glsl does.
    let [c0, c1, c2] = tri.colors.map(|c| c.as_dvec3());
    let albedo = m.base_color.as_dvec3() * (c0 * b0 + c1 * b1 + c2 * b2);
    SurfaceVertex {
        position: v0 * b0 + v1 * b1 + v2 * b2,
        geometric_normal: ng,
        shading_normal: ns,
        q: albedo.max_element().clamp(0.0, 1.0),
        light_pdf_area: light_pdf_area[index],
        double_sided: m.double_sided,
        albedo,
        emission: m.emission.as_dvec3(),
    }
}

/// Light sampling's area pdf per triangle (scene order): a light picked by power
/// (`Scene::lights`), then a uniform point on it (src/render/emitters.rs).
pub fn light_pdf_areas(scene: &pathregen::scene::Scene) -> Vec<f64> {
    let total: f64 = scene.lights.iter().map(|l| l.power).sum();
    let mut pdf = vec![0.0; scene.triangles.len()];
    for l in &scene.lights {
        pdf[l.triangle as usize] = l.power / total / l.area as f64;
    }
    pdf
}
