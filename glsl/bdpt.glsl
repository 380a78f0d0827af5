// Bidirectional path tracing (Lafortune and Willems 1993; Veach 1997 ch. 10) with path
// regeneration (Novák et al. 2010 §3.4): what the light and eye subpath kernels share.
//
// Notation (docs/bdpt.md): an eye subpath z_0 (camera) .. z_{t-1}, a light subpath y_0
// (on an emitter) .. y_{s-1}; strategy (s, t) joins them into a path of k = s + t - 1
// segments. Kept: s = 0 (the eye path hits an emitter), s = 1 (light sampling), s >= 2
// (a connection to the light subpath's y_{s-1}), t = 1 (y_{s-1} seen by the camera,
// splatted). Paths longer than lm segments are cut, as in path tracing (§3.3).
//
// MIS: the power heuristic over every strategy of a path, computed in O(1) per
// connection from two partial sums carried along each subpath (d_vcm, d_vc: Georgiev
// 2012, "Implementing Vertex Connection and Merging", with merging off). Area-measure
// conversions use geometric normals throughout, and Russian roulette's continuation
// probability enters every directional pdf, on both sides alike, so that the weights of
// the strategies of one path sum to 1.
#ifndef BDPT_GLSL
#define BDPT_GLSL

// Solid dielectrics (KHR_materials_volume) refract, and absorb inside (surface.glsl), as
// in trace_paths: closed meshes wound outward, one medium at a time (no nesting),
// cameras and emitters outside every solid.
#define TRACKS_MEDIA
#include "bsdf.glsl"
#include "surface.glsl"

layout(scalar, set = 0, binding = BINDING_LIGHT_VERTICES) buffer LightVertices {
    BdptParams bdpt;
    LightVertex light_vertices[];
};

// The power heuristic's exponent (beta = 2) applied to a pdf ratio.
float mis(float x) {
    return x * x;
}

// The index of vertex y_i (i >= 1) of light subpath `path`.
uint light_vertex_index(uint path, uint i) {
    return path * bdpt.vertex_stride + i - 1u;
}

// Debug (BdptParams): strategy (s, t)'s weight w, 0 if filtered out, 1 if unweighted.
float strategy_weight(uint s, uint t, float w) {
    if (bdpt.strategy_t != 0u && (s != bdpt.strategy_s || t != bdpt.strategy_t)) {
        return 0.0;
    }
    if (bdpt.path_length != 0u && s + t - 1u != bdpt.path_length) {
        return 0.0;
    }
    return (bdpt.flags & BDPT_UNWEIGHTED) != 0u ? 1.0 : w;
}

// Debug path records (BdptParams::record_slots > 0; src/render/bdpt.rs PathRecord):
// per job, slot 0 the header, 1 the y_0 of the job's light subpath, 2 .. 2 + lm the eye
// subpath's z_1 .. z_lm, then the recorded path x_0 .. x_{k-1}.
bool recording_paths() {
    return bdpt.record_slots != 0u;
}

uint record_slot(uint job, uint i) {
    return bdpt.record_base + job * bdpt.record_slots + i;
}

// Slot of the recorded path's vertex x_i.
uint record_path_slot(uint job, uint i) {
    return record_slot(job, 2u + frame.max_depth + i);
}

// A surface point of a record: position, scene-order triangle, barycentrics.
LightVertex record_point(vec3 position, uint bvh_triangle, vec2 b) {
    LightVertex r;
    r.position = position;
    r.triangle = load_triangle_shading(bvh_triangle).source_index;
    r.arrival = vec3(0.0);
    r.b1 = b.x;
    r.throughput = vec3(0.0);
    r.b2 = b.y;
    r.d_vcm = 0.0;
    r.d_vc = 0.0;
    r.path_vertices = 0u;
    r._pad = 0u;
    return r;
}

// The record's light vertex y_i of light subpath `path` (i >= 1) as a record point.
LightVertex record_light_vertex(uint path, uint i) {
    LightVertex v = light_vertices[light_vertex_index(path, i)];
    return record_point(v.position, v.triangle, vec2(v.b1, v.b2));
}

