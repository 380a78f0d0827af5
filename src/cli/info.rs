//! `pathregen info SCENE`: what a scene holds and how pathregen will render it, without
//! opening a device.

use super::{fixed, fmt_point, framing_notice, shown};
use anyhow::Result;
use clap::Args;
use pathregen::scene::{Projection, PunctualKind, Scene};
use std::path::PathBuf;

#[derive(Args, Debug, Clone)]
pub struct InfoArgs {
    /// A .gltf or .glb file; omitted: the built-in Cornell box.
    pub scene: Option<PathBuf>,
    /// Let the scene's URIs name files outside its folder.
    #[arg(long)]
    pub allow_external_files: bool,
}

pub fn run(a: InfoArgs) -> Result<i32> {
    let scene = match &a.scene {
        Some(p) => pathregen::scene::load_gltf_with(
            p,
            &pathregen::scene::LoadOptions {
                allow_external_files: a.allow_external_files,
            },
        )?,
        None => pathregen::scene::cornell_box(),
    };
    print!("{}", report(&scene));
    Ok(0)
}

fn list(items: impl IntoIterator<Item = String>) -> String {
    let v: Vec<String> = items.into_iter().collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join("; ")
    }
}

fn rgb(v: glam::Vec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z)
}

/// The report, one fact a line.
fn report(scene: &Scene) -> String {
    let mut out = Vec::new();
    out.push(format!("scene: {}", scene.name));
    out.push(format!("triangles: {}", scene.triangles.len()));
    let emissive = scene.materials.iter().filter(|m| m.is_emissive()).count();
    out.push(format!(
        "materials: {} ({emissive} emissive)",
        scene.materials.len()
    ));
    for (i, m) in scene.materials.iter().enumerate() {
        let mut line = format!("  {i} '{}': base colour {}", m.name, rgb(m.base_color));
        if m.is_emissive() {
            line.push_str(&format!(", emission {}", rgb(m.emission)));
        }
        if m.double_sided {
            line.push_str(", double-sided");
        }
        out.push(line);
    }
    let power = scene.lights.iter().fold(0.0, |a, l| a + l.power); // not -0.0
    out.push(format!(
        "lights: {} emissive triangles, power {} W",
        scene.lights.len(),
        fixed(power, 4)
    ));
    if !scene.punctual_lights.is_empty() {
        out.push(format!("punctual lights: {}", scene.punctual_lights.len()));
    }
    let radius = scene.bounding_radius();
    for (i, l) in scene.punctual_lights.iter().enumerate() {
        let (kind, unit) = match l.kind {
            PunctualKind::Point => ("point".to_string(), "cd"),
            PunctualKind::Spot {
                inner_cone,
                outer_cone,
            } => (
                format!(
                    "spot (cone {:.1} to {:.1} degrees)",
                    inner_cone.to_degrees(),
                    outer_cone.to_degrees()
                ),
                "cd",
            ),
            PunctualKind::Directional => ("directional".to_string(), "lux"),
        };
        out.push(format!(
            "  {i} '{}': {kind}, intensity {} {unit}, colour ({:.3}, {:.3}, {:.3}), power {} W",
            l.name,
            shown(l.intensity),
            l.color.x,
            l.color.y,
            l.color.z,
            fixed(l.power(radius), 4)
        ));
    }
    if scene.cameras.is_empty() {
        out.push("cameras: none".into());
    } else {
        out.push(format!("cameras: {}", scene.cameras.len()));
    }
    for (i, c) in scene.cameras.iter().enumerate() {
        let kind = match c.camera.projection {
            Projection::Perspective => {
                format!(
                    "perspective, yfov {:.1} degrees",
                    c.camera.yfov.to_degrees()
                )
            }
            Projection::Orthographic { xmag, ymag } => {
                format!("orthographic, xmag {xmag}, ymag {ymag}")
            }
        };
        out.push(format!("  {i} '{}': {kind}", c.name));
    }
    if let Some(n) = framing_notice(scene) {
        out.push(format!("automatic camera: {n}"));
    }
    let (lo, hi) = scene.bounds();
    let offset = scene.world_offset.as_vec3();
    out.push(format!(
        "bounds: {} to {} (size {})",
        fmt_point(lo + offset),
        fmt_point(hi + offset),
        fmt_point(hi - lo)
    ));
    out.push(format!(
        "mean reflectance rho_S: {:.4}",
        scene.mean_reflectance()
    ));
    out.push(format!(
        "features: {}",
        list(scene.features.iter().cloned())
    ));
    out.push(format!(
        "not modelled: {}",
        list(scene.unmodelled.0.iter().cloned())
    ));
    out.push(format!(
        "approximated: {}",
        list(scene.approximations.iter().cloned())
    ));
    out.push(format!(
        "warnings: {}",
        list(scene.warnings.iter().cloned())
    ));
    out.join("\n") + "\n"
}
