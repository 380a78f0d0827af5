//! Cameras from the command line: negative vector flags, `--camera`, orthographic
//! cameras, automatic framing inside enclosed scenes.

mod common;

use common::cli::*;
use pathregen::output::Image;

#[test]
fn vector_flags_take_negative_numbers() {
    let d = tmp("negative");
    // Upside down (up = -y) and from the lower left: the floor (normal +y) is at the top.
    let o = run_in(
        &d,
        &[
            "render",
            "--aov",
            "normal",
            "--width",
            "16",
            "--height",
            "16",
            "--camera-pos",
            "-0.2,-0.1,3.9",
            "--camera-target=0,0,0",
            "--camera-up",
            "0,-1,0",
            "--exposure",
            "-1",
            "-o",
            "n.exr",
        ],
    );
    assert_ok(&o, "negative vectors");
    let img = Image::read_exr(&d.join("n.aov-normal.exr")).unwrap();
    let top = img.get(8, 1);
    assert!(top[1] > 0.99, "the floor is not at the top: {top:?}");
    // A value that is not a vector is still rejected, naming the flag.
    let o = run_in(&d, &["render", "--camera-pos", "-1,-2"]);
    assert_fails(&o, "two numbers", "--camera-pos");
}

/// An emitting square [-0.5, 0.5]^2 at z = -1 facing +z, and three cameras down -z:
/// "persp" (90 degrees, at z = 1), "top" (orthographic, xmag = ymag = 1, at z = 5) and
/// "wide" (orthographic, xmag 2, ymag 1, at z = 5).
fn three_cameras(d: &std::path::Path) -> std::path::PathBuf {
    use common::gltf::*;
    let mut g = Gltf::new();
    let m = g.material(emitter(3.0));
    let pos = g.vec3(&[
        [-0.5, -0.5, -1.0],
        [0.5, -0.5, -1.0],
        [0.5, 0.5, -1.0],
        [-0.5, 0.5, -1.0],
    ]);
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    g.mesh(vec![
        serde_json::json!({"attributes": {"POSITION": pos}, "indices": idx, "material": m}),
    ]);
    g.camera("persp", perspective_90(), [0.0, 0.0, 1.0], NO_ROTATION);
    for (name, xmag) in [("top", 1.0), ("wide", 2.0)] {
        g.camera(
            name,
            serde_json::json!({"type": "orthographic",
                "orthographic": {"xmag": xmag, "ymag": 1.0, "znear": 0.01, "zfar": 100.0}}),
            [0.0, 0.0, 5.0],
            NO_ROTATION,
        );
    }
    g.write(d, "cams.gltf")
}

/// Renders `scene` with `extra`, 8x8 at 1 spp unless `extra` says otherwise.
fn render_8x8(d: &std::path::Path, scene: &std::path::Path, extra: &[&str]) -> String {
    let mut args = vec!["render", scene.to_str().unwrap(), "--tr", "4", "--no-png"];
    for (flag, value) in [("--width", "8"), ("--height", "8"), ("--spp", "1")] {
        if !extra.contains(&flag) {
            args.extend_from_slice(&[flag, value]);
        }
    }
    args.extend_from_slice(extra);
    assert_ok(&run_in(d, &args), &format!("{extra:?}"))
}

/// Columns of row 4 that hit something in a depth AOV, and their depths.
fn hits_of_row(img: &Image, y: u32) -> Vec<(u32, f32)> {
    (0..img.width)
        .map(|x| (x, img.get(x, y)[0]))
        .filter(|(_, t)| *t > 0.0)
        .collect()
}

