// Path tracing with path regeneration (Novák, Havran, Dachsbacher 2010).
//
// Work comes from a pool of jobs, one job per pixel sample (see DispatchParams). Each
// bounce a live lane traces one extension ray (the camera ray on its first), adds
// emission found by it, or the environment's if it escapes (MIS with next-event
// estimation), samples one emitter (triangle, punctual light or environment), samples
// the BSDF (one lobe, one-sample MIS) and plays Russian roulette. The emitter's shadow
// ray is traced where the vertex is shaded; in the experiment PAIRED_SHADOW_RAYS
// (build.rs PATHREGEN_GLSL_DEFINES), with the next bounce's extension ray in one loop
// instead (bvh.glsl trace_pair), not yet measured on a GPU. A finished path writes its
// radiance to its job's slot of SAMPLE_RESULTS; accumulate_film sums the slots in
// sample order.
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
// The experiment MEGAKERNEL_REFILL (run_bounces_refilling) defers shadow rays too. It
// has no bounce shared by a subgroup for PROFILE to count: profiling keeps the paper's
// schedule.
#if defined(MEGAKERNEL_REFILL) && defined(PROFILE)
#undef MEGAKERNEL_REFILL
#endif
#if defined(MEGAKERNEL_REFILL) && !defined(PAIRED_SHADOW_RAYS)
#define PAIRED_SHADOW_RAYS
#endif
#include "path_tracing.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ALLOW_REGENERATION = false;
layout(scalar, set = 0, binding = BINDING_PATH_STATES) buffer PathStates { PathState path_states[]; };

#ifdef PROFILE
layout(scalar, set = 0, binding = BINDING_PROFILE_COUNTERS) buffer ProfileCounters {
    BounceCounters bounce_counters[PROFILE_MAX_BOUNCES];
    uint restart_histogram[PROFILE_RESTART_BINS];
    // (active, total) lanes of the regeneration [0] and closing [1] dispatches.
    uvec2 phase_lanes[2];
};
#endif

// Whether restarts reuse the lane's primary hit (§3.2); the host sets
// FRAME_REUSE_PRIMARY_HIT for that variant only (never with a thin lens).
bool reuses_primary_hit() {
    return (frame.flags & FRAME_REUSE_PRIMARY_HIT) != 0u;
}

// PAIRED_SHADOW_RAYS: the lane's shadow ray, traced with the next extension ray in one
// loop (trace_pair): what it adds if unoccluded (throughput times the emitter's
// contribution), and, if its path ended meanwhile, that path's radiance and job,
// written once it is resolved. Without the experiment no shadow ray is ever pending.
bool shadow_pending = false;
NextEvent pending_shadow;
vec3 pending_shadow_radiance;
bool pending_ends_path = false;
vec3 ended_path_radiance;
uint ended_path_job;

// Writes a finished path's radiance to its job's slot.
void write_path(inout PathState s, uint job, vec3 path_radiance) {
    vec3 radiance = finite_radiance(path_radiance);
    if (reuses_primary_hit()) {
        s.lane_radiance += radiance;  // written once per lane at the batch's end
    } else {
        sample_results[job] = SampleResult(radiance, 1u);
    }
}

void end_path(inout PathState s) {
    s.paths_completed += 1u;
    s.segments_completed += s.depth;
    s.flags &= ~PATH_ALIVE;
    if (shadow_pending) {
        pending_ends_path = true;  // written with its last shadow ray's contribution
        ended_path_radiance = s.path_radiance;
        ended_path_job = s.job;
    } else {
        write_path(s, s.job, s.path_radiance);
    }
}

// The megakernel traces the shadow ray where the vertex is shaded, or, in the
// experiment PAIRED_SHADOW_RAYS, defers it to the next bounce's trace_pair.
void resolve_next_event(inout PathState s, NextEvent e) {
#ifdef PAIRED_SHADOW_RAYS
    shadow_pending = true;
    pending_shadow = e;
    pending_shadow_radiance = s.throughput * e.contribution;
#else
    if (!trace_any(e.origin, e.direction, e.tmax)) {
        s.path_radiance += s.throughput * e.contribution;
    }
#endif
}

// Adds the resolved shadow ray's contribution, to its path or to the path it ended.
void finish_shadow(inout PathState s, bool occluded) {
    if (!shadow_pending) {
        return;
    }
    shadow_pending = false;
    vec3 radiance = occluded ? vec3(0.0) : pending_shadow_radiance;
    if (pending_ends_path) {
        pending_ends_path = false;
        write_path(s, ended_path_job, ended_path_radiance + radiance);
    } else {
        s.path_radiance += radiance;
    }
}

