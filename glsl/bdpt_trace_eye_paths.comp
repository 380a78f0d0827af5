// BDPT eye subpaths with path regeneration (Novák et al. 2010 §3.4; docs/bdpt.md).
//
// The jobs are pixel samples, taken from the pool as trace_paths takes them, each with
// the random stream of its (pixel, sample index, seed). At every eye vertex z_{t-1}
// (t - 1 = its depth) the path gathers, each weighted by MIS:
//   s = 0: emission at z_{t-1} (the eye subpath found an emitter);
//   s = 1: a point sampled on a light (next-event estimation);
//   s >= 2: connections to the vertices y_1 .. of ONE light subpath of the batch's pool,
//       picked uniformly at random from the eye path's own stream, anew at each vertex
//       (the paper's permutation, Fig. 3: one bright light subpath does not brighten a
//       whole eye path). Unbiased: docs/bdpt.md.
// Then Russian roulette and a BSDF sample, as in trace_paths. A finished path writes
// its radiance to its job's slot of SAMPLE_RESULTS (accumulate_film sums them).
//
// Compiled as regenerate (ALLOW_REGENERATION) and close pipelines, as trace_paths is;
// with PROFILE defined, per-bounce subgroup occupancy is counted.
#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_vote : require

#include "bdpt.glsl"
#include "camera.glsl"
#include "lights.glsl"
#include "sampling.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ALLOW_REGENERATION = false;

layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_PATH_STATES) buffer EyePathStates { SubpathState path_states[]; };
layout(scalar, set = 0, binding = BINDING_SAMPLE_RESULTS) writeonly buffer SampleResults { SampleResult sample_results[]; };
#include "job_pool.glsl"
layout(scalar, set = 0, binding = BINDING_COUNTERS) buffer CounterBuffer { Counters counters; };
#ifdef PROFILE
layout(scalar, set = 0, binding = BINDING_PROFILE_COUNTERS) buffer ProfileCounters {
    BounceCounters bounce_counters[PROFILE_MAX_BOUNCES];
    uint restart_histogram[PROFILE_RESTART_BINS];
    // (active, total) lanes of the regeneration [0] and closing [1] dispatches.
    uvec2 phase_lanes[2];
};
#endif

#define INFINITY uintBitsToFloat(0x7f800000u)

// The lane's counts over the dispatch. Folding them per bounce, as trace_paths.comp and
// the light kernel do, measured -2.2% to -2.3% on the Cornell box and +0.3% to +1.3% on
// Sibenik and Sponza on an H100, with the kernel at 127-128 registers either way: its
// connections trace while the surface record is live (docs/results/gpu/h100-wave12).
uint camera_rays = 0u;
uint extension_rays = 0u;
uint shadow_rays = 0u;
uint nonfinite_paths = 0u;

uint job_count() {
    return dispatch.pixel_count * dispatch.sample_count;
}

uint job_pixel(uint job) {
    return dispatch.pixel_offset + job % dispatch.pixel_count;
}

bool is_double_sided(uint material) {
    return (load_material(material).flags & MATERIAL_DOUBLE_SIDED) != 0u;
}

// A new pixel sample: the camera ray takes the stream's first numbers as
// trace_paths' does, so both integrators see the same first hits.
void start_job(inout SubpathState s, uint job) {
    s.job = job;
    uint sample_index = dispatch.sample_base + job / dispatch.pixel_count;
    s.rng = seed_sample(job_pixel(job), sample_index, frame.seed);
    vec2 jitter = vec2(random_float(s.rng), random_float(s.rng));
    vec2 lens = vec2(random_float(s.rng), random_float(s.rng));
    generate_camera_ray(job_pixel(job), jitter, lens, s.ray_origin, s.ray_direction);
    s.throughput = vec3(1.0);
    s.radiance = vec3(0.0);
    s.depth = 0u;
    s.flags = PATH_ALIVE;
    // The camera's pdf over solid angle; the light-tracing strategy (t = 1) has one
    // light subpath per pixel sample (docs/bdpt.md).
    float cos_camera = dot(s.ray_direction, frame.camera_forward);
    s.d_vcm = mis(1.0 / camera_importance(cos_camera));
    s.d_vc = 0.0;
}

// Debug records: the eye subpath's z_d .. z_1 as the path's x_first .. x_{first+d-1}.
void record_eye_vertices(uint job, uint first, uint d) {
    for (uint m = 0u; m < d; m++) {
        light_vertices[record_path_slot(job, first + m)] = light_vertices[record_slot(job, 1u + d - m)];
    }
}

void end_path(inout SubpathState s) {
    vec3 radiance = s.radiance;
    if (any(isnan(radiance)) || any(isinf(radiance))) {
        nonfinite_paths += 1u;
        radiance = vec3(0.0);
    }
    s.paths_completed += 1u;
    s.segments_completed += s.depth;
    s.flags &= ~PATH_ALIVE;
    sample_results[s.job] = SampleResult(radiance, 1u);
}