// The record's x_0 .. x_i: y_0 .. y_i of light subpath `path`.
void record_light_subpath(uint job, uint path, uint i) {
    light_vertices[record_path_slot(job, 0u)] = light_vertices[record_slot(path, 1u)];
    for (uint j = 1u; j <= i; j++) {
        light_vertices[record_path_slot(job, j)] = record_light_vertex(path, j);
    }
}

// Whether job's record is still empty and (s, t) is the strategy being recorded.
bool wants_record(uint job, uint s, uint t) {
    return recording_paths() && s == bdpt.strategy_s && t == bdpt.strategy_t
        && light_vertices[record_slot(job, 0u)].path_vertices == 0u;
}

// Closes job's record of a k-segment path made by (s, t) with MIS weight w and
// weighted contribution c (to the pixel's estimate, before light tracing's P / M).
void finish_record(uint job, uint s, uint t, uint k, float w, vec3 c) {
    LightVertex h = record_point(c, 0u, vec2(w, 0.0));
    h.triangle = s;
    h._pad = t;
    h.path_vertices = k;
    light_vertices[record_slot(job, 0u)] = h;
}

// The surface at a stored light vertex, rebuilt as the light subpath's hit made it.
Surface light_vertex_surface(LightVertex v) {
    TriangleHit h;
    h.t = 0.0;
    h.triangle = v.triangle;
    h.b1 = v.b1;
    h.b2 = v.b2;
    return surface_at(h, v.arrival);
}

// A ray origin at s, offset to the side that direction w leaves into (behind the
// surface for transmission).
vec3 offset_toward(Surface s, vec3 w) {
    return offset_ray_origin(s.position, dot(w, s.geometric_normal) < 0.0 ? -s.geometric_normal : s.geometric_normal);
}

// Whether the segment from a ray origin (already offset off its surface) to a point is
// free, the point's own surface excepted. The ray aims from the origin itself: aimed
// along the direction between the unoffset vertices, it would pass the point at the
// offset's distance and, where the point's surface faces the origin's (two walls a short
// way apart), cross that surface before the 1e-4 margin ends it, so that connections
// across a narrow gap read as occluded.
bool segment_unoccluded(vec3 origin, vec3 target) {
    vec3 d = target - origin;
    float dist = length(d);
    return dist > 0.0 && !trace_any(origin, d / dist, dist * (1.0 - 1e-4));
}

// The solid (a material index) that a segment leaving s along w runs through, or
// 0xffffffff: inside s's own solid when w points against its outward (wound) normal.
uint medium_entered(Surface s, vec3 w) {
    if (HAS_TRANSMISSION && !s.thin_walled) {
        vec3 outward = s.entering ? s.geometric_normal : -s.geometric_normal;
        if (dot(w, outward) < 0.0) {
            return s.material;
        }
    }
    return 0xffffffffu;
}

// Beer-Lambert over `dist` inside solid `medium` (KHR_materials_volume:
// attenuationColor^(t / attenuationDistance) = exp(-sigma_a t)); 1 outside.
vec3 medium_transmittance(uint medium, float dist) {
    return HAS_TRANSMISSION && medium != 0xffffffffu ? exp(-load_material(medium).absorption * dist) : vec3(1.0);
}

// Subpath state flags: the solid the next segment runs through (PATH_IN_MEDIUM, the
// material above PATH_MEDIUM_SHIFT), as trace_paths keeps it.
uint path_medium(uint flags) {
    return (flags & PATH_IN_MEDIUM) != 0u ? flags >> PATH_MEDIUM_SHIFT : 0xffffffffu;
}

uint with_medium(uint flags, uint medium) {
    flags &= ~(PATH_IN_MEDIUM | (0xffffu << PATH_MEDIUM_SHIFT));
    return medium <= 0xffffu ? flags | PATH_IN_MEDIUM | (medium << PATH_MEDIUM_SHIFT) : flags;
}