BvhRay pending_shadow_ray() {
    return BvhRay(pending_shadow.origin, 0.0, pending_shadow.direction, pending_shadow.tmax);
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

// Called in uniform control flow; `ended` marks the lanes whose path just ended.
void regenerate_path(inout PathState s, bool ended) {
    if (!reuses_primary_hit()) {
        uint job = take_jobs(ended);
        if (ended) {
            if (job < job_count()) {
                s.restarts += 1u;
                start_job(s, job);
            } else {
                pool_drained = true;
            }
        }
        return;
    }
    if (!ended) {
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

// Shades the vertex at the end of the current segment: the cached primary hit of a
// reused path (§3.2), or `h`, the segment just traced.
void shade_vertex(inout PathState s, TriangleHit h) {
    if ((s.flags & PATH_PRIMARY_PENDING) != 0u) {
        s.flags &= ~PATH_PRIMARY_PENDING;
        h.t = s.primary_t;
        h.triangle = s.primary_triangle;
        h.b1 = s.primary_u;
        h.b2 = s.primary_v;
        s.depth = 1u;
        shade_hit(s, s.primary_direction, h);
        return;
    }
    if (reuses_primary_hit() && s.depth == 0u && (s.flags & PATH_HAS_PRIMARY) == 0u) {
        if (h.triangle == 0xffffffffu) {
            s.flags |= PATH_LANE_DONE;  // the pixel sample sees nothing: nothing to reuse
        } else {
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
    shade_traced(s, h);
}

// Whether the lane's live path has a segment to trace before its next vertex (not the
// cached primary hit of a reused path).
bool traces_segment(PathState s) {
    return (s.flags & (PATH_ALIVE | PATH_PRIMARY_PENDING)) == PATH_ALIVE;
}

BvhRay segment_ray(PathState s) {
    return BvhRay(s.ray_origin, 0.0, s.ray_direction, INFINITY);
}

// One bounce: trace the current segment (with PAIRED_SHADOW_RAYS, the last vertex's
// shadow ray first, in the same loop: trace_pair), then shade the vertex at its end at
// one place for every lane, so a subgroup runs one traversal loop and one shading step
// per bounce.
void trace_bounce(inout PathState s, bool lane_active) {
    TriangleHit shadow_hit, h;
    trace_pair(shadow_pending, pending_shadow_ray(), lane_active && traces_segment(s), segment_ray(s), shadow_hit, h);
    finish_shadow(s, shadow_hit.triangle != 0xffffffffu);
    if (lane_active) {
        shade_vertex(s, h);
    }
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

#ifdef MEGAKERNEL_REFILL
// Experiment (build.rs PATHREGEN_GLSL_DEFINES=MEGAKERNEL_REFILL=K, not yet measured on
// a GPU): a dispatch's bounces as persistent lanes that refill (Aila and Laine 2009, §4,
// as trace_rays.comp does for rays), in place of one bounce a subgroup at a time. Each
// lane steps its own ray, its vertex's shadow ray and then its next segment; once K
// eighths of the subgroup wait with a traced segment (or a cached primary hit), those
// lanes shade their vertices together and start their next rays while the others go
// on: fewer idle lanes in traversal, more in shading (K = 8: only once all wait). Each
// lane counts its own bounces, at most bounce_count. Once the pool is empty (§3.3) lanes
// only finish their shadow rays: a segment not yet shaded is traced again by the
// closing dispatch from the stored state.
void run_bounces_refilling(inout PathState s, bool in_range) {
    uint refill_at = clamp(gl_SubgroupSize * uint(MEGAKERNEL_REFILL) / 8u, 1u, gl_SubgroupSize);
    uint bounces = 0u;
    bool tracing = false;
    bool on_shadow = false;
    bool segment_traced = false;
    bool draining = false;
    TriangleHit h = bvh_miss(INFINITY);
    while (true) {
        bool live = in_range && (s.flags & PATH_ALIVE) != 0u && bounces < dispatch.bounce_count && !draining;
        bool waiting = live && !tracing && (segment_traced || !traces_segment(s));
        uint waiting_lanes = subgroupBallotBitCount(subgroupBallot(waiting));
        if (waiting_lanes > 0u && (waiting_lanes >= refill_at || subgroupAll(!tracing))) {
            bool ended = false;
            if (waiting) {
                shade_vertex(s, h);
                segment_traced = false;
                bounces += 1u;
                ended = (s.flags & PATH_ALIVE) == 0u;
            }
            if (ALLOW_REGENERATION) {
                regenerate_path(s, ended);
                draining = subgroupAny(pool_drained);
            }
            live = in_range && (s.flags & PATH_ALIVE) != 0u && bounces < dispatch.bounce_count && !draining;
        }
        if (draining && tracing && !on_shadow) {
            tracing = false;  // traced again by the closing dispatch
        }
        if (!tracing) {
            if (shadow_pending) {
                bvh_start(pending_shadow.origin, pending_shadow.direction, 0.0, pending_shadow.tmax);
                on_shadow = true;
                tracing = true;
            } else if (live && traces_segment(s) && !segment_traced) {
                bvh_start(s.ray_origin, s.ray_direction, 0.0, INFINITY);
                on_shadow = false;
                tracing = true;
            }
        }
        if (subgroupAll(!tracing)) {
            bool more = live && (segment_traced || !traces_segment(s));
            if (subgroupAll(!more)) {
                break;
            }
            continue;
        }
        if (tracing && !bvh_step(on_shadow)) {
            tracing = false;
            if (on_shadow) {
                finish_shadow(s, bvh_hit.triangle != 0xffffffffu);
            } else {
                h = bvh_hit;
                segment_traced = true;
            }
        }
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

#ifdef MEGAKERNEL_REFILL
    run_bounces_refilling(s, in_range);
#else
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
        trace_bounce(s, lane_active);
        if (ALLOW_REGENERATION) {
            regenerate_path(s, lane_active && (s.flags & PATH_ALIVE) == 0u);
        }
        // Once the pool is empty, lanes would only idle as their paths end: the
        // subgroup leaves the regeneration phase and the closing phase (§3.3) finishes
        // its paths, so the regeneration dispatch keeps its lanes busy.
        if (ALLOW_REGENERATION && subgroupAny(pool_drained)) {
            break;
        }
    }
#endif

    // The shadow rays of the last bounce, before the states are stored.
    if (subgroupAny(shadow_pending)) {
        trace_bounce(s, false);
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
