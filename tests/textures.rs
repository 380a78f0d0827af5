//! Textures, alpha and textured emission (issue #10): glTF files written here with
//! small embedded PNGs. Texture addressing is checked on the albedo and normal AOVs
//! (pixel-centre rays, no noise), light transport against untextured equivalents
//! within the noise of independent renders.

mod common;
use common::Scratch;

use common::gltf::{png, quad, Gltf, NO_ROTATION};
use pathregen::output::Image;
use pathregen::render::{Mode, RenderSettings, Renderer};
use pathregen::scene::{load_gltf, srgb_to_linear, Scene};
use serde_json::{json, Value};

fn dir(name: &str) -> Scratch {
    Scratch::new(&format!("textures-{name}"))
}

fn nearest(wrap_s: u32, wrap_t: u32) -> Value {
    json!({"magFilter": 9728, "minFilter": 9728, "wrapS": wrap_s, "wrapT": wrap_t})
}
const REPEAT: u32 = 10497;
const MIRRORED: u32 = 33648;
const CLAMP: u32 = 33071;

/// The unit square in z = 0 facing +z with uv = (x, 1 - y), seen by an orthographic
/// camera that it fills exactly: pixel (px, py) of a W x H image sees uv ((px + 0.5) /
/// W, (py + 0.5) / H).
fn unit_square(g: &mut Gltf, material: usize, uv1: Option<[[f32; 2]; 4]>) {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let uv = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let prim = quad(g, p, uv, uv1, material);
    g.mesh(vec![prim]);
    g.camera(
        "front",
        json!({"type": "orthographic",
               "orthographic": {"xmag": 0.5, "ymag": 0.5, "znear": 0.01, "zfar": 10.0}}),
        [0.5, 0.5, 1.0],
        NO_ROTATION,
    );
}

fn load(g: Gltf, name: &str) -> Scene {
    let d = dir(name);
    let p = g.write(&d, &format!("{name}.gltf"));
    load_gltf(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Pixel-centre hits (albedo, normal) of `scene` at w x h.
fn aov(scene: &Scene, w: u32, h: u32) -> Vec<pathregen::render::layout::Hit> {
    let ctx = common::gpu();
    let r = Renderer::new(&ctx, scene).unwrap();
    let hits = r.primary_aov(&scene.camera, w, h).unwrap();
    drop(r);
    common::assert_clean(&ctx);
    hits
}

/// A texture of distinct texels: texel (x, y) of an n x n image.
fn distinct(n: u32) -> Vec<[u8; 4]> {
    (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            [
                (40 + 50 * x) as u8,
                (30 + 60 * y) as u8,
                (200 - 20 * x) as u8,
                255,
            ]
        })
        .collect()
}

fn linear(c: [u8; 4]) -> [f32; 3] {
    [0, 1, 2].map(|i| srgb_to_linear(c[i] as f32 / 255.0))
}

fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() <= tol)
}

/// The texel index of coordinate `t` (in texels) along a row of n under a glTF wrap.
fn wrapped(t: f32, n: i64, wrap: u32) -> usize {
    let i = t.floor() as i64;
    (match wrap {
        REPEAT => i.rem_euclid(n),
        MIRRORED => {
            let m = i.rem_euclid(2 * n);
            if m >= n {
                2 * n - 1 - m
            } else {
                m
            }
        }
        _ => i.clamp(0, n - 1),
    }) as usize
}

