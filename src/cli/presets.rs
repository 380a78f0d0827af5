//! Benchmark scenes: the built-in Cornell box and the paper's scenes under ../shared,
//! with cameras inside them (the files have none).

use super::SceneArgs;
use anyhow::{anyhow, bail, Result};
use glam::Vec3;
use std::path::{Path, PathBuf};

pub struct Preset {
    pub name: &'static str,
    /// Path under the shared folder; `None` is the built-in Cornell box.
    pub file: Option<&'static str>,
    pub camera: Option<(Vec3, Vec3, f32)>,
}

pub const PRESETS: &[Preset] = &[
    Preset {
        name: "cornell-box",
        file: None,
        camera: None,
    },
    Preset {
        name: "sibenik",
        file: Some("scenes/sibenik/sibenik-lit.gltf"),
        camera: Some((
            Vec3::new(-17.0, -11.0, 0.0),
            Vec3::new(10.0, -9.0, 0.0),
            70.0,
        )),
    },
    Preset {
        name: "sponza-dabrovic",
        file: Some("scenes/sponza-dabrovic/sponza-dabrovic-skylight.gltf"),
        camera: Some((Vec3::new(-13.0, 3.0, 0.0), Vec3::new(10.0, 5.0, 0.0), 70.0)),
    },
    Preset {
        name: "cornell-box-mcguire",
        file: Some("scenes/cornell-box-mcguire/CornellBox-Empty-CO.gltf"),
        camera: Some((Vec3::new(0.0, 1.0, 3.4), Vec3::new(0.0, 1.0, 0.0), 40.0)),
    },
];

impl Preset {
    /// Scene flags for this preset; its file missing under `shared` is an error.
    pub fn scene_args(&self, shared: &Path, device: &Option<String>) -> Result<SceneArgs> {
        let scene: Option<PathBuf> = match self.file {
            None => None,
            Some(rel) => {
                let p = shared.join(rel);
                if !p.is_file() {
                    bail!(
                        "scene {}: {} is missing (the shared folder is --shared DIR, else \
                         $PATHREGEN_SHARED, else ../shared beside the project)",
                        self.name,
                        p.display()
                    );
                }
                Some(p)
            }
        };
        Ok(SceneArgs {
            scene,
            device: device.clone(),
            camera: None,
            camera_pos: self.camera.map(|c| c.0),
            camera_target: self.camera.map(|c| c.1),
            camera_up: None,
            fov: self.camera.map(|c| c.2),
            aperture: None,
            focus_distance: None,
            reflectance_scale: None,
            allow_external_files: false,
            env: None,
            background: None,
        })
    }
}

/// `user`'s scene flags with SCENE resolved: a path that is not a file but a preset's
/// name is that preset under `shared`, its camera filling the camera flags not given.
pub fn resolve_scene(user: &SceneArgs, shared: &Path) -> Result<SceneArgs> {
    let Some(path) = &user.scene else {
        return Ok(user.clone());
    };
    if path.exists() {
        return Ok(user.clone());
    }
    let name = path.to_string_lossy();
    let Some(preset) = find(&name) else {
        bail!("{name}: no such file, nor a scene name ({})", names());
    };
    let p = preset.scene_args(shared, &user.device)?;
    Ok(SceneArgs {
        scene: p.scene,
        camera_pos: user.camera_pos.or(p.camera_pos),
        camera_target: user.camera_target.or(p.camera_target),
        fov: user.fov.or(p.fov),
        ..user.clone()
    })
}

/// The names of every preset, for messages.
pub fn names() -> String {
    PRESETS
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The preset called `name`, if any.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The presets `only` names, in the order given (every preset when `None`); an unknown
/// or repeated name is an error.
pub fn select(only: &Option<Vec<String>>) -> Result<Vec<&'static Preset>> {
    let Some(only) = only else {
        return Ok(PRESETS.iter().collect());
    };
    if only.is_empty() {
        bail!("no scene named: give one or more of {}", names());
    }
    let mut out: Vec<&'static Preset> = Vec::new();
    for name in only {
        let p = find(name)
            .ok_or_else(|| anyhow!("unknown scene '{name}': the scenes are {}", names()))?;
        if out.iter().any(|q| q.name == p.name) {
            bail!("scene '{name}' is named twice");
        }
        out.push(p);
    }
    Ok(out)
}

/// The shared folder (scenes/ and reference/): `flag` if given, else
/// `$PATHREGEN_SHARED`, else `../shared` beside the crate's manifest, so the default
/// does not depend on the current folder.
pub fn shared_dir(flag: &Option<PathBuf>) -> PathBuf {
    if let Some(p) = flag {
        return p.clone();
    }
    match std::env::var_os("PATHREGEN_SHARED") {
        Some(v) if !v.is_empty() => PathBuf::from(v),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"),
    }
}
