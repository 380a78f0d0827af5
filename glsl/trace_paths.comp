// Path tracing with path regeneration (Novák, Havran, Dachsbacher 2010).
//
// Work comes from a pool of jobs, one job per pixel sample (see DispatchParams). Each
// bounce a live lane traces one extension ray (the camera ray on its first), adds
// emission found by it, or the environment's if it escapes (MIS with next-event
// estimation), samples one emitter (triangle, punctual light or environment), samples
// the BSDF (one lobe, one-sample MIS) and plays Russian roulette. A finished path writes its radiance to its
// job's slot of SAMPLE_RESULTS; accumulate_film sums the slots in sample order.
// Each job's random stream is seeded by (pixel, sample index, seed) alone, so the image
// does not depend on which lane ran which job, and every pixel gets exactly the samples
// of its batch whatever the path lengths: the estimate is unbiased at any spp.
//
// Compiled as two pipelines by the specialization constant ALLOW_REGENERATION:
//   regenerate_paths (true):  the regeneration phase (§3.1): a lane whose path ended
//       (RR, escape, or the lm cut) starts the next job of the pool at once, or, with
//       FRAME_REUSE_PRIMARY_HIT, restarts from its cached primary hit (§3.2);
//   close_paths (false): the closing phase, Tc = lm bounces (§3.3) with no restarts,
//       and also the NO baseline (one job per lane).
// With PROFILE defined, per-bounce subgroup occupancy is counted (§5, Figures 1 and 2).
//
// Solid dielectrics (KHR_materials_volume): a path that refracts into one carries the
// medium in its flags (PATH_IN_MEDIUM, the material index above PATH_MEDIUM_SHIFT) and
// its throughput is attenuated by Beer-Lambert, exp(-sigma_a t), over every segment
// travelled inside. Conventions: closed meshes are wound outward (the side of a hit is
// the sign of the ray against the wound normal); one medium at a time (no nesting: a
// solid inside another, or touching it, is not modelled); cameras and emitters are
// outside every solid; a path that escapes from inside an open mesh is not attenuated.
#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_vote : require

// Solid dielectrics are refracting volumes here (surface.glsl).
#define TRACKS_MEDIA
#include "bsdf.glsl"
#include "camera.glsl"
#include "lights.glsl"
#include "sampling.glsl"
#include "surface.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ALLOW_REGENERATION = false;

layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_PATH_STATES) buffer PathStates { PathState path_states[]; };
layout(scalar, set = 0, binding = BINDING_SAMPLE_RESULTS) writeonly buffer SampleResults { SampleResult sample_results[]; };
// Next job to hand out; the host sets it to the lane count before a batch.
layout(scalar, set = 0, binding = BINDING_SAMPLE_POOL) buffer SamplePool { uint next_job; };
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

// Rays traced by this invocation in this dispatch.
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

const uint PATH_MEDIUM_BITS = PATH_IN_MEDIUM | (0xffffu << PATH_MEDIUM_SHIFT);

void start_camera_path(inout PathState s) {
    vec2 jitter = vec2(random_float(s.rng), random_float(s.rng));
    vec2 lens = vec2(random_float(s.rng), random_float(s.rng));
    generate_camera_ray(job_pixel(s.job), jitter, lens, s.ray_origin, s.ray_direction);
    s.throughput = vec3(1.0);
    s.path_radiance = vec3(0.0);
    s.bsdf_pdf = 0.0;
    s.depth = 0u;
    s.flags |= PATH_ALIVE;
    if (HAS_TRANSMISSION) {
        s.flags &= ~PATH_MEDIUM_BITS;  // cameras are outside every solid
    }
}

// Starts pool job `job`: a new pixel sample with its own random stream.
void start_job(inout PathState s, uint job) {
    s.job = job;
    uint sample_index = dispatch.sample_base + job / dispatch.pixel_count;
    s.rng = seed_sample(job_pixel(job), sample_index, frame.seed);
    s.lane_radiance = vec3(0.0);
    s.flags &= ~(PATH_HAS_PRIMARY | PATH_LANE_DONE | PATH_PRIMARY_PENDING);
    start_camera_path(s);
}