#[test]
fn orthographic_cameras_render_parallel_rays_over_xmag_ymag() {
    let d = tmp("ortho");
    let scene = three_cameras(&d);
    for (key, columns) in [
        ("top", vec![2, 3, 4, 5]),
        ("1", vec![2, 3, 4, 5]),
        ("wide", vec![3, 4]),
    ] {
        let e = render_8x8(
            &d,
            &scene,
            &["--camera", key, "--aov", "depth", "-o", "o.exr"],
        );
        assert!(e.contains("orthographic"), "{e}");
        let img = Image::read_exr(&d.join("o.aov-depth.exr")).unwrap();
        let hits = hits_of_row(&img, 4);
        assert_eq!(
            hits.iter().map(|h| h.0).collect::<Vec<_>>(),
            columns,
            "--camera {key}: {hits:?}"
        );
        // Parallel rays from the plane z = 5: every hit is 6 away.
        for (x, t) in &hits {
            assert!(
                (t - 6.0).abs() < 1e-4,
                "--camera {key}: column {x} depth {t}"
            );
        }
        // Rows: ymag = 1 for both.
        let rows: Vec<u32> = (0..8).filter(|&y| img.get(4, y)[0] > 0.0).collect();
        assert_eq!(rows, [2, 3, 4, 5], "--camera {key}");
    }
    // The perspective camera 2 away sees the square over a quarter of the image, along
    // rays longer than the distance to the plane.
    render_8x8(
        &d,
        &scene,
        &["--camera", "persp", "--aov", "depth", "-o", "p.exr"],
    );
    let img = Image::read_exr(&d.join("p.aov-depth.exr")).unwrap();
    let hits = hits_of_row(&img, 4);
    assert_eq!(hits.iter().map(|h| h.0).collect::<Vec<_>>(), [3, 4]);
    assert!(hits.iter().all(|h| h.1 > 2.01), "{hits:?}");
    // The beauty render through the orthographic camera shows the emitter.
    render_8x8(&d, &scene, &["--camera", "top", "-o", "b.exr"]);
    let img = Image::read_exr(&d.join("b.exr")).unwrap();
    assert!((img.get(3, 3)[0] - 3.0).abs() < 1e-4 && img.get(0, 0)[0] == 0.0);
}

#[test]
fn unknown_cameras_are_errors_listing_the_cameras() {
    let d = tmp("camera-unknown");
    let scene = three_cameras(&d);
    for key in ["nope", "3"] {
        let o = run_in(&d, &["render", scene.to_str().unwrap(), "--camera", key]);
        let e = assert_fails(
            &o,
            key,
            &format!("--camera {key}: cams.gltf: no camera '{key}'"),
        );
        assert!(
            e.contains("0 'persp' (perspective), 1 'top' (orthographic), 2 'wide' (orthographic)"),
            "{e}"
        );
    }
    let o = run_in(&d, &["render", "--camera", "x"]);
    assert_fails(&o, "built-in", "its cameras are 0 'camera 0' (perspective)");
    // A thin lens needs a perspective camera; --fov makes one.
    let o = run_in(
        &d,
        &[
            "render",
            scene.to_str().unwrap(),
            "--camera",
            "top",
            "--aperture",
            "0.1",
        ],
    );
    assert_fails(&o, "ortho aperture", "needs a perspective camera");
    let e = render_8x8(
        &d,
        &scene,
        &["--camera", "top", "--fov", "40", "-o", "f.exr"],
    );
    assert!(e.contains("becomes a perspective one"), "{e}");
    assert!(files(&d).iter().all(|f| !f.ends_with(".tmp")));
}

