// BDPT light subpaths (docs/bdpt.md): one per pixel sample of the batch, traced into
// LIGHT_VERTICES for the eye subpaths to connect to, each vertex also connected to the
// camera (strategy t = 1) and splatted into SPLAT_FILM.
//
// Light subpath j of a batch is seeded by the pixel and sample index of the batch's
// job j (seed_light_path), so the pool does not depend on which lane traced what. Its
// length follows the lm rule: it stores y_1 .. y_{lm-1} at most (a longer vertex would
// only make paths of more than lm segments).
//
// Compiled as two pipelines by ALLOW_REGENERATION, as trace_paths is: with it, a lane
// whose subpath ended takes the next light subpath of the pool at once (§3.1, PR);
// without, each lane traces one (NO, and the closing dispatches).
#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_vote : require

#include "bdpt.glsl"
#include "camera.glsl"
#include "lights.glsl"
#include "sampling.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ALLOW_REGENERATION = false;

layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_PATH_STATES) buffer LightPathStates { SubpathState path_states[]; };
// Next light subpath to hand out; the host sets it to the lane count before a batch.
#include "job_pool.glsl"
layout(scalar, set = 0, binding = BINDING_COUNTERS) buffer CounterBuffer { Counters counters; };
layout(scalar, set = 0, binding = BINDING_SPLAT_FILM) buffer SplatFilm { SplatPixel splat_film[]; };

#define INFINITY uintBitsToFloat(0x7f800000u)

// This bounce's counts, summed over the subgroup at each bounce's end (fold_counts),
// so that no lane carries them through the next bounce's traversal.
uint extension_rays = 0u;
uint shadow_rays = 0u;
uint light_paths = 0u;
uvec3 subgroup_counts = uvec3(0u);  // extension rays, shadow rays, light paths

// Called in uniform control flow. A lane traces at most one ray of each kind a bounce;
// it may end two light subpaths (its own, and a restart that has no first segment).
void fold_counts() {
    subgroup_counts += uvec3(subgroupBallotBitCount(subgroupBallot(extension_rays != 0u)),
                             subgroupBallotBitCount(subgroupBallot(shadow_rays != 0u)), subgroupAdd(light_paths));
    extension_rays = 0u;
    shadow_rays = 0u;
    light_paths = 0u;
}

// A lane keeps in registers only what its bounces read: not the slot's radiance (an
// eye subpath's) nor its counters, which the dispatch's counters total.
SubpathState load_subpath_state(uint slot) {
    SubpathState s;
    s.ray_origin = path_states[slot].ray_origin;
    s.ray_direction = path_states[slot].ray_direction;
    s.throughput = path_states[slot].throughput;
    s.d_vcm = path_states[slot].d_vcm;
    s.d_vc = path_states[slot].d_vc;
    s.rng = path_states[slot].rng;
    s.depth = path_states[slot].depth;
    s.job = path_states[slot].job;
    s.flags = path_states[slot].flags;
    return s;
}

void store_subpath_state(uint slot, SubpathState s) {
    path_states[slot].ray_origin = s.ray_origin;
    path_states[slot].ray_direction = s.ray_direction;
    path_states[slot].throughput = s.throughput;
    path_states[slot].d_vcm = s.d_vcm;
    path_states[slot].d_vc = s.d_vc;
    path_states[slot].rng = s.rng;
    path_states[slot].depth = s.depth;
    path_states[slot].job = s.job;
    path_states[slot].flags = s.flags;
}

uint job_count() {
    return dispatch.pixel_count * dispatch.sample_count;
}

// Segments a light subpath may have: y_{lm-1} is the last vertex any strategy uses.
uint max_light_segments() {
    return frame.max_depth > 0u ? frame.max_depth - 1u : 0u;
}

// Adds v >= 0 to one channel of a splat pixel in 32.32 fixed point, exactly: the carry
// out of the fraction word is added to the whole word by the same invocation.
void splat_channel(uint pixel, uint c, float v) {
    v = min(v, 16777216.0);  // 2^24: a bound that keeps the whole word far from overflow
    if (!(v > 0.0)) {
        return;
    }
    float whole = floor(v);
    uint fraction = uint(min((v - whole) * 4294967296.0 + 0.5, 4294967040.0));
    uint old = atomicAdd(splat_film[pixel].fraction[c], fraction);
    uint carry = old + fraction < old ? 1u : 0u;
    uint w = uint(whole) + carry;
    if (w > 0u) {
        atomicAdd(splat_film[pixel].whole[c], w);
    }
}

// A connection of light vertex y_i to the camera whose shadow ray is yet to be traced:
// it is traced once the vertex's BSDF is sampled, so that the surface record is dead
// while the ray traverses (as trace_paths' shadow rays are, docs/results/gpu/h200-wave9).
struct CameraConnection {
    bool valid;
    vec3 origin;
    uint pixel;
    vec3 value;
    float w;
    uint i;
};