// Whether restarts reuse the lane's primary hit (§3.2); the host sets
// FRAME_REUSE_PRIMARY_HIT for that variant only (never with a thin lens).
bool reuses_primary_hit() {
    return (frame.flags & FRAME_REUSE_PRIMARY_HIT) != 0u;
}

void end_path(inout PathState s) {
    vec3 radiance = s.path_radiance;
    if (any(isnan(radiance)) || any(isinf(radiance))) {
        nonfinite_paths += 1u;
        radiance = vec3(0.0);
    }
    s.paths_completed += 1u;
    s.segments_completed += s.depth;
    s.flags &= ~PATH_ALIVE;
    if (reuses_primary_hit()) {
        s.lane_radiance += radiance;  // written once per lane at the batch's end
    } else {
        sample_results[s.job] = SampleResult(radiance, 1u);
    }
}

// Next-event estimation from a KHR_lights_punctual light: a delta light, so no MIS
// (weight 1) and no pdf but the pick probability.
// The origin of a shadow ray toward wi: off the side of the surface wi leaves from (the
// back, for light behind a transmissive surface).
vec3 shadow_ray_origin(Surface surf, vec3 origin, vec3 wi) {
    if (HAS_TRANSMISSION && dot(wi, surf.geometric_normal) < 0.0) {
        return offset_ray_origin(surf.position, -surf.geometric_normal);
    }
    return origin;
}

vec3 next_event_punctual(Surface surf, vec3 wo, vec3 origin, Light light) {
    vec3 wi;
    float dist;
    vec3 irradiance = punctual_irradiance(punctual_lights[light.index], origin, wi, dist);
    if (all(equal(irradiance, vec3(0.0)))) {
        return vec3(0.0);
    }
    vec3 f_cos = bsdf_eval_cos(surf, wo, wi);
    if (all(equal(f_cos, vec3(0.0)))) {
        return vec3(0.0);
    }
    shadow_rays += 1u;
    origin = shadow_ray_origin(surf, origin, wi);
    if (trace_any(origin, wi, isinf(dist) ? INFINITY : dist * (1.0 - 1e-4))) {
        return vec3(0.0);
    }
    return irradiance * f_cos / light.pick_probability;
}

// Next-event estimation from the environment: a direction by its sampling tables (or
// uniform for a constant one), MIS-weighted against BSDF sampling (power heuristic).
vec3 next_event_environment(inout PathState s, Surface surf, vec3 wo, vec3 origin, Light light, vec2 u) {
    vec4 u4 = vec4(u, random_float(s.rng), random_float(s.rng));
    float pdf;
    vec3 wi = sample_environment(u4, pdf);
    float light_pdf = light.pick_probability * pdf;
    if (!(light_pdf > 0.0)) {
        return vec3(0.0);
    }
    vec3 f_cos = bsdf_eval_cos(surf, wo, wi);
    vec3 radiance = environment_radiance(wi);
    if (all(equal(f_cos, vec3(0.0))) || all(equal(radiance, vec3(0.0)))) {
        return vec3(0.0);
    }
    shadow_rays += 1u;
    if (trace_any(shadow_ray_origin(surf, origin, wi), wi, INFINITY)) {
        return vec3(0.0);
    }
    float w = power_heuristic(light_pdf, bsdf_pdf(surf, wo, wi));
    return radiance * f_cos * (w / light_pdf);
}

// Radiance of the environment seen by a ray that left the scene, MIS-weighted against
// next-event estimation when a BSDF sample (bsdf_pdf > 0) made it; camera rays see it
// in full.
vec3 escaped_radiance(vec3 direction, float bsdf_pdf) {
    vec3 radiance = environment_radiance(direction);
    float w = 1.0;
    if (bsdf_pdf > 0.0 && environment.pick_probability > 0.0) {
        w = power_heuristic(bsdf_pdf, environment.pick_probability * environment_pdf(direction));
    }
    return radiance * w;
}

