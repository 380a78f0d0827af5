//! Benchmark scenes: the built-in Cornell box and the paper's scenes under ../shared,
//! with cameras inside them (the files have none).

use super::SceneArgs;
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
    /// Scene flags for this preset, or `None` (with a notice) if its file is missing.
    pub fn scene_args(&self, shared: &Path, device: &Option<String>) -> Option<SceneArgs> {
        let scene: Option<PathBuf> = match self.file {
            None => None,
            Some(rel) => {
                let p = shared.join(rel);
                if !p.is_file() {
                    eprintln!("notice: skipping {}: {} is missing", self.name, p.display());
                    return None;
                }
                Some(p)
            }
        };
        Some(SceneArgs {
            scene,
            device: device.clone(),
            camera_pos: self.camera.map(|c| c.0),
            camera_target: self.camera.map(|c| c.1),
            camera_up: None,
            fov: self.camera.map(|c| c.2),
            aperture: None,
            focus_distance: None,
            reflectance_scale: None,
        })
    }
}