/// The albedo AOV of a base colour texture (sRGB, times the factor) read through
/// `transform` and sampler wraps (s, t), against the texel the glTF rules select at
/// each pixel centre. `uv1`: put the real UVs in TEXCOORD_1 (TEXCOORD_0 all zero) and
/// select set 1 by the transform's texCoord override.
fn check_addressing(
    name: &str,
    wrap_s: u32,
    wrap_t: u32,
    transform: Value,
    map: impl Fn(f32, f32) -> (f32, f32),
    via_set1: bool,
) {
    let n = 4u32;
    let texels = distinct(n);
    let mut g = Gltf::new();
    let tex = g.texture("image/png", &png(n, n, &texels), nearest(wrap_s, wrap_t));
    let mut info = json!({"index": tex});
    let mut ext = transform;
    if via_set1 {
        ext["texCoord"] = json!(1);
    }
    if !ext.as_object().unwrap().is_empty() {
        info["extensions"] = json!({ "KHR_texture_transform": ext });
        g.json["extensionsUsed"]
            .as_array_mut()
            .unwrap()
            .push(json!("KHR_texture_transform"));
    }
    let factor = [0.5f32, 1.0, 0.8];
    let m = g.lambert_material(json!({"pbrMetallicRoughness": {
        "baseColorFactor": [factor[0], factor[1], factor[2], 1.0], "baseColorTexture": info,
        "metallicFactor": 0.0}}));
    let uv1 = via_set1.then_some([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]);
    unit_square(&mut g, m, uv1);
    if via_set1 {
        // TEXCOORD_0 all zero: a lookup through set 0 would be one texel everywhere.
        let zero = g.vec2(&[[0.0, 0.0]; 4]);
        g.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(zero);
    }
    let scene = load(g, name);
    assert!(
        scene.warnings.iter().all(|w| !w.contains("factor is used")),
        "{:?}",
        scene.warnings
    );
    assert_eq!(scene.textures.len(), 1);
    let w = 24u32;
    let hits = aov(&scene, w, w);
    let mut wrong = Vec::new();
    for py in 0..w {
        for px in 0..w {
            let (u, v) = ((px as f32 + 0.5) / w as f32, (py as f32 + 0.5) / w as f32);
            let (u2, v2) = map(u, v);
            let (tu, tv) = (u2 * n as f32, v2 * n as f32);
            // Skip pixels whose centre lies within 1e-3 texel of a texel edge.
            if (tu - tu.round()).abs() < 1e-3 || (tv - tv.round()).abs() < 1e-3 {
                continue;
            }
            let (x, y) = (wrapped(tu, n as i64, wrap_s), wrapped(tv, n as i64, wrap_t));
            let t = linear(texels[y * n as usize + x]);
            let want = [t[0] * factor[0], t[1] * factor[1], t[2] * factor[2]];
            let got = hits[(py * w + px) as usize].albedo;
            if !close(got, want, 2e-3) {
                wrong.push(format!(
                    "pixel ({px},{py}) uv' ({u2:.3},{v2:.3}): {got:?} != {want:?}"
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{name}: {} wrong, e.g. {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(4)]
    );
}

#[test]
fn base_colour_texture_is_srgb_times_the_factor_at_each_texel() {
    check_addressing("plain", REPEAT, REPEAT, json!({}), |u, v| (u, v), false);
}

#[test]
fn wrap_modes_address_outside_the_unit_square_as_specified() {
    // uv' = 3 uv - 1 spans [-1, 2]: three copies under each wrap mode.
    let spread = json!({"offset": [-1.0, -1.0], "scale": [3.0, 3.0]});
    let map = |u: f32, v: f32| (3.0 * u - 1.0, 3.0 * v - 1.0);
    check_addressing("repeat", REPEAT, REPEAT, spread.clone(), map, false);
    check_addressing("mirrored", MIRRORED, MIRRORED, spread.clone(), map, false);
    check_addressing("clamp", CLAMP, CLAMP, spread.clone(), map, false);
    check_addressing("mixed", CLAMP, MIRRORED, spread, map, false);
}

#[test]
fn texture_transform_offsets_rotates_and_scales_as_the_extension_example() {
    // The extension's example: the lower left quadrant, rotated: uv' = (v/2, 1 - u/2).
    let t =
        json!({"offset": [0.0, 1.0], "rotation": std::f32::consts::FRAC_PI_2, "scale": [0.5, 0.5]});
    check_addressing(
        "rotate",
        REPEAT,
        REPEAT,
        t.clone(),
        |u, v| (0.5 * v, 1.0 - 0.5 * u),
        false,
    );
    // The same through TEXCOORD_1, chosen by the transform's texCoord.
    check_addressing(
        "set1",
        REPEAT,
        REPEAT,
        t,
        |u, v| (0.5 * v, 1.0 - 0.5 * u),
        true,
    );
}

/// A normal map of one texel `texel` on the unit square (no TANGENT: generated).
fn normal_map_scene(name: &str, texel: [u8; 4], scale: f32) -> Scene {
    let mut g = Gltf::new();
    let tex = g.texture("image/png", &png(1, 1, &[texel]), nearest(REPEAT, REPEAT));
    let m = g.lambert_material(json!({"pbrMetallicRoughness": {"metallicFactor": 0.0},
                              "normalTexture": {"index": tex, "scale": scale}}));
    unit_square(&mut g, m, None);
    load(g, name)
}

#[test]
fn normal_maps_tilt_the_shading_normal_in_the_tangent_frame() {
    // Tangent +x (u), bitangent +y (up the image), normal +z.
    let unit = |v: [f32; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / l)
    };
    let t = |c: u8| c as f32 / 255.0 * 2.0 - 1.0;
    for (name, texel, scale) in [
        ("flat", [128, 128, 255, 255], 1.0),
        ("tilt-u", [255, 128, 255, 255], 1.0),
        ("tilt-v", [128, 255, 255, 255], 1.0),
        ("tilt-half", [255, 128, 255, 255], 0.5),
    ] {
        let scene = normal_map_scene(name, texel, scale);
        let want = unit([t(texel[0]) * scale, t(texel[1]) * scale, t(texel[2])]);
        for h in aov(&scene, 8, 8) {
            assert!(
                close(h.normal, want, 1e-3),
                "{name}: {:?} != {want:?}",
                h.normal
            );
        }
    }
}

/// The light-transport box: a floor at y = 0 (x, z in [-1, 1] facing up, uv = (x/2 +
/// 1/2, z/2 + 1/2)), a one-sided emitter at y = 2 facing down, occluders at y = 1 as a
/// test adds them, and an orthographic camera at height `eye` looking down on it all.
struct BoxScene {
    g: Gltf,
}

impl BoxScene {
    fn new(eye: f32) -> Self {
        let mut g = Gltf::new();
        g.camera(
            "down",
            json!({"type": "orthographic",
                   "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.01, "zfar": 10.0}}),
            [0.0, eye, 0.0],
            [
                -std::f32::consts::FRAC_1_SQRT_2,
                0.0,
                0.0,
                std::f32::consts::FRAC_1_SQRT_2,
            ],
        );
        Self { g }
    }

    /// A horizontal quad x in [x0, x1], z in [z0, z1] at height y facing up (or down).
    fn quad(&mut self, x: [f32; 2], z: [f32; 2], y: f32, up: bool, material: usize) {
        let uv = |px: f32, pz: f32| [(px + 1.0) / 2.0, (pz + 1.0) / 2.0];
        let mut p = [
            [x[0], y, z[1]],
            [x[1], y, z[1]],
            [x[1], y, z[0]],
            [x[0], y, z[0]],
        ];
        if !up {
            p.reverse();
        }
        let uvs = p.map(|q| uv(q[0], q[2]));
        let prim = quad(&mut self.g, p, uvs, None, material);
        self.g.mesh(vec![prim]);
    }

    fn light(&mut self, material: Value) {
        let m = self.g.lambert_material(material);
        self.quad([-1.0, 1.0], [-1.0, 1.0], 2.0, false, m);
    }
}

fn diffuse(c: [f32; 3]) -> Value {
    json!({"pbrMetallicRoughness": {"baseColorFactor": [c[0], c[1], c[2], 1.0], "metallicFactor": 0.0}})
}

/// Per-quadrant (2 x 2 blocks) channel means of `k` renders and their standard errors.
fn quadrant_means(scene: &Scene, mode: Mode, size: u32, spp: u32, k: u32) -> Vec<[(f64, f64); 3]> {
    let ctx = common::gpu();
    let r = Renderer::new(&ctx, scene).unwrap();
    let settings = RenderSettings {
        mode,
        width: size,
        height: size,
        ..Default::default()
    };
    let (_, _, images) = common::render_batches(&r, &settings, &scene.camera, spp, k);
    drop(r);
    common::assert_clean(&ctx);
    let blocks: Vec<Vec<[f64; 3]>> = images
        .iter()
        .map(|im: &Image| common::block_means(im, size / 2))
        .collect();
    (0..4)
        .map(|b| {
            [0, 1, 2].map(|c| {
                let xs: Vec<f64> = blocks.iter().map(|bl| bl[b][c]).collect();
                common::mean_and_error(&xs)
            })
        })
        .collect()
}

/// Asserts two quadrant measurements agree (after scaling `b` by `ratio`) within 4.5
/// standard errors of their difference.
fn assert_agree(what: &str, a: &[[(f64, f64); 3]], b: &[[(f64, f64); 3]], ratio: f64) {
    for (q, (x, y)) in a.iter().zip(b).enumerate() {
        for c in 0..3 {
            let (ma, ea) = x[c];
            let (mb, eb) = (y[c].0 * ratio, y[c].1 * ratio);
            let tol = 4.5 * (ea * ea + eb * eb).sqrt() + 1e-4;
            assert!(
                (ma - mb).abs() <= tol,
                "{what}: quadrant {q} channel {c}: {ma:.5} vs {mb:.5} (tolerance {tol:.5})"
            );
        }
    }
}

const EMITTER: &str = r#"{"emissiveFactor": [1.0, 1.0, 1.0],
    "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}"#;

#[test]
fn a_checker_texture_renders_as_the_two_material_floor_it_paints() {
    let colours: [[u8; 4]; 4] = [
        [230, 200, 180, 255],
        [50, 60, 70, 255],
        [90, 40, 140, 255],
        [230, 230, 230, 255],
    ];
    let mut textured = BoxScene::new(1.5);
    textured.light(serde_json::from_str(EMITTER).unwrap());
    let tex = textured
        .g
        .texture("image/png", &png(2, 2, &colours), nearest(CLAMP, CLAMP));
    let m = textured.g.lambert_material(json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": tex}, "metallicFactor": 0.0}}));
    textured.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, m);
    let mut split = BoxScene::new(1.5);
    split.light(serde_json::from_str(EMITTER).unwrap());
    for (i, c) in colours.iter().enumerate() {
        let (tx, tz) = ((i % 2) as f32, (i / 2) as f32);
        let m = split.g.lambert_material(diffuse(linear(*c)));
        split.quad([tx - 1.0, tx], [tz - 1.0, tz], 0.0, true, m);
    }
    let a = load(textured.g, "checker");
    let b = load(split.g, "checker-split");
    for mode in [Mode::No, Mode::Pr] {
        let qa = quadrant_means(&a, mode, 16, 8, 4);
        let qb = quadrant_means(&b, mode, 16, 8, 4);
        assert_agree(&format!("checker {mode:?}"), &qa, &qb, 1.0);
    }
}

#[test]
fn an_alpha_mask_cuts_out_exactly_where_alpha_is_below_the_cutoff() {
    // The occluder (black, between light and floor, seen by the camera above it) is
    // opaque over x < 0 and cut out over x > 0 (texture alpha 1 | 0.2, cutoff 0.5): as
    // an occluder over x < 0 alone, for camera rays and shadow rays alike.
    let mut masked = BoxScene::new(1.5);
    masked.light(serde_json::from_str(EMITTER).unwrap());
    let tex = masked.g.texture(
        "image/png",
        &png(2, 1, &[[0, 0, 0, 255], [0, 0, 0, 51]]),
        nearest(CLAMP, CLAMP),
    );
    let occ = masked.g.lambert_material(
        json!({"alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": true,
        "pbrMetallicRoughness": {"baseColorTexture": {"index": tex}, "metallicFactor": 0.0}}),
    );
    masked.quad([-1.0, 1.0], [-1.0, 1.0], 1.0, true, occ);
    let floor = masked.g.lambert_material(diffuse([0.8, 0.8, 0.8]));
    masked.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, floor);
    let mut half = BoxScene::new(1.5);
    half.light(serde_json::from_str(EMITTER).unwrap());
    let occ = half
        .g
        .lambert_material(json!({"doubleSided": true, "pbrMetallicRoughness":
        {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}));
    half.quad([-1.0, 0.0], [-1.0, 1.0], 1.0, true, occ);
    let floor = half.g.lambert_material(diffuse([0.8, 0.8, 0.8]));
    half.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, floor);
    let a = load(masked.g, "mask");
    assert!(pathregen::scene::ShadingFeatures::of(&a).alpha);
    let b = load(half.g, "mask-half");
    for mode in [Mode::No, Mode::Pr] {
        let qa = quadrant_means(&a, mode, 16, 8, 4);
        let qb = quadrant_means(&b, mode, 16, 8, 4);
        assert_agree(&format!("mask {mode:?}"), &qa, &qb, 1.0);
        // The cut-out half is lit, the opaque half black.
        let lit: f64 = qa.iter().map(|q| q[0].0).fold(0.0, f64::max);
        assert!(lit > 0.05 && qa.iter().any(|q| q[0].0 == 0.0), "{qa:?}");
    }
}

#[test]
fn a_blended_occluder_transmits_one_minus_alpha() {
    // Camera below the occluder: the floor's light crosses it once (shadow or BSDF
    // ray), so the image is (1 - a) times the image without it.
    let a_blend = 0.3f32;
    let mut blended = BoxScene::new(0.5);
    blended.light(serde_json::from_str(EMITTER).unwrap());
    let occ = blended.g.lambert_material(json!({"alphaMode": "BLEND", "doubleSided": true,
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, a_blend], "metallicFactor": 0.0}}));
    blended.quad([-1.0, 1.0], [-1.0, 1.0], 1.0, true, occ);
    let floor = blended.g.lambert_material(diffuse([0.8, 0.8, 0.8]));
    blended.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, floor);
    let mut open = BoxScene::new(0.5);
    open.light(serde_json::from_str(EMITTER).unwrap());
    let floor = open.g.lambert_material(diffuse([0.8, 0.8, 0.8]));
    open.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, floor);
    let a = load(blended.g, "blend");
    let b = load(open.g, "blend-open");
    for mode in [Mode::No, Mode::Pr] {
        let qa = quadrant_means(&a, mode, 16, 16, 4);
        let qb = quadrant_means(&b, mode, 16, 16, 4);
        assert_agree(&format!("blend {mode:?}"), &qa, &qb, 1.0 - a_blend as f64);
    }
}