// Next-event estimation (§3): one emitter chosen by power from the distribution over
// all of them; a point on an emissive triangle is MIS-weighted against BSDF sampling
// with the power heuristic.
vec3 next_event(inout PathState s, Surface surf, vec3 wo) {
    float u_pick = random_float(s.rng);
    vec2 u;
    u.x = random_float(s.rng);
    u.y = random_float(s.rng);
    vec3 origin = offset_ray_origin(surf.position, surf.geometric_normal);
    Light light = lights[pick_light(u_pick)];
    if (HAS_PUNCTUAL_LIGHTS && light.kind == LIGHT_KIND_PUNCTUAL) {
        return next_event_punctual(surf, wo, origin, light);
    }
    if (HAS_ENVIRONMENT && light.kind == LIGHT_KIND_ENVIRONMENT) {
        return next_event_environment(s, surf, wo, origin, light, u);
    }
    LightSample ls = sample_light_point(origin, light, u);
    vec3 d = ls.position - origin;
    float dist2 = dot(d, d);
    if (!(ls.pdf_area > 0.0) || !(dist2 > 0.0) || all(equal(ls.radiance, vec3(0.0)))) {
        return vec3(0.0);
    }
    float dist = sqrt(dist2);
    vec3 wi = d / dist;
    if (HAS_TRANSMISSION && dot(wi, surf.geometric_normal) < 0.0) {
        // A light behind a transmissive surface: the shadow ray leaves from its back.
        origin = shadow_ray_origin(surf, origin, wi);
        d = ls.position - origin;
        dist2 = dot(d, d);
        dist = sqrt(dist2);
        wi = d / dist;
    }
    vec3 f_cos = bsdf_eval_cos(surf, wo, wi);
    float light_pdf = light_pdf_solid_angle(ls.pdf_area, dist2, abs(dot(ls.normal, wi)));
    if (all(equal(f_cos, vec3(0.0))) || !(light_pdf > 0.0)) {
        return vec3(0.0);
    }
    shadow_rays += 1u;
    if (trace_any(origin, wi, dist * (1.0 - 1e-4))) {
        return vec3(0.0);
    }
    float w = power_heuristic(light_pdf, bsdf_pdf(surf, wo, wi));
    return ls.radiance * f_cos * (w / light_pdf);
}