// Strategy t = 1 (light tracing): light vertex y_i seen by the camera. The value splatted
// is alpha_i f G We w over the whole image's importance; the host scales the splat film
// by pixels / light subpaths (docs/bdpt.md).
CameraConnection connect_to_camera(SubpathState s, Surface surf, vec3 w_light, uint i) {
    CameraConnection cc;
    cc.valid = false;
    uint pixel;
    float cos_camera;
    if (!camera_raster(surf.position, pixel, cos_camera)) {
        return cc;
    }
    vec3 to_camera = frame.camera_origin - surf.position;
    float dist2 = dot(to_camera, to_camera);
    float dist = sqrt(dist2);
    vec3 w_camera = to_camera / dist;
    vec3 f = adjoint_bsdf_cos(surf, w_light, w_camera);
    if (all(equal(f, vec3(0.0)))) {
        return cc;
    }
    float we = camera_importance(cos_camera);
    // MIS (docs/bdpt.md): the strategies with fewer light vertices, relative to this one,
    // which is sampled once per light subpath (one light subpath per pixel sample).
    float cos_y = abs(dot(surf.geometric_normal, w_camera));
    float camera_pdf_area = we * cos_y / dist2;
    float rev_pdf = bsdf_pdf(surf, w_camera, w_light) * continuation_probability(surf);
    float w_light_side = mis(camera_pdf_area) * (s.d_vcm + s.d_vc * mis(rev_pdf));
    float w = strategy_weight(i + 1u, 1u, 1.0 / (1.0 + w_light_side));
    bool recorded = wants_record(s.job, i + 1u, 1u);
    if (!(w > 0.0) && !recorded) {
        return cc;
    }
    vec3 value = s.throughput * f * (we * w / dist2);
    if (!recorded && (any(isnan(value)) || any(isinf(value)) || all(equal(value, vec3(0.0))))) {
        return cc;
    }
    cc.valid = true;
    cc.origin = offset_toward(surf, w_camera);
    cc.pixel = pixel;
    cc.value = value;
    cc.w = w;
    cc.i = i;
    return cc;
}

// Traces the connection's shadow ray and splats its value if the camera is unoccluded.
void resolve_camera_connection(SubpathState s, CameraConnection cc) {
    if (!cc.valid) {
        return;
    }
    shadow_rays += 1u;
    if (!segment_unoccluded(cc.origin, frame.camera_origin)) {
        return;
    }
    if (wants_record(s.job, cc.i + 1u, 1u)) {
        record_light_subpath(s.job, s.job, cc.i);
        finish_record(s.job, cc.i + 1u, 1u, cc.i + 1u, cc.w, cc.value);
    }
    if (!(cc.w > 0.0) || any(isnan(cc.value)) || any(isinf(cc.value))) {
        return;
    }
    splat_channel(cc.pixel, 0u, cc.value.r);
    splat_channel(cc.pixel, 1u, cc.value.g);
    splat_channel(cc.pixel, 2u, cc.value.b);
}

void end_light_path(inout SubpathState s) {
    s.flags &= ~PATH_ALIVE;
    light_vertices[light_vertex_index(s.job, 1u)].path_vertices = s.depth;
    light_paths += 1u;
}

// y_0 and the first segment's direction; the MIS quantities start as Georgiev's
// GenerateLightSample sets them (the s = 1 pdf of y_0 is light sampling's, pdf_area).
void start_light_path(inout SubpathState s, uint job) {
    s.job = job;
    uint pixel = dispatch.pixel_offset + job % dispatch.pixel_count;
    uint sample_index = dispatch.sample_base + job / dispatch.pixel_count;
    s.rng = seed_light_path(pixel, sample_index, frame.seed);
    s.depth = 0u;
    s.flags = PATH_ALIVE;
    light_vertices[light_vertex_index(job, 1u)].path_vertices = 0u;
    float u_pick = random_float(s.rng);
    vec2 u_point = vec2(random_float(s.rng), random_float(s.rng));
    float u_side = random_float(s.rng);
    vec2 u_dir = vec2(random_float(s.rng), random_float(s.rng));
    if (frame.light_count == 0u || max_light_segments() == 0u) {
        s.flags = 0u;
        light_paths += 1u;
        return;
    }
    LightEmission e = sample_light_emission(u_pick, u_point, u_side, u_dir);
    float cos_light = dot(e.normal, e.direction);
    float emission_pdf = e.pdf_area * e.pdf_direction;
    if (!(emission_pdf > 0.0) || !(cos_light > 0.0) || all(equal(e.radiance, vec3(0.0)))) {
        s.flags = 0u;
        light_paths += 1u;
        return;
    }
    if (recording_paths()) {
        light_vertices[record_slot(job, 1u)] = record_point(e.position, e.triangle, e.b);
    }
    s.throughput = e.radiance * (cos_light / emission_pdf);
    s.ray_origin = offset_ray_origin(e.position, e.normal);
    s.flags = with_medium(s.flags, 0xffffffffu);  // emitters are outside every solid
    s.ray_direction = e.direction;
    s.d_vcm = mis(e.pdf_area / emission_pdf);
    s.d_vc = mis(cos_light / emission_pdf);
}

void scatter_light(inout SubpathState s, Surface surf, vec3 w_light, float cos_in, uint i);