#[test]
fn a_flat_normal_map_renders_as_no_normal_map() {
    let build = |map: bool| {
        let mut s = BoxScene::new(1.5);
        s.light(serde_json::from_str(EMITTER).unwrap());
        let mut m = diffuse([0.7, 0.7, 0.7]);
        if map {
            let tex = s.g.texture(
                "image/png",
                &png(1, 1, &[[128, 128, 255, 255]]),
                nearest(REPEAT, REPEAT),
            );
            m["normalTexture"] = json!({"index": tex});
        }
        let m = s.g.lambert_material(m);
        s.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, m);
        load(s.g, if map { "flat-map" } else { "no-map" })
    };
    let (a, b) = (build(true), build(false));
    assert!(pathregen::scene::ShadingFeatures::of(&a).normal_maps);
    let qa = quadrant_means(&a, Mode::Pr, 16, 8, 4);
    let qb = quadrant_means(&b, Mode::Pr, 16, 8, 4);
    assert_agree("flat normal map", &qa, &qb, 1.0);
}

#[test]
fn textured_emission_lights_as_the_emitters_it_paints() {
    // An emitter with a 2 x 2 emissive texture against four emitters of those
    // radiances: the same light power (host) and the same floor (NO and PR).
    let colours: [[u8; 4]; 4] = [
        [255, 255, 255, 255],
        [40, 40, 40, 255],
        [255, 120, 40, 255],
        [10, 200, 90, 255],
    ];
    let mut textured = BoxScene::new(1.5);
    let tex = textured
        .g
        .texture("image/png", &png(2, 2, &colours), nearest(CLAMP, CLAMP));
    textured.light(
        json!({"emissiveFactor": [1.0, 1.0, 1.0], "emissiveTexture": {"index": tex},
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}),
    );
    let floor = textured.g.lambert_material(diffuse([0.8, 0.8, 0.8]));
    textured.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, floor);
    let mut split = BoxScene::new(1.5);
    for (i, c) in colours.iter().enumerate() {
        let (tx, tz) = ((i % 2) as f32, (i / 2) as f32);
        let e = linear(*c);
        let m = split.g.lambert_material(json!({"emissiveFactor": e,
            "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}));
        split.quad([tx - 1.0, tx], [tz - 1.0, tz], 2.0, false, m);
    }
    let floor = split.g.lambert_material(diffuse([0.8, 0.8, 0.8]));
    split.quad([-1.0, 1.0], [-1.0, 1.0], 0.0, true, floor);
    let a = load(textured.g, "emissive");
    let b = load(split.g, "emissive-split");
    let power = |s: &Scene| s.lights.iter().map(|l| l.power).sum::<f64>();
    // The stratified 4 x 4 estimate over each half of the quad: within 10 %.
    let (pa, pb) = (power(&a), power(&b));
    assert!((pa / pb - 1.0).abs() < 0.1, "light power {pa} vs {pb}");
    for mode in [Mode::No, Mode::Pr] {
        let qa = quadrant_means(&a, mode, 16, 8, 4);
        let qb = quadrant_means(&b, mode, 16, 8, 4);
        assert_agree(&format!("emissive {mode:?}"), &qa, &qb, 1.0);
    }
}

#[test]
fn unusable_images_are_warnings_and_the_factor_stands_in() {
    let mut g = Gltf::new();
    let garbage = g.texture("image/png", b"not a png at all", Value::Null);
    let ktx2 = g.texture("image/ktx2", b"\xABKTX 20\xBB\r\n\x1a\n0000", Value::Null);
    let missing = g.texture_uri("missing.png", Value::Null);
    let good = g.texture("image/png", &png(1, 1, &[[255, 0, 0, 255]]), Value::Null);
    let m = g.lambert_material(json!({"pbrMetallicRoughness": {
        "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "baseColorTexture": {"index": garbage},
        "metallicRoughnessTexture": {"index": ktx2}, "metallicFactor": 0.0},
        "emissiveTexture": {"index": missing}, "normalTexture": {"index": good},
        "occlusionTexture": {"index": good}}));
    unit_square(&mut g, m, None);
    let scene = load(g, "unusable");
    let w = scene.warnings.join("\n");
    assert!(
        w.contains("image 0") && w.contains("cannot be decoded"),
        "{w}"
    );
    assert!(w.contains("image 1") && w.contains("KTX2"), "{w}");
    assert!(w.contains("missing.png"), "{w}");
    assert!(w.matches("factor is used").count() >= 3, "{w}");
    let m = &scene.materials[0];
    assert!(m.base_color_texture.is_none() && m.metallic_roughness_texture.is_none());
    assert!(m.emissive_texture.is_none() && m.normal_texture.is_some());
    assert!(scene
        .unmodelled
        .0
        .iter()
        .any(|u| u.contains("occlusionTexture")));
    assert!(!scene
        .unmodelled
        .0
        .iter()
        .any(|u| u.contains("baseColorTexture")));
    // The factor alone is rendered where the texture failed.
    for h in aov(&scene, 4, 4) {
        assert!(close(h.albedo, [0.5; 3], 1e-6), "{:?}", h.albedo);
    }
}