// Shades the vertex at the end of the ray just traced (or the cached primary hit):
// emission, the lm cut, NEE, BSDF sampling, Russian roulette.
void shade_hit(inout PathState s, vec3 ray_dir, TriangleHit h) {
    if (HAS_TRANSMISSION && (s.flags & PATH_IN_MEDIUM) != 0u) {
        // Beer-Lambert over the segment travelled inside the solid (KHR_materials_volume:
        // attenuationColor^(t / attenuationDistance) = exp(-sigma_a t)).
        s.throughput *= exp(-materials[s.flags >> PATH_MEDIUM_SHIFT].absorption * h.t);
    }
    Surface surf = surface_at(h, ray_dir);
    if (surf.back_of_one_sided) {
        end_path(s);  // the back of a one-sided surface is black
        return;
    }
    vec3 wo = -ray_dir;
    vec3 emission = surf.emission;
    if (any(greaterThan(emission, vec3(0.0)))) {
        float w = 1.0;
        if (s.bsdf_pdf > 0.0 && surf.light_pdf_area > 0.0) {
            float cos_l = dot(surf.geometric_normal, wo);
            w = power_heuristic(s.bsdf_pdf, light_pdf_solid_angle(surf.light_pdf_area, h.t * h.t, cos_l));
        }
        s.path_radiance += s.throughput * emission * w;
    }
    if (s.depth >= frame.max_depth) {
        end_path(s);  // the lm cut (§3.3)
        return;
    }
    if (frame.light_count > 0u) {
        s.path_radiance += s.throughput * next_event(s, surf, wo);
    }
    // BSDF sampling, one lobe by one-sample MIS (bsdf.glsl), then Russian roulette
    // with the throughput's growth this bounce as continuation probability: the
    // largest channel of T'/T = f cos / pdf, at most 1 (for Lambert, the albedo).
    float u_rr = random_float(s.rng);
    if (!(HAS_SPECULAR || HAS_TRANSMISSION) && !(u_rr < bsdf_albedo_max(surf))) {
        end_path(s);  // Lambert-only kernel: the same test, before sampling
        return;
    }
    vec3 u;
    u.x = random_float(s.rng);
    u.y = random_float(s.rng);
    u.z = HAS_SPECULAR || HAS_TRANSMISSION ? random_float(s.rng) : 0.0;
    vec3 wi;
    float pdf;
    bool delta;
    vec3 weight = bsdf_sample(surf, wo, u, wi, pdf, delta);
    if (!(pdf > 0.0)) {
        end_path(s);
        return;
    }
    float q = clamp(max3(weight), 0.0, 1.0);
    if (!(u_rr < q)) {
        end_path(s);
        return;
    }
    s.throughput *= weight / q;
    bool behind = HAS_TRANSMISSION && dot(wi, surf.geometric_normal) < 0.0;
    if (behind && !surf.thin_walled) {
        // Through a solid's surface: into its medium, or out of it.
        s.flags &= ~PATH_MEDIUM_BITS;
        if (surf.entering && surf.material <= 0xffffu) {
            s.flags |= PATH_IN_MEDIUM | (surf.material << PATH_MEDIUM_SHIFT);
        }
    }
    s.ray_origin = offset_ray_origin(surf.position, behind ? -surf.geometric_normal : surf.geometric_normal);
    s.ray_direction = wi;
    // After a delta lobe the next emitter hit is not MIS-weighted (light sampling
    // cannot find that path): bsdf_pdf 0 marks it, as for the camera ray.
    s.bsdf_pdf = delta ? 0.0 : pdf;
}

// A lane whose every path would be the same (a black back face, or lm of one: nothing
// but the primary hit's emission) has no work left after its first path.
bool primary_is_dead_end(uint triangle_index, vec3 ray_dir) {
    return hits_back_of_one_sided(triangle_index, ray_dir) || frame.max_depth <= 1u;
}

// §3.1: give a lane whose path just ended new work at once: the next job of the pool,
// or, reusing the primary hit (§3.2), a new path from the cached first vertex, which is
// shaded in the next bounce instead of tracing a ray.
// Set when this lane found the pool empty: the regeneration phase is over.
bool pool_drained = false;

void regenerate_path(inout PathState s) {
    if (!reuses_primary_hit()) {
        uint job = atomicAdd(next_job, 1u);
        if (job < job_count()) {
            s.restarts += 1u;
            start_job(s, job);
        } else {
            pool_drained = true;
        }
        return;
    }
    if ((s.flags & PATH_LANE_DONE) != 0u) {
        return;
    }
    s.restarts += 1u;
    if ((s.flags & PATH_HAS_PRIMARY) == 0u) {
        start_camera_path(s);
        return;
    }
    s.throughput = vec3(1.0);
    s.path_radiance = vec3(0.0);
    s.bsdf_pdf = 0.0;
    s.depth = 0u;
    s.flags |= PATH_ALIVE | PATH_PRIMARY_PENDING;
    if (HAS_TRANSMISSION) {
        s.flags &= ~PATH_MEDIUM_BITS;
    }
}

