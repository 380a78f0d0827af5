//! The emitters of next-event estimation on the GPU: one discrete distribution over
//! every emitter by power (binding LIGHTS: emissive triangles, KHR_lights_punctual
//! lights, the environment), the punctual lights (PUNCTUAL_LIGHTS) and the environment
//! map with its sampling tables (ENVIRONMENT_MAP, ENVIRONMENT_TABLES).

use super::layout::{EnvironmentParams, Light, PunctualLight};
use super::shared::{environment_kind, light_kind, punctual_kind};
use crate::scene::{Environment, PunctualKind, Scene};

/// What the host computes for the emitter bindings.
pub(super) struct EmitterTables {
    /// The distribution, in pick order (cdf ascending, the last 1).
    pub lights: Vec<Light>,
    /// Per scene-order triangle: pick probability / area (0 if it does not emit), the
    /// area pdf of MIS when a BSDF ray hits it.
    pub light_pdf_area: Vec<f32>,
    pub punctual: Vec<PunctualLight>,
    /// `EnvironmentParams` followed by the marginal and conditional CDFs, as 32-bit words.
    pub environment_tables: Vec<u32>,
    /// The map's RGB texels (one black texel when there is none).
    pub environment_texels: Vec<[f32; 3]>,
}

impl EmitterTables {
    /// Builds them for `scene`; `slot_of[t]` is scene triangle t's BVH-order index.
    pub fn new(scene: &Scene, slot_of: &[u32]) -> Self {
        let radius = scene.bounding_radius();
        // (kind, index, power, area)
        let mut emitters: Vec<(u32, u32, f64, f32)> = Vec::new();
        for l in &scene.lights {
            emitters.push((light_kind::TRIANGLE, l.triangle, l.power, l.area));
        }
        let mut punctual = Vec::new();
        for (i, l) in scene.punctual_lights.iter().enumerate() {
            emitters.push((light_kind::PUNCTUAL, i as u32, l.power(radius), 0.0));
            let (cone_scale, cone_offset) = l.cone_scale_offset();
            punctual.push(PunctualLight {
                position: l.position.into(),
                kind: match l.kind {
                    PunctualKind::Point => punctual_kind::POINT,
                    PunctualKind::Spot { .. } => punctual_kind::SPOT,
                    PunctualKind::Directional => punctual_kind::DIRECTIONAL,
                },
                direction: l.direction.into(),
                inv_range: l.range.map_or(0.0, |r| 1.0 / r),
                intensity: l.radiometric().into(),
                cone_scale,
                cone_offset,
                _pad: [0; 3],
            });
        }
        let mut params = EnvironmentParams::default();
        let mut cdfs: Vec<f32> = Vec::new();
        let mut environment_texels = vec![[0.0f32; 3]];
        match &scene.environment {
            None => params.kind = environment_kind::NONE,
            Some(Environment::Constant(l)) => {
                params.kind = environment_kind::CONSTANT;
                params.radiance = (*l).into();
                emitters.push((light_kind::ENVIRONMENT, 0, scene_power(scene, radius), 0.0));
            }
            Some(Environment::Map(m)) => {
                params.kind = environment_kind::MAP;
                params.radiance = [1.0; 3];
                params.width = m.width;
                params.height = m.height;
                let d = m.distribution();
                // A black map is never sampled (escaped rays still see it: black).
                if d.is_samplable() {
                    emitters.push((light_kind::ENVIRONMENT, 0, scene_power(scene, radius), 0.0));
                }
                cdfs = d.marginal_cdf;
                cdfs.extend_from_slice(&d.conditional_cdf);
                environment_texels = m.texels.iter().map(|t| (*t).into()).collect();
            }
        }
        emitters.retain(|e| e.2 > 0.0 && e.2.is_finite());
        let total: f64 = emitters.iter().map(|e| e.2).sum();
        let mut light_pdf_area = vec![0f32; scene.triangles.len()];
        let mut lights = Vec::with_capacity(emitters.len());
        let mut cdf = 0f64;
        for &(kind, index, power, area) in &emitters {
            let p = power / total;
            cdf += p;
            let index = if kind == light_kind::TRIANGLE {
                light_pdf_area[index as usize] = p as f32 / area;
                slot_of[index as usize]
            } else {
                index
            };
            if kind == light_kind::ENVIRONMENT {
                params.pick_probability = p as f32;
            }
            lights.push(Light {
                kind,
                index,
                cdf: cdf as f32,
                pick_probability: p as f32,
                area,
                _pad: [0; 3],
            });
        }
        if let Some(last) = lights.last_mut() {
            last.cdf = 1.0;
        }
        let mut environment_tables: Vec<u32> = bytemuck::cast_slice(&[params]).to_vec();
        environment_tables.extend(cdfs.iter().map(|c| c.to_bits()));
        // Whole 16-byte texels, for reading as texel buffers (glsl/lights.glsl).
        environment_tables.resize(environment_tables.len().next_multiple_of(4), 0);
        environment_texels.resize(environment_texels.len().next_multiple_of(4), [0.0; 3]);
        Self {
            lights,
            light_pdf_area,
            punctual,
            environment_tables,
            environment_texels,
        }
    }
}

/// The environment's power into the bounding sphere (0 without one).
fn scene_power(scene: &Scene, radius: f32) -> f64 {
    scene.environment.as_ref().map_or(0.0, |e| e.power(radius))
}
