//! The shading features a scene requires, derived from its content, so the renderer can
//! pick a kernel specialized to them ("model only what a scene requires"): a
//! Lambert-only scene runs a kernel with no texture, specular, alpha or light-type code.

use super::{AlphaMode, Scene};
use std::fmt;

/// What a scene's shading needs beyond Lambert surfaces lit by emissive triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ShadingFeatures {
    /// Any material samples a texture (base colour, metallic-roughness, emissive).
    pub textures: bool,
    /// Any material has a normal texture (needs tangents).
    pub normal_maps: bool,
    /// Any material has a GGX lobe: metallic > 0, or a dielectric specular layer.
    pub specular: bool,
    /// Any material is alpha-masked or blended (tested during traversal).
    pub alpha: bool,
    /// The scene has KHR_lights_punctual lights (point, spot, directional).
    pub punctual_lights: bool,
    /// Any material transmits (KHR_materials_transmission).
    pub transmission: bool,
    /// An environment (a map or a constant background) lights the scene.
    pub environment: bool,
}

impl ShadingFeatures {
    /// Every feature: the all-features kernel, for measuring what specialization saves.
    pub const ALL: Self = Self {
        textures: true,
        normal_maps: true,
        specular: true,
        alpha: true,
        punctual_lights: true,
        transmission: true,
        environment: true,
    };

    /// What `scene` requires.
    pub fn of(scene: &Scene) -> Self {
        let mut f = Self::default();
        for m in &scene.materials {
            f.textures |= m.base_color_texture.is_some()
                || m.metallic_roughness_texture.is_some()
                || m.emissive_texture.is_some();
            f.normal_maps |= m.normal_texture.is_some();
            f.specular |= m.metallic > 0.0 || m.specular > 0.0;
            f.alpha |= m.alpha_mode != AlphaMode::Opaque;
            f.transmission |= m.transmission > 0.0;
        }
        f.punctual_lights = !scene.punctual_lights.is_empty();
        f.environment = scene.environment.is_some();
        f
    }

    /// (name, on) in a fixed order.
    pub fn list(&self) -> [(&'static str, bool); 7] {
        [
            ("textures", self.textures),
            ("normal maps", self.normal_maps),
            ("specular", self.specular),
            ("alpha", self.alpha),
            ("punctual lights", self.punctual_lights),
            ("transmission", self.transmission),
            ("environment", self.environment),
        ]
    }
}

/// "lambert" when nothing beyond Lambert is needed, else "textures, specular, ...".
impl fmt::Display for ShadingFeatures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let on: Vec<&str> = self
            .list()
            .iter()
            .filter(|(_, on)| *on)
            .map(|(n, _)| *n)
            .collect();
        if on.is_empty() {
            write!(f, "lambert")
        } else {
            write!(f, "lambert + {}", on.join(", "))
        }
    }
}
