//! A tolerant, honest loader, seen from the command line: strips and fans become
//! triangles of one winding, points and lines are skipped with one warning, skins and
//! morph targets are rendered at rest with one warning each, and every warning is
//! printed once.

mod common;

use common::cli::*;
use common::gltf::*;
use pathregen::output::Image;
use serde_json::json;
use std::path::Path;

/// Renders `scene` 8x8 at 1 spp (its own camera) to out.exr; returns stderr.
fn render_ok(d: &Path, scene: &Path) -> String {
    let o = run_in(
        d,
        &[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--tr",
            "4",
            "-o",
            "out.exr",
            "--no-png",
        ],
    );
    assert_ok(&o, &scene.display().to_string())
}

/// A camera at z = 1 looking down -z with 90 degrees: the square [-2,2]^2 at z = -1
/// fills the image.
fn with_camera(g: &mut Gltf) {
    g.camera("cam", perspective_90(), [0.0, 0.0, 1.0], NO_ROTATION);
}

/// Every pixel of out.exr equals `le` (it sees the front of the emitter).
fn assert_all_front(d: &Path, le: f32, what: &str) {
    let img = Image::read_exr(&d.join("out.exr")).unwrap();
    for (i, p) in img.pixels.iter().enumerate() {
        assert!(
            (p[0] - le).abs() < 1e-4,
            "{what}: pixel {i} is {p:?}, not {le}: a triangle faces away"
        );
    }
}

#[test]
fn strips_and_fans_render_with_one_winding() {
    let d = tmp("loader-strip");
    let le = 2.0;
    // Strip: v0 v1 v2 v3 over the square; fan: centre then the rim counter-clockwise.
    let strip = [
        [-2.0, -2.0, -1.0],
        [2.0, -2.0, -1.0],
        [-2.0, 2.0, -1.0],
        [2.0, 2.0, -1.0],
    ];
    let fan = [
        [0.0, 0.0, -1.0],
        [2.0, -2.0, -1.0],
        [2.0, 2.0, -1.0],
        [-2.0, 2.0, -1.0],
        [-2.0, -2.0, -1.0],
        [2.0, -2.0, -1.0],
    ];
    for (name, mode, verts, indexed) in [
        ("strip.gltf", 5, &strip[..], false),
        ("strip-indexed.gltf", 5, &strip[..], true),
        ("fan.gltf", 6, &fan[..], false),
    ] {
        let mut g = Gltf::new();
        let m = g.material(emitter(le));
        let pos = g.vec3(verts);
        let mut prim = json!({"attributes": {"POSITION": pos}, "mode": mode, "material": m});
        if indexed {
            let idx: Vec<u16> = (0..verts.len() as u16).collect();
            prim["indices"] = json!(g.indices(&idx));
        }
        g.mesh(vec![prim]);
        with_camera(&mut g);
        let p = g.write(&d, name);
        let e = render_ok(&d, &p);
        let tris = verts.len() - 2;
        assert!(e.contains(&format!("{tris} triangles")), "{name}: {e}");
        assert!(!e.contains("warning"), "{name}: {e}");
        assert_all_front(&d, le, name);
    }
}

#[test]
fn points_and_lines_are_skipped_with_one_warning() {
    let d = tmp("loader-points");
    let mut g = Gltf::new();
    let m = g.material(emitter(1.0));
    let quad = g.vec3(&[
        [-2.0, -2.0, -1.0],
        [2.0, -2.0, -1.0],
        [2.0, 2.0, -1.0],
        [-2.0, 2.0, -1.0],
    ]);
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    let mut prims = vec![json!({"attributes": {"POSITION": quad}, "indices": idx, "material": m})];
    for mode in [0, 1, 2, 3] {
        // POINTS, LINES, LINE_LOOP, LINE_STRIP
        prims.push(json!({"attributes": {"POSITION": quad}, "mode": mode}));
    }
    g.mesh(prims.clone());
    g.mesh(prims); // a second mesh: the warning still comes once, with the total
    with_camera(&mut g);
    let p = g.write(&d, "mixed.gltf");
    let e = render_ok(&d, &p);
    assert_eq!(e.matches("warning").count(), 1, "{e}");
    assert!(e.contains("skipped 8 point or line primitives"), "{e}");
    assert!(e.contains("4 triangles"), "{e}");
    assert_all_front(&d, 1.0, "quad beside points and lines");
}

#[test]
fn skins_and_morph_targets_render_at_rest_with_one_warning_each() {
    let d = tmp("loader-skin");
    let mut g = Gltf::new();
    let m = g.material(emitter(1.0));
    let quad = [
        [-2.0, -2.0, -1.0],
        [2.0, -2.0, -1.0],
        [2.0, 2.0, -1.0],
        [-2.0, 2.0, -1.0],
    ];
    let pos = g.vec3(&quad);
    let offset = g.vec3(&[[0.0, 0.0, 5.0]; 4]);
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    // Morph target weight 1 would move the quad behind the camera.
    let mesh = g.mesh(vec![json!({
        "attributes": {"POSITION": pos}, "indices": idx, "material": m,
        "targets": [{"POSITION": offset}],
    })]);
    g.json["meshes"][mesh]["weights"] = json!([1.0]);
    let joint = g.node(json!({"name": "joint", "translation": [0.0, 0.0, 5.0]}));
    g.json["skins"] = json!([{"joints": [joint]}]);
    // Two skinned instances of the mesh.
    for _ in 0..2 {
        g.node(json!({"mesh": mesh, "skin": 0}));
    }
    with_camera(&mut g);
    let p = g.write(&d, "skinned.gltf");
    let e = render_ok(&d, &p);
    assert_eq!(e.matches("rest pose").count(), 1, "{e}");
    assert_eq!(e.matches("morph targets").count(), 1, "{e}");
    assert!(e.contains("2 skinned meshes"), "{e}");
    assert_all_front(&d, 1.0, "rest pose");
}

