//! Scene loading: every scene under ../shared/scenes loads or fails with a message
//! naming the file; the built-in Cornell box equals ../shared/scenes/cornell-box.

mod common;

use pathregen::scene::{load_gltf, SceneError};

#[test]
fn every_shared_scene_loads_or_fails_clearly() {
    let Some(dir) = common::shared("scenes") else {
        return;
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let sub = entry.unwrap().path();
        if !sub.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&sub).unwrap() {
            let f = f.unwrap().path();
            if matches!(
                f.extension().and_then(|e| e.to_str()),
                Some("gltf") | Some("glb")
            ) {
                files.push(f);
            }
        }
    }
    files.sort();
    assert!(
        files.len() >= 8,
        "expected the shared scenes, found {files:?}"
    );
    for f in &files {
        match load_gltf(f) {
            Ok(scene) => {
                assert!(!scene.triangles.is_empty(), "{}: no triangles", f.display());
                assert!(scene
                    .triangles
                    .iter()
                    .all(|t| t.positions.iter().all(|p| p.is_finite())));
                println!("{}: {}", f.display(), scene.summary());
                for w in &scene.warnings {
                    println!("  warning: {w}");
                }
            }
            Err(e) => {
                let msg = e.to_string();
                let name = f.file_name().unwrap().to_string_lossy().to_string();
                assert!(
                    msg.contains(&name),
                    "error for {} does not name it: {msg}",
                    f.display()
                );
                println!("{}: error: {msg}", f.display());
            }
        }
    }
    // barn-lamp's KTX2 textures cannot be decoded: a warning, the factor is used.
    if let Some(barn) = files
        .iter()
        .find(|f| f.to_string_lossy().contains("AnisotropyBarnLamp"))
    {
        let scene = load_gltf(barn).expect("barn-lamp loads with its factors");
        assert!(
            scene
                .warnings
                .iter()
                .any(|w| w.contains("ktx2") && w.contains("KTX2") && w.contains("factor is used")),
            "no warning about the KTX2 textures: {:?}",
            scene.warnings
        );
    }
    // mixed-lighting is lit by one directional light (the "Sun" node), pointing down.
    if let Some(mixed) = files
        .iter()
        .find(|f| f.to_string_lossy().contains("MixedLighting"))
    {
        let scene = load_gltf(mixed).unwrap();
        assert!(!scene.unmodelled.0.contains("KHR_lights_punctual"));
        assert!(!scene.warnings.iter().any(|w| w.contains("black")));
        assert_eq!(
            scene.punctual_lights.len(),
            1,
            "{:?}",
            scene.punctual_lights
        );
        let sun = &scene.punctual_lights[0];
        assert_eq!(sun.kind, pathregen::scene::PunctualKind::Directional);
        assert_eq!(sun.intensity, 2049.0);
        assert!(
            sun.direction.y < -0.5,
            "the sun points up: {}",
            sun.direction
        );
    }
}

#[test]
fn the_built_in_cornell_box_is_the_shared_one() {
    let Some(path) = common::shared("scenes/cornell-box/cornell-box.gltf") else {
        return;
    };
    let file = load_gltf(&path).unwrap();
    let builtin = pathregen::scene::cornell_box();
    assert_eq!(file.triangles.len(), builtin.triangles.len());
    let key = |s: &pathregen::scene::Scene| {
        let mut v: Vec<([u32; 9], String)> = s
            .triangles
            .iter()
            .map(|t| {
                let mut k = [0u32; 9];
                for (i, p) in t.positions.iter().enumerate() {
                    for c in 0..3 {
                        k[i * 3 + c] = p[c].to_bits();
                    }
                }
                (k, s.materials[t.material as usize].name.clone())
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        key(&file),
        key(&builtin),
        "triangles (bit-exact positions) or materials differ"
    );
    for m in &builtin.materials {
        let f = file.materials.iter().find(|x| x.name == m.name).unwrap();
        assert!(
            (f.base_color - m.base_color).abs().max_element() < 1e-6,
            "{}",
            m.name
        );
        assert!(
            (f.emission - m.emission).abs().max_element() < 1e-4,
            "{}",
            m.name
        );
        assert_eq!(f.double_sided, m.double_sided);
    }
    assert!(file.unmodelled.0.is_empty(), "{:?}", file.unmodelled.0);
    let (a, b) = (file.camera, builtin.camera);
    assert!((a.position - b.position).length() < 1e-6 && (a.yfov - b.yfov).abs() < 1e-6);
    let fa = (a.target - a.position).normalize();
    let fb = (b.target - b.position).normalize();
    assert!((fa - fb).length() < 1e-6);
}

#[test]
fn a_missing_file_is_an_error_naming_it() {
    let e = load_gltf(std::path::Path::new("/nonexistent/scene.gltf")).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/scene.gltf"));
}