// One segment of a light subpath: the hit y_i, stored, connected to the camera, then
// Russian roulette and the adjoint BSDF sample for the next segment; the connection's
// shadow ray is traced last.
void trace_light_bounce(inout SubpathState s) {
    TriangleHit h = trace_closest(s.ray_origin, s.ray_direction, INFINITY);
    extension_rays += 1u;
    if (h.triangle == 0xffffffffu) {
        end_light_path(s);
        return;
    }
    s.throughput *= medium_transmittance(path_medium(s.flags), h.t);
    Surface surf = surface_at(h, s.ray_direction);
    if (surf.back_of_one_sided) {
        end_light_path(s);
        return;
    }
    s.depth += 1u;
    uint i = s.depth;
    vec3 w_light = -s.ray_direction;
    // Complete the MIS quantities with the area-measure factor at y_i.
    float cos_in = abs(dot(surf.geometric_normal, w_light));
    s.d_vcm *= mis(h.t * h.t);
    s.d_vcm /= mis(cos_in);
    s.d_vc /= mis(cos_in);
    LightVertex v;
    v.position = surf.position;
    v.triangle = h.triangle;
    v.arrival = s.ray_direction;
    v.b1 = h.b1;
    v.b2 = h.b2;
    v.throughput = s.throughput;
    v.d_vcm = s.d_vcm;
    v.d_vc = s.d_vc;
    v.path_vertices = 0u;
    v._pad = 0u;
    // path_vertices of y_1's slot is written when the subpath ends.
    light_vertices[light_vertex_index(s.job, i)] = v;
    CameraConnection cc = connect_to_camera(s, surf, w_light, i);
    scatter_light(s, surf, w_light, cos_in, i);
    resolve_camera_connection(s, cc);
}

// Russian roulette and the adjoint BSDF sample of the segment after y_i, or the end of
// the light subpath.
void scatter_light(inout SubpathState s, Surface surf, vec3 w_light, float cos_in, uint i) {
    if (i >= max_light_segments()) {
        end_light_path(s);
        return;
    }
    float q = continuation_probability(surf);
    if (!(random_float(s.rng) < q)) {
        end_light_path(s);
        return;
    }
    vec3 u = vec3(random_float(s.rng), random_float(s.rng), random_float(s.rng));
    vec3 w_out;
    float pdf;
    bool delta;
    vec3 weight = bsdf_sample(surf, w_light, u, w_out, pdf, delta);
    vec3 f = delta ? adjoint_delta_weight(surf, w_light, w_out, weight) * pdf : adjoint_bsdf_cos(surf, w_light, w_out);
    if (!(pdf > 0.0) || all(equal(f, vec3(0.0)))) {
        end_light_path(s);
        return;
    }
    float pdf_rev = delta ? bsdf_delta_lobe_probability(surf, w_out, w_light) : bsdf_pdf(surf, w_out, w_light);
    mis_scatter(s.d_vcm, s.d_vc, delta, pdf * q, pdf_rev * q, cos_in, abs(dot(surf.geometric_normal, w_out)),
                delta ? delta_measure_ratio(surf, w_light, w_out) : 1.0);
    s.throughput *= f / (pdf * q);
    s.flags = with_medium(s.flags, medium_entered(surf, w_out));
    s.ray_origin = offset_toward(surf, w_out);
    s.ray_direction = w_out;
}

void main() {
    uint lane = gl_GlobalInvocationID.x;
    bool in_range = lane < dispatch.lane_count;
    SubpathState s;
    if (in_range) {
        if ((dispatch.flags & DISPATCH_START_PATHS) != 0u) {
            path_states[lane].radiance = vec3(0.0);
            path_states[lane].paths_completed = 0u;
            path_states[lane].segments_completed = 0u;
            path_states[lane].restarts = 0u;
            s.flags = 0u;
            if (lane < job_count()) {
                start_light_path(s, lane);
            }
        } else {
            s = load_subpath_state(lane);
        }
    } else {
        s.flags = 0u;
    }
    for (uint b = 0u; b < dispatch.bounce_count; b++) {
        bool lane_active = in_range && (s.flags & PATH_ALIVE) != 0u;
        if (subgroupAll(!lane_active)) {
            break;
        }
        if (lane_active) {
            trace_light_bounce(s);
        }
        // §3.1: a lane whose light subpath ended starts the pool's next one.
        bool ended = ALLOW_REGENERATION && lane_active && (s.flags & PATH_ALIVE) == 0u;
        if (ALLOW_REGENERATION) {
            uint job = take_jobs(ended);
            if (ended && job < job_count()) {
                start_light_path(s, job);
            }
        }
        fold_counts();
    }
    if (in_range) {
        if ((dispatch.flags & DISPATCH_FINISH_BATCH) != 0u && (s.flags & PATH_ALIVE) != 0u) {
            end_light_path(s);
        }
        store_subpath_state(lane, s);
    }
    fold_counts();
    uvec3 a = subgroup_counts;
    if (subgroupElect()) {
        atomicAdd(counters.extension_rays, a.x);
        atomicAdd(counters.shadow_rays, a.y);
        atomicAdd(counters.light_paths, a.z);
    }
}
