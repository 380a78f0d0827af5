//! The built-in default scene: Mitsuba 3's `cornell_box()`, exactly as in
//! ../shared/scenes/cornell-box (numbers from ../shared/reference/cornell-box/README.md),
//! so `pathregen render` needs no file.

use super::{Camera, Material, Projection, Scene, SceneTriangle};
use glam::Vec3;

const LIGHT: [[f32; 3]; 4] = [
    [-0.23, 0.99, -0.18],
    [0.23, 0.99, -0.18],
    [0.23, 0.99, 0.2],
    [-0.23, 0.99, 0.2],
];
const FLOOR: [[f32; 3]; 4] = [
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, -1.0, -1.0],
    [-1.0, -1.0, -1.0],
];
const CEILING: [[f32; 3]; 4] = [
    [-1.0, 1.0, -1.0],
    [1.0, 1.0, -1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];
const BACK: [[f32; 3]; 4] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
];
const GREEN_WALL: [[f32; 3]; 4] = [
    [1.0, -1.0, -1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [1.0, 1.0, -1.0],
];
const RED_WALL: [[f32; 3]; 4] = [
    [-1.0, -1.0, 1.0],
    [-1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, 1.0, 1.0],
];

/// Box corners as (x, z) footprint and (y_min, y_max); faces follow Mitsuba's cube mesh.
struct BoxShape {
    /// Footprint corners a, b, c, d (counter-clockwise seen from above).
    corners: [[f32; 2]; 4],
    y: [f32; 2],
}

#[allow(clippy::excessive_precision)]
const SMALL_BOX: BoxShape = BoxShape {
    corners: [
        [-0.039602939, 0.57917994],
        [0.13582009, 0.0053970618],
        [0.70960295, 0.18082008],
        [0.53417993, 0.7546029],
    ],
    y: [-1.0, -0.4],
};

#[allow(clippy::excessive_precision)]
const LARGE_BOX: BoxShape = BoxShape {
    corners: [
        [-0.52096057, 0.098858878],
        [-0.7088589, -0.4709606],
        [-0.1390394, -0.6588589],
        [0.048858881, -0.089039408],
    ],
    y: [-1.01, 0.21],
};

impl BoxShape {
    /// The six faces as quads (counter-clockwise seen from outside).
    fn quads(&self) -> Vec<[[f32; 3]; 4]> {
        let [a, b, c, d] = self.corners;
        let [y0, y1] = self.y;
        let lo = |p: [f32; 2]| [p[0], y0, p[1]];
        let hi = |p: [f32; 2]| [p[0], y1, p[1]];
        vec![
            [lo(a), hi(a), hi(b), lo(b)],
            [lo(c), hi(c), hi(d), lo(d)],
            [lo(c), lo(d), lo(a), lo(b)],
            [hi(b), hi(a), hi(d), hi(c)],
            [hi(b), hi(c), lo(c), lo(b)],
            [lo(a), lo(d), hi(d), hi(a)],
        ]
    }
}

fn push_quad(out: &mut Vec<SceneTriangle>, q: [[f32; 3]; 4], material: u32) {
    let v = q.map(Vec3::from);
    for [i, j, k] in [[0, 1, 2], [2, 3, 0]] {
        let mut t = SceneTriangle {
            positions: [v[i], v[j], v[k]],
            normals: [Vec3::ZERO; 3],
            colors: [Vec3::ONE; 3],
            material,
        };
        let n = t.geometric_normal();
        t.normals = [n; 3];
        out.push(t);
    }
}

/// The Cornell box of Mitsuba 3 (pure Lambert, one-sided, light emitting downwards).
pub fn cornell_box() -> Scene {
    let white = Vec3::new(0.885809, 0.698859, 0.666422);
    let materials = vec![
        Material {
            name: "light".into(),
            base_color: white,
            emission: Vec3::new(1.0, 0.760_716_8, 0.367_301_36) * 18.387,
            ..Material::diffuse("light", white)
        },
        Material::diffuse("white", white),
        Material::diffuse("green", Vec3::new(0.105421, 0.37798, 0.076425)),
        Material::diffuse("red", Vec3::new(0.570068, 0.0430135, 0.0443706)),
    ];
    let mut triangles = Vec::new();
    push_quad(&mut triangles, LIGHT, 0);
    for q in [FLOOR, CEILING, BACK] {
        push_quad(&mut triangles, q, 1);
    }
    push_quad(&mut triangles, GREEN_WALL, 2);
    push_quad(&mut triangles, RED_WALL, 3);
    for shape in [&SMALL_BOX, &LARGE_BOX] {
        for q in shape.quads() {
            push_quad(&mut triangles, q, 1);
        }
    }
    let camera = Camera {
        position: Vec3::new(0.0, 0.0, 3.9),
        target: Vec3::ZERO,
        up: Vec3::Y,
        yfov: 0.686_048_8,
        aperture_radius: 0.0,
        focus_distance: 3.9,
        projection: Projection::Perspective,
    };
    Scene::new("cornell-box (built-in)", triangles, materials, Some(camera))
}