/// A closed room [-3,3] x [0,2] x [-1,1] with its faces inwards, white, with an emitting
/// ceiling; and no camera.
fn closed_room(d: &std::path::Path) -> std::path::PathBuf {
    use common::gltf::*;
    let mut g = Gltf::new();
    let white = g.material(
        serde_json::json!({"pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1.0], "metallicFactor": 0.0}}),
    );
    let lamp = g.material(emitter(1.0));
    let (lo, hi) = ([-3.0f32, 0.0, -1.0], [3.0f32, 2.0, 1.0]);
    let c = |x: usize, y: usize, z: usize| {
        [
            if x == 0 { lo[0] } else { hi[0] },
            if y == 0 { lo[1] } else { hi[1] },
            if z == 0 { lo[2] } else { hi[2] },
        ]
    };
    // Each face counter-clockwise seen from inside.
    let faces = [
        ([c(0, 0, 0), c(0, 0, 1), c(1, 0, 1), c(1, 0, 0)], white), // floor
        ([c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)], lamp),  // ceiling
        ([c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)], white), // z = -1
        ([c(0, 0, 1), c(0, 1, 1), c(1, 1, 1), c(1, 0, 1)], white), // z = +1
        ([c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)], white), // x = -3
        ([c(1, 0, 0), c(1, 0, 1), c(1, 1, 1), c(1, 1, 0)], white), // x = +3
    ];
    let idx = g.indices(&[0, 1, 2, 0, 2, 3]);
    let mut prims = Vec::new();
    for (quad, m) in faces {
        let pos = g.vec3(&quad);
        prims.push(
            serde_json::json!({"attributes": {"POSITION": pos}, "indices": idx, "material": m}),
        );
    }
    g.mesh(prims);
    g.write(d, "room.gltf")
}

#[test]
fn a_scene_without_camera_is_framed_from_inside_when_enclosed() {
    let d = tmp("framing");
    let room = closed_room(&d);
    let e = render_8x8(&d, &room, &["--spp", "2", "-o", "room.exr"]);
    assert!(
        e.contains("notice: room.gltf has no camera and encloses its middle"),
        "{e}"
    );
    assert!(e.contains("camera placed inside at ("), "{e}");
    let img = Image::read_exr(&d.join("room.exr")).unwrap();
    let m = img.mean();
    assert!(m[0] > 0.2, "the room renders dark from inside: {m:?}");
    // Looking along the room's length (x) from inside: the depth AOV sees walls
    // everywhere, none farther than the room's diagonal.
    render_8x8(&d, &room, &["--aov", "depth", "-o", "room.exr"]);
    let depth = Image::read_exr(&d.join("room.aov-depth.exr")).unwrap();
    assert!(
        depth.pixels.iter().all(|p| p[0] > 0.0 && p[0] < 6.7),
        "{:?}",
        depth.pixels
    );
    // A lone emitter is not enclosed: framed from outside, and said so.
    let scene = three_cameras(&d);
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&scene).unwrap()).unwrap();
    json.as_object_mut().unwrap().remove("cameras");
    for n in json["nodes"].as_array_mut().unwrap() {
        n.as_object_mut().unwrap().remove("camera");
    }
    std::fs::write(d.join("open.gltf"), json.to_string()).unwrap();
    let e = render_8x8(&d, &d.join("open.gltf"), &["-o", "open.exr"]);
    assert!(
        e.contains("open.gltf has no camera and is not enclosed")
            && e.contains("framed from outside"),
        "{e}"
    );
    let img = Image::read_exr(&d.join("open.exr")).unwrap();
    assert!(img.mean()[0] > 0.0, "the emitter is out of view");
}

#[test]
fn sibenik_and_sponza_show_their_interiors_without_a_camera() {
    for rel in [
        "scenes/sibenik/sibenik-lit.gltf",
        "scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf",
    ] {
        let Some(p) = common::shared(rel) else {
            continue;
        };
        let d = tmp("framing-shared");
        let e = render_8x8(
            &d,
            &p,
            &[
                "--width", "16", "--height", "12", "--spp", "2", "-o", "x.exr",
            ],
        );
        assert!(e.contains("camera placed inside"), "{rel}: {e}");
        let m = Image::read_exr(&d.join("x.exr")).unwrap().mean();
        // Lit from inside (textured Sibenik averages about 0.014 in blue at 2 spp);
        // a camera outside the closed nave would see nothing.
        assert!(
            m.iter().all(|&c| c > 0.004),
            "{rel}: black from inside: {m:?}"
        );
    }
}