// Strategy s = 1, t = depth + 1: a point on a light, weighted against every other
// strategy of the path (s = 0 by BSDF sampling, s >= 2 and t = 1 through d_vcm, d_vc).
vec3 next_event(inout SubpathState s, Surface surf, vec3 wo, float q, uint t) {
    float u_pick = random_float(s.rng);
    vec2 u;
    u.x = random_float(s.rng);
    u.y = random_float(s.rng);
    Light light = load_light(pick_light(u_pick));
    LightSample ls = sample_light_point(surf.position, light, u);
    vec3 origin = offset_toward(surf, ls.position - surf.position);
    vec3 d = ls.position - origin;
    float dist2 = dot(d, d);
    if (!(ls.pdf_area > 0.0) || !(dist2 > 0.0) || all(equal(ls.radiance, vec3(0.0)))) {
        return vec3(0.0);
    }
    float dist = sqrt(dist2);
    vec3 wi = d / dist;
    float cos_light = abs(dot(ls.normal, wi));
    vec3 f = bsdf_eval_cos(surf, wo, wi);
    float light_pdf = light_pdf_solid_angle(ls.pdf_area, dist2, cos_light);
    if (all(equal(f, vec3(0.0))) || !(light_pdf > 0.0)) {
        return vec3(0.0);
    }
    bool double_sided = is_double_sided(load_triangle_shading(light.index).material);
    float bsdf_dir = bsdf_pdf(surf, wo, wi) * q;
    float bsdf_rev = bsdf_pdf(surf, wi, wo) * q;
    // s = 0 over this one: BSDF sampling reaching the light point (solid angle at z).
    float w_light_side = mis(bsdf_dir / light_pdf);
    // s >= 2 and t = 1: the light's emission reaching z, in area measure at z.
    float emitted_pdf_area = light_emission_direction_pdf(cos_light, double_sided)
        * abs(dot(surf.geometric_normal, wi)) / dist2;
    float w_eye_side = mis(emitted_pdf_area) * (s.d_vcm + s.d_vc * mis(bsdf_rev));
    float w = strategy_weight(1u, t, 1.0 / (w_light_side + 1.0 + w_eye_side));
    // (A recorded path keeps its weight, whatever it is, for the test to check.)
    if (!(w > 0.0) && !wants_record(s.job, 1u, t)) {
        return vec3(0.0);
    }
    shadow_rays += 1u;
    if (trace_any(origin, wi, dist * (1.0 - 1e-4))) {
        return vec3(0.0);
    }
    if (wants_record(s.job, 1u, t)) {
        light_vertices[record_path_slot(s.job, 0u)] = record_point(ls.position, light.index, ls.b);
        record_eye_vertices(s.job, 1u, t - 1u);
        finish_record(s.job, 1u, t, t, w, s.throughput * ls.radiance * f * (w / light_pdf));
    }
    return w > 0.0 ? ls.radiance * f * (w / light_pdf) : vec3(0.0);
}