// The MIS quantities after a scattering at a vertex (Georgiev 2012; docs/bdpt.md):
// forward and reverse pdfs (solid angle, times the continuation probability) and the
// |cos| (geometric normal) of the arrival and departure directions. For a delta
// sample, pdf_fwd and pdf_rev are the probabilities of its lobe in the two directions,
// and the strategies that would join the subpaths at this vertex (which cannot end on
// a delta lobe) drop out: d_vcm 0, d_vc carried through the ratio of the two Dirac
// densities per projected solid angle, (n_in / n_out)^2 for a refraction from the
// arrival side's ior n_in to the departure side's n_out (by the etendue, n^2 dsigma is
// conserved), 1 for a mirror or a thin pane.
void mis_scatter(inout float d_vcm, inout float d_vc, bool delta, float pdf_fwd, float pdf_rev,
                 float cos_in, float cos_out, float delta_measure) {
    if (delta) {
        d_vc *= mis(cos_in * delta_measure * pdf_rev / pdf_fwd);
        d_vcm = 0.0;
    } else {
        d_vc = mis(cos_out / pdf_fwd) * (d_vc * mis(pdf_rev) + d_vcm);
        d_vcm = mis(1.0 / pdf_fwd);
    }
}

// (n_in / n_out)^2 of a delta sample from w_in's side to w_out's: 1 / eta^2 through a
// solid dielectric's surface, 1 otherwise.
float delta_measure_ratio(Surface s, vec3 w_in, vec3 w_out) {
    BsdfFrame f = bsdf_frame(s, w_in);
    return f.solid && dot(w_out, f.ng) < 0.0 ? 1.0 / (f.eta * f.eta) : 1.0;
}

// Russian roulette's continuation probability at a vertex (as trace_paths plays it).
float continuation_probability(Surface s) {
    return bsdf_albedo_max(s);
}

// The adjoint BSDF factor of a light subpath at a vertex (Veach §5.3, pbrt-v4
// CorrectShadingNormal): light arrives from w_light and leaves toward w_out. Returns
// f(w_out, w_light) |w_light . n_s| |w_out . n_g| / |w_light . n_g|, what multiplies the
// subpath weight per unit projected solid angle of w_out, so that with shading normals
// light and eye subpaths carry the same measurement contribution.
vec3 adjoint_bsdf_cos(Surface s, vec3 w_light, vec3 w_out) {
    float cos_light_g = abs(dot(s.geometric_normal, w_light));
    if (!(cos_light_g > 0.0)) {
        return vec3(0.0);
    }
    return bsdf_eval_cos(s, w_out, w_light) * (abs(dot(s.geometric_normal, w_out)) / cos_light_g);
}

// The adjoint of a delta sample (a light subpath meeting a smooth mirror, pane or
// refraction): bsdf_sample(s, w_light) returned the radiance weight for light flowing
// w_out -> w_light; importance flows the other way. Refraction's radiance scale
// 1 / eta^2 (eta = n(w_out side) / n(w_light side)) is undone (pbrt-v4
// TransportMode::Importance), and shading normals are corrected as for every adjoint
// (Veach §5.3). Returns the weight per unit lobe probability (f cos / pdf).
vec3 adjoint_delta_weight(Surface s, vec3 w_light, vec3 w_out, vec3 weight) {
    float cos_light_g = abs(dot(s.geometric_normal, w_light));
    float cos_out_s = abs(dot(s.shading_normal, w_out));
    if (!(cos_light_g > 0.0) || !(cos_out_s > 0.0)) {
        return vec3(0.0);
    }
    BsdfFrame f = bsdf_frame(s, w_light);
    float scale = f.solid && dot(w_out, f.ng) < 0.0 ? f.eta * f.eta : 1.0;
    return weight * scale * (abs(dot(s.shading_normal, w_light)) * abs(dot(s.geometric_normal, w_out))
        / (cos_light_g * cos_out_s));
}

#endif