#[test]
fn shared_scenes_warn_once_and_only_about_what_is_not_modelled() {
    let Some(p) = common::shared("scenes/sibenik/sibenik-lit.gltf") else {
        return;
    };
    let d = tmp("loader-sibenik");
    let o = run_in(
        &d,
        &[
            "render",
            p.to_str().unwrap(),
            "--aov",
            "depth",
            "--width",
            "4",
            "--height",
            "4",
            "-o",
            "s.exr",
        ],
    );
    let e = assert_ok(&o, "sibenik");
    assert!(!e.contains("dielectric"), "{e}");
    let warnings: Vec<&str> = e.lines().filter(|l| l.starts_with("warning")).collect();
    let mut unique = warnings.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(warnings.len(), unique.len(), "repeated warnings: {e}");
    // Its glass (KHR_materials_transmission) is modelled: no warning names it.
    assert!(!e.contains("KHR_materials_transmission"), "{e}");
    // table1 loads each scene once for its three variants: each warning comes once.
    let o = run_in(
        &d,
        &[
            "table1", "--scenes", "sibenik", "--width", "8", "--height", "8", "--spp", "1", "--tr",
            "4",
        ],
    );
    let e = assert_ok(&o, "table1 sibenik");
    assert_eq!(e.matches("KHR_materials_transmission").count(), 0, "{e}");
    assert_eq!(wrote(&e), ["table1.json", "table1.md"], "{e}");
}

/// A white diffuse square at z = -1 with COLOR_0 `colors` (one per corner, given by
/// `accessor`), lit by a black emitter behind the camera (which does not see it).
fn coloured_square(d: &Path, name: &str, accessor: impl FnOnce(&mut Gltf) -> usize) -> String {
    let mut g = Gltf::new();
    let light = g.material(emitter(4.0));
    let white = g.material(json!({
        "pbrMetallicRoughness": {"metallicFactor": 0.0},
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}
    }));
    let square = g.vec3(&[
        [-2.0, -2.0, -1.0],
        [2.0, -2.0, -1.0],
        [2.0, 2.0, -1.0],
        [-2.0, 2.0, -1.0],
    ]);
    let colors = accessor(&mut g);
    // The emitter at z = 2 faces -z, towards the square; area 64 (the square's is 16).
    let lamp = g.vec3(&[
        [-4.0, -4.0, 2.0],
        [-4.0, 4.0, 2.0],
        [4.0, 4.0, 2.0],
        [4.0, -4.0, 2.0],
    ]);
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    g.mesh(vec![
        json!({"attributes": {"POSITION": square, "COLOR_0": colors}, "indices": idx, "material": white}),
        json!({"attributes": {"POSITION": lamp}, "indices": idx, "material": light}),
    ]);
    with_camera(&mut g);
    let p = g.write(d, name);
    let o = run_in(
        d,
        &[
            "render",
            p.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "4",
            "--tr",
            "8",
            "-o",
            "out.exr",
            "--no-png",
        ],
    );
    assert_ok(&o, name)
}

#[test]
fn color_0_multiplies_the_base_colour() {
    let d = tmp("loader-color");
    // A uniform colour (float VEC3, float VEC4 and normalized bytes): every path's
    // radiance is proportional to the albedo, so G/R is the colour's exactly and B is 0.
    type MakeColors = fn(&mut Gltf) -> usize;
    let uniform: [(&str, MakeColors); 3] = [
        ("vec3.gltf", |g| g.vec3(&[[0.5, 0.25, 0.0]; 4])),
        ("vec4.gltf", |g| g.vec4(&[[0.5, 0.25, 0.0, 0.3]; 4])),
        ("u8.gltf", |g| g.vec3_u8(&[[128, 64, 0]; 4])),
    ];
    for (name, make) in uniform {
        let e = coloured_square(&d, name, make);
        let img = Image::read_exr(&d.join("out.exr")).unwrap();
        let m = img.mean();
        assert!(m[0] > 0.01, "{name}: the square is black: {m:?}");
        let want = 0.5; // 64/128 for the bytes
        assert!(
            (m[1] / m[0] - want).abs() < 1e-3 && m[2] == 0.0,
            "{name}: mean {m:?}, G/R should be {want}"
        );
        // ρS counts the colour: the square's reflectance 0.5 (not 1) over 16 of 80 units.
        let rho = if name == "u8.gltf" {
            128.0 / 255.0
        } else {
            0.5
        } * 16.0
            / 80.0;
        assert!(e.contains(&format!("rho_S {rho:.4}")), "{name}: {e}");
    }
    // Red on the left corners, green on the right: the colour is interpolated.
    let e = coloured_square(&d, "gradient.gltf", |g| {
        g.vec3(&[
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
        ])
    });
    let img = Image::read_exr(&d.join("out.exr")).unwrap();
    let (left, right) = (img.get(0, 4), img.get(7, 4));
    assert!(
        left[0] > 4.0 * left[1] && right[1] > 4.0 * right[0],
        "left {left:?} right {right:?}: {e}"
    );
}
