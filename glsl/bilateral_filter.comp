// The joint (cross) bilateral filter (Eisemann and Durand 2004; Petschnigg et al. 2004):
// each pixel becomes the weighted mean of the pixels in a (2r+1)² window, with
//
//   w(p, q) = exp(-k_s |p - q|²  -  k_n |n_p - n_q|²  -  k_d ((z_p - z_q) / z_p)²
//                 -  k_a |a_p - a_q|²  [ -  k_c |c_p - c_q|² ] )
//
// where n, z, a are the guides of the pixel-centre primary hit (normal, depth, albedo),
// not the noisy colour, so edges and material boundaries survive a 1-spp image. Only
// pixels of one guide_class mix: misses, surfaces, each emitter; and pixels split by
// an edge (shared::guide_class::MIXED) only with pixels split the same way. With
// DEMODULATE the filter averages irradiance c / a and multiplies the centre's albedo
// back, so a material boundary inside the window keeps its contrast even where the
// albedo term is soft.
// One workgroup filters one FILTER_TILE x FILTER_TILE tile of the image.
#version 460
#include "layout.glsl"

layout(local_size_x = FILTER_TILE * FILTER_TILE) in;
layout(constant_id = FILTER_SPEC_DEMODULATE) const bool DEMODULATE = false;
layout(constant_id = FILTER_SPEC_COLOR_WEIGHT) const bool COLOR_WEIGHT = false;
layout(push_constant) uniform Push { FilterDispatchParams params; };
layout(scalar, set = 0, binding = BINDING_FILTER_INPUT) readonly buffer FilterInput { vec3 radiance_in[]; };
layout(scalar, set = 0, binding = BINDING_FILTER_GUIDES) readonly buffer FilterGuides { FilterGuide guides[]; };
layout(scalar, set = 0, binding = BINDING_FILTER_OUTPUT) writeonly buffer FilterOutput { vec3 radiance_out[]; };

// Demodulation divides by the albedo; a black surface is divided by this instead and
// multiplied by the same, so the round trip is exact up to rounding.
const float ALBEDO_FLOOR = 1e-3;

vec3 demodulate(vec3 radiance, vec3 albedo) {
    return DEMODULATE ? radiance / max(albedo, vec3(ALBEDO_FLOOR)) : radiance;
}

void main() {
    uint tile = params.tile_offset + gl_WorkGroupID.x;
    uint x = (tile % params.tiles_x) * FILTER_TILE + gl_LocalInvocationID.x % FILTER_TILE;
    uint y = (tile / params.tiles_x) * FILTER_TILE + gl_LocalInvocationID.x / FILTER_TILE;
    if (x >= params.width || y >= params.height) {
        return;
    }
    uint p = y * params.width + x;
    FilterGuide gp = guides[p];
    vec3 cp = demodulate(radiance_in[p], gp.albedo);
    float inv_depth = 1.0 / max(gp.depth, 1e-30);
    // A pixel split by an edge mixes only with pixels split alike, within a narrower
    // window: along a slanted outline its coverage (and colour) ramps from pixel to
    // pixel, which a small symmetric window averages with little bias.
    bool mixed = (gp.guide_class & GUIDE_MIXED) != 0u;
    int r = int(mixed ? min(params.radius, params.mixed_radius) : params.radius);
    float k_spatial = mixed ? params.k_spatial_mixed : params.k_spatial;
    int x0 = max(int(x) - r, 0), x1 = min(int(x) + r, int(params.width) - 1);
    int y0 = max(int(y) - r, 0), y1 = min(int(y) + r, int(params.height) - 1);
    vec3 sum = vec3(0.0);
    float weight_sum = 0.0;
    for (int qy = y0; qy <= y1; qy++) {
        float dy = float(qy - int(y));
        for (int qx = x0; qx <= x1; qx++) {
            uint q = uint(qy) * params.width + uint(qx);
            FilterGuide gq = guides[q];
            if (gq.guide_class != gp.guide_class) {
                continue;
            }
            vec3 cq = demodulate(radiance_in[q], gq.albedo);
            float dx = float(qx - int(x));
            vec3 dn = gp.normal - gq.normal;
            vec3 da = gp.albedo - gq.albedo;
            float dz = (gp.depth - gq.depth) * inv_depth;
            float e = k_spatial * (dx * dx + dy * dy) + params.k_normal * dot(dn, dn)
                + params.k_depth * dz * dz + params.k_albedo * dot(da, da);
            if (COLOR_WEIGHT) {
                vec3 dc = cp - cq;
                e += params.k_color * dot(dc, dc);
            }
            float w = exp(-e);
            sum += w * cq;
            weight_sum += w;
        }
    }
    // The centre pixel has weight exp(0) = 1, so weight_sum >= 1.
    vec3 filtered = sum / weight_sum;
    if (DEMODULATE) {
        filtered *= max(gp.albedo, vec3(ALBEDO_FLOOR));
    }
    radiance_out[p] = filtered;
}