// Strategies s >= 2, t = depth + 1: the eye vertex z joined to y_1, y_2, ... of one
// light subpath drawn uniformly from the batch's pool with the eye path's own stream.
// Each connection is traced where it is made. Computing them all first, into a per-lane
// buffer, and tracing them after the BSDF sample (b99e46e) left the kernel at 128
// registers and measured +6% to +12% on Sibenik, +1% to +2% on Sponza and -14% to -19%
// on the Cornell box on an H100 (docs/results/gpu/h100-wave12 run 5): not kept.
vec3 connect_to_light_subpath(inout SubpathState s, Surface surf, vec3 wo, float q, uint depth) {
    // k = i + depth + 1 <= lm segments.
    if (frame.max_depth < depth + 2u) {
        return vec3(0.0);
    }
    uint last = frame.max_depth - depth - 1u;
    uint jobs = job_count();
    uint path = min(uint(random_float(s.rng) * float(jobs)), jobs - 1u);
    uint count = min(light_vertices[light_vertex_index(path, 1u)].path_vertices, last);
    vec3 sum = vec3(0.0);
    for (uint i = 1u; i <= count; i++) {
        LightVertex v = light_vertices[light_vertex_index(path, i)];
        vec3 d = v.position - surf.position;
        float dist2 = dot(d, d);
        if (!(dist2 > 0.0)) {
            continue;
        }
        float dist = sqrt(dist2);
        vec3 w_zy = d / dist;
        vec3 f_z = bsdf_eval_cos(surf, wo, w_zy);
        if (all(equal(f_z, vec3(0.0)))) {
            continue;
        }
        Surface ysurf = light_vertex_surface(v);
        vec3 w_light = -v.arrival;
        vec3 f_y = adjoint_bsdf_cos(ysurf, w_light, -w_zy);
        if (all(equal(f_y, vec3(0.0)))) {
            continue;
        }
        float q_y = continuation_probability(ysurf);
        float cos_z = abs(dot(surf.geometric_normal, w_zy));
        float cos_y = abs(dot(ysurf.geometric_normal, w_zy));
        // The eye side sampling y, and the light side sampling z, in area measure.
        float eye_pdf_area = bsdf_pdf(surf, wo, w_zy) * q * cos_y / dist2;
        float light_pdf_area = bsdf_pdf(ysurf, w_light, -w_zy) * q_y * cos_z / dist2;
        float eye_rev = bsdf_pdf(surf, w_zy, wo) * q;
        float light_rev = bsdf_pdf(ysurf, -w_zy, w_light) * q_y;
        float w_light_side = mis(eye_pdf_area) * (v.d_vcm + v.d_vc * mis(light_rev));
        float w_eye_side = mis(light_pdf_area) * (s.d_vcm + s.d_vc * mis(eye_rev));
        float w = strategy_weight(i + 1u, depth + 1u, 1.0 / (w_light_side + 1.0 + w_eye_side));
        // (Through a solid, the segment is attenuated.)
        vec3 c = f_z * f_y * v.throughput * medium_transmittance(medium_entered(surf, w_zy), dist)
            * (w / dist2);
        bool recorded = wants_record(s.job, i + 1u, depth + 1u);
        if (!recorded && (!(w > 0.0) || all(equal(c, vec3(0.0))))) {
            continue;
        }
        shadow_rays += 1u;
        if (!segment_unoccluded(offset_toward(surf, w_zy), v.position)) {
            continue;
        }
        if (recorded) {
            record_light_subpath(s.job, path, i);
            record_eye_vertices(s.job, i + 1u, depth);
            finish_record(s.job, i + 1u, depth + 1u, i + 1u + depth, w, s.throughput * c);
        }
        sum += w > 0.0 ? c : vec3(0.0);
    }
    return sum;
}

// One eye vertex: the MIS quantities completed, then every strategy that ends here,
// Russian roulette and the BSDF sample of the next segment.
void trace_bounce(inout SubpathState s) {
    TriangleHit h = trace_closest(s.ray_origin, s.ray_direction, INFINITY);
    if (s.depth == 0u) {
        camera_rays += 1u;
    } else {
        extension_rays += 1u;
    }
    s.depth += 1u;
    if (h.triangle == 0xffffffffu) {
        end_path(s);
        return;
    }
    s.throughput *= medium_transmittance(path_medium(s.flags), h.t);
    Surface surf = surface_at(h, s.ray_direction);
    if (surf.back_of_one_sided) {
        end_path(s);
        return;
    }
    if (recording_paths()) {
        light_vertices[record_slot(s.job, 1u + s.depth)] = record_point(surf.position, h.triangle, vec2(h.b1, h.b2));
    }
    vec3 wo = -s.ray_direction;
    float cos_in = abs(dot(surf.geometric_normal, wo));
    s.d_vcm *= mis(h.t * h.t);
    s.d_vcm /= mis(cos_in);
    s.d_vc /= mis(cos_in);
    uint t = s.depth + 1u;
    // s = 0. Seen straight from the camera, no other kept strategy makes the path
    // ((1, 1) is not used): weight 1.
    if (any(greaterThan(surf.emission, vec3(0.0)))) {
        float w = 1.0;
        if (s.depth > 1u) {
            float pdf_area = surf.light_pdf_area;
            float emitted_pdf = pdf_area
                * light_emission_direction_pdf(cos_in, is_double_sided(surf.material));
            w = 1.0 / (1.0 + mis(pdf_area) * s.d_vcm + mis(emitted_pdf) * s.d_vc);
        }
        s.radiance += s.throughput * surf.emission * strategy_weight(0u, t, w);
        if (wants_record(s.job, 0u, t)) {
            record_eye_vertices(s.job, 0u, s.depth);
            finish_record(s.job, 0u, t, s.depth, w, s.throughput * surf.emission * w);
        }
    }
    if (s.depth >= frame.max_depth) {
        end_path(s);  // the lm cut (§3.3)
        return;
    }
    float q = continuation_probability(surf);
    if (frame.light_count > 0u) {
        s.radiance += s.throughput * next_event(s, surf, wo, q, t);
        s.radiance += s.throughput * connect_to_light_subpath(s, surf, wo, q, s.depth);
    }
    if (!(random_float(s.rng) < q)) {
        end_path(s);
        return;
    }
    vec3 u;
    u.x = random_float(s.rng);
    u.y = random_float(s.rng);
    u.z = random_float(s.rng);
    vec3 wi;
    float pdf;
    bool delta;
    vec3 weight = bsdf_sample(surf, wo, u, wi, pdf, delta);
    if (!(pdf > 0.0)) {
        end_path(s);
        return;
    }
    float pdf_rev = delta ? bsdf_delta_lobe_probability(surf, wi, wo) : bsdf_pdf(surf, wi, wo);
    mis_scatter(s.d_vcm, s.d_vc, delta, pdf * q, pdf_rev * q, cos_in, abs(dot(surf.geometric_normal, wi)),
                delta ? delta_measure_ratio(surf, wo, wi) : 1.0);
    s.throughput *= weight / q;
    s.flags = with_medium(s.flags, medium_entered(surf, wi));
    s.ray_origin = offset_toward(surf, wi);
    s.ray_direction = wi;
}

