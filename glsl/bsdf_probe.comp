// The BSDF probe (tests/bsdf.rs): bsdf.glsl sampled and evaluated for one surface, for
// the chi-square test of bsdf_sample against bsdf_pdf, the white furnace and
// reciprocity (pbrt-v4's and Mitsuba's BSDF tests). Every feature is on (the
// specialization constant's default), so it runs the full glTF BSDF.
#version 460
#define TRACKS_MEDIA
#include "bsdf.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(scalar, set = 0, binding = BINDING_PROBE_IN) readonly buffer ProbeIn {
    BsdfProbeParams params;
    vec3 directions[];
};
layout(scalar, set = 0, binding = BINDING_PROBE_OUT) writeonly buffer ProbeOut { float words[]; };

Surface probe_surface() {
    Surface s;
    s.position = vec3(0.0);
    s.geometric_normal = params.normal;
    s.shading_normal = params.normal;
    s.material = 0u;
    s.albedo = params.base_color;
    s.metallic = params.metallic;
    s.roughness = params.roughness;
    s.specular = params.specular;
    s.specular_color = params.specular_color;
    s.ior = params.ior;
    s.transmission = params.transmission;
    s.thin_walled = params.volume == BSDF_PROBE_THIN_WALLED;
    s.entering = params.volume != BSDF_PROBE_LEAVING;
    s.emission = vec3(0.0);
    s.back_of_one_sided = false;
    s.light_pdf_area = 0.0;
    s.source_index = 0u;
    return s;
}

void put(uint i, uint k, float x) {
    words[i * BSDF_PROBE_WORDS + k] = x;
}

void put3(uint i, uint k, vec3 v) {
    put(i, k, v.x);
    put(i, k + 1u, v.y);
    put(i, k + 2u, v.z);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= params.count) {
        return;
    }
    Surface s = probe_surface();
    vec3 wo = params.wo;
    if (params.mode == BSDF_PROBE_SAMPLE) {
        uint rng = seed_sample(i, 0u, params.seed);
        vec3 u;
        u.x = random_float(rng);
        u.y = random_float(rng);
        u.z = random_float(rng);
        vec3 wi;
        float pdf;
        bool delta;
        vec3 weight = bsdf_sample(s, wo, u, wi, pdf, delta);
        put3(i, 0u, wi);
        put(i, 3u, pdf);
        put3(i, 4u, weight);
        put(i, 7u, delta ? 1.0 : 0.0);
        put(i, 8u, bsdf_pdf(s, wo, wi));
        put3(i, 9u, bsdf_eval_cos(s, wo, wi));
    } else {
        vec3 wi = directions[i];
        put(i, 0u, bsdf_pdf(s, wo, wi));
        put3(i, 1u, bsdf_eval_cos(s, wo, wi));
        put(i, 4u, bsdf_pdf(s, wi, wo));
        put3(i, 5u, bsdf_eval_cos(s, wi, wo));
        put3(i, 8u, vec3(0.0));
        put(i, 11u, 0.0);
    }
}