// One bounce: find the vertex at the end of the current segment (traced, or the cached
// primary hit of a reused path), then shade it at one place for every lane, so a
// subgroup runs one shading step and one shadow-ray traversal per bounce.
void trace_bounce(inout PathState s) {
    TriangleHit h;
    vec3 direction;
    if ((s.flags & PATH_PRIMARY_PENDING) != 0u) {
        // The first segment of a regenerated path is the cached primary one (§3.2).
        s.flags &= ~PATH_PRIMARY_PENDING;
        h.t = s.primary_t;
        h.triangle = s.primary_triangle;
        h.b1 = s.primary_u;
        h.b2 = s.primary_v;
        s.depth = 1u;
        direction = s.primary_direction;
    } else {
        h = trace_closest(s.ray_origin, s.ray_direction, INFINITY);
        if (s.depth == 0u) {
            camera_rays += 1u;
        } else {
            extension_rays += 1u;
        }
        s.depth += 1u;
        direction = s.ray_direction;
        bool caches_primary = reuses_primary_hit() && s.depth == 1u && (s.flags & PATH_HAS_PRIMARY) == 0u;
        if (h.triangle == 0xffffffffu) {
            if (HAS_ENVIRONMENT) {
                s.path_radiance += s.throughput * escaped_radiance(s.ray_direction, s.bsdf_pdf);
            }
            if (caches_primary) {
                s.flags |= PATH_LANE_DONE;  // the pixel sample sees nothing: nothing to reuse
            }
            end_path(s);
            return;
        }
        if (caches_primary) {
            s.primary_origin = s.ray_origin;
            s.primary_direction = s.ray_direction;
            s.primary_t = h.t;
            s.primary_u = h.b1;
            s.primary_v = h.b2;
            s.primary_triangle = h.triangle;
            s.flags |= PATH_HAS_PRIMARY;
            if (primary_is_dead_end(h.triangle, s.ray_direction)) {
                s.flags |= PATH_LANE_DONE;
            }
        }
    }
    shade_hit(s, direction, h);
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

    PathState s;
    if (in_range) {
        if ((dispatch.flags & DISPATCH_START_PATHS) != 0u) {
            s.paths_completed = 0u;
            s.segments_completed = 0u;
            s.restarts = 0u;
            s.flags = 0u;
            s.primary_origin = vec3(0.0);
            s.primary_direction = vec3(0.0);
            s.primary_t = 0.0;
            s.primary_u = 0.0;
            s.primary_v = 0.0;
            s.primary_triangle = 0u;
            if (lane < job_count()) {
                start_job(s, lane);  // the host starts the pool's counter past the lanes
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

    // Lanes stay in the loop until their whole subgroup is idle, as SIMD hardware does;
    // that is what the profiling counters measure.
    for (uint i = 0u; i < dispatch.bounce_count; i++) {
        bool lane_active = in_range && (s.flags & PATH_ALIVE) != 0u;
#ifdef PROFILE
        count_bounce(dispatch.bounce_base + i, lane_active);
#endif
        if (subgroupAll(!lane_active)) {
            break;
        }
        if (lane_active) {
            trace_bounce(s);
            if (ALLOW_REGENERATION && (s.flags & PATH_ALIVE) == 0u) {
                regenerate_path(s);
            }
        }
        // Once the pool is empty, lanes would only idle as their paths end: the
        // subgroup leaves the regeneration phase and the closing phase (§3.3) finishes
        // its paths, so the regeneration dispatch keeps its lanes busy.
        if (ALLOW_REGENERATION && subgroupAny(pool_drained)) {
            break;
        }
    }

    if (in_range) {
        if ((dispatch.flags & DISPATCH_FINISH_BATCH) != 0u) {
            if ((s.flags & PATH_ALIVE) != 0u) {
                end_path(s);  // only if Tc was shorter than lm
            }
            // Primary-hit reuse (the paper's per-lane variant, docs/estimator.md): the
            // lane's paths share one pixel sample. Either each completed path counts as
            // a sample (ratio of sums, the paper's), or with DISPATCH_LANE_MEAN the lane
            // contributes the mean of its paths with weight one.
            if (reuses_primary_hit() && lane < job_count()) {
                SampleResult r;
                if ((dispatch.flags & DISPATCH_LANE_MEAN) != 0u && s.paths_completed > 0u) {
                    r.radiance_sum = s.lane_radiance / float(s.paths_completed);
                    r.paths = 1u;
                } else {
                    r.radiance_sum = s.lane_radiance;
                    r.paths = s.paths_completed;
                }
                sample_results[s.job] = r;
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