#ifdef PROFILE
void count_bounce(uint bounce, bool lane_active) {
    uint active_lanes = subgroupBallotBitCount(subgroupBallot(lane_active));
    uint total_lanes = subgroupBallotBitCount(subgroupBallot(true));
    if (active_lanes > 0u && subgroupElect()) {
        uint slot = min(bounce, uint(PROFILE_MAX_BOUNCES) - 1u);
        atomicAdd(bounce_counters[slot].active_lanes, active_lanes);
        atomicAdd(bounce_counters[slot].total_lanes, total_lanes);
        atomicAdd(bounce_counters[slot].active_subgroups, 1u);
        uint phase = ALLOW_REGENERATION ? 0u : 1u;
        atomicAdd(phase_lanes[phase].x, active_lanes);
        atomicAdd(phase_lanes[phase].y, total_lanes);
    }
}
#endif

void main() {
    uint lane = gl_GlobalInvocationID.x;
    bool in_range = lane < dispatch.lane_count;
    SubpathState s;
    if (in_range) {
        if ((dispatch.flags & DISPATCH_START_PATHS) != 0u) {
            s.paths_completed = 0u;
            s.segments_completed = 0u;
            s.restarts = 0u;
            s.flags = 0u;
            if (lane < job_count()) {
                start_job(s, lane);
            }
        } else {
            s = path_states[lane];
        }
    } else {
        s.flags = 0u;
    }
    uint paths_before = s.paths_completed;
    uint segments_before = s.segments_completed;
    uint restarts_before = s.restarts;

    for (uint i = 0u; i < dispatch.bounce_count; i++) {
        bool lane_active = in_range && (s.flags & PATH_ALIVE) != 0u;
#ifdef PROFILE
        count_bounce(dispatch.bounce_base + i, lane_active);
#endif
        if (subgroupAll(!lane_active)) {
            break;
        }
        bool pool_drained = false;
        if (lane_active) {
            trace_bounce(s);
        }
        // §3.1: a lane whose eye subpath ended starts the pool's next job.
        bool ended = ALLOW_REGENERATION && lane_active && (s.flags & PATH_ALIVE) == 0u;
        if (ALLOW_REGENERATION) {
            uint job = take_jobs(ended);
            if (ended) {
                if (job < job_count()) {
                    s.restarts += 1u;
                    start_job(s, job);
                } else {
                    pool_drained = true;
                }
            }
        }
        // As in trace_paths.comp: once the pool is empty the subgroup leaves the
        // regeneration phase, and the closing phase (§3.3) ends its paths.
        if (ALLOW_REGENERATION && subgroupAny(pool_drained)) {
            break;
        }
    }

    if (in_range) {
        if ((dispatch.flags & DISPATCH_FINISH_BATCH) != 0u) {
            if ((s.flags & PATH_ALIVE) != 0u) {
                end_path(s);
            }
#ifdef PROFILE
            atomicAdd(restart_histogram[min(s.restarts, uint(PROFILE_RESTART_BINS) - 1u)], 1u);
#endif
        }
        path_states[lane] = s;
    }

    uint paths = in_range ? s.paths_completed - paths_before : 0u;
    uint segments = in_range ? s.segments_completed - segments_before : 0u;
    uint restarts = in_range ? s.restarts - restarts_before : 0u;
    uvec4 a = subgroupAdd(uvec4(camera_rays, extension_rays, shadow_rays, paths));
    uvec4 b = subgroupAdd(uvec4(segments, restarts, nonfinite_paths, 0u));
    if (subgroupElect()) {
        atomicAdd(counters.camera_rays, a.x);
        atomicAdd(counters.extension_rays, a.y);
        atomicAdd(counters.shadow_rays, a.z);
        atomicAdd(counters.paths_completed, a.w);
        atomicAdd(counters.path_segments, b.x);
        atomicAdd(counters.restarts, b.y);
        atomicAdd(counters.nonfinite_paths, b.z);
    }
}
