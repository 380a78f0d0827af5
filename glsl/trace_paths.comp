// Path tracing with path regeneration (Novák, Havran, Dachsbacher 2010).
//
// Work comes from a pool of jobs, one job per pixel sample (see DispatchParams). Each
// bounce a live lane traces one extension ray (the camera ray on its first), adds
// emission found by it, or the environment's if it escapes (MIS with next-event
// estimation), samples one emitter (triangle, punctual light or environment), samples
// the BSDF (one lobe, one-sample MIS) and plays Russian roulette; the emitter's shadow
// ray is traced where the vertex is shaded. A finished path writes its radiance to its
// job's slot of SAMPLE_RESULTS; accumulate_film sums the slots in sample order.
// Two other schedules were measured slower on an H100 and removed: the shadow ray traced
// with the next extension ray in one loop, and bounces as persistent lanes that refill
// (docs/results/gpu/h100-wave8).
// Each job's random stream is seeded by (pixel, sample index, seed) alone, so the image
// does not depend on which lane ran which job, and every pixel gets exactly the samples
// of its batch whatever the path lengths: the estimate is unbiased at any spp.
//
// Compiled as two pipelines by the specialization constant ALLOW_REGENERATION:
//   regenerate_paths (true):  the regeneration phase (§3.1): a lane whose path ended
//       (RR, escape, or the lm cut) starts the next job of the pool at once, or, with
//       FRAME_REUSE_PRIMARY_HIT, restarts from its cached primary hit (§3.2);
//   close_paths (false): the closing phase, Tc = lm bounces (§3.3) with no restarts,
//       and also the NO baseline (one job per lane). PR's may run compacted: a few
//       dispatches, each on the paths the one before left alive (queue_live_path).
// With PROFILE defined, per-bounce subgroup occupancy is counted (§5, Figures 1 and 2);
// with PROFILE_CYCLES too, the subgroup clock's cycles by section and/or the
// traversal's SIMD width (shared.rs profile_cycles; bvh.glsl CYCLE_PROFILE).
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
#ifdef PROFILE_CYCLES
#extension GL_ARB_shader_clock : require
#endif

// Solid dielectrics are refracting volumes here (surface.glsl).
#define TRACKS_MEDIA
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
    // Per phase, CYCLES_* counters as (lo, hi) words of 64-bit sums (PROFILE_CYCLES).
    uvec2 phase_cycles[2][CYCLES_COUNT];
};
#endif

#ifdef PROFILE_CYCLES
// The subgroup clock's low word: a difference of less than 2^32 cycles wraps right.
uint cycle_clock() {
    return clock2x32ARB().x;
}
// This bounce's cycles of this lane in its vertex and its traversals (the lanes that run
// a section together read alike), and the subgroup's sums since the dispatch began.
uint lane_vertex_cycles = 0u;
uint lane_extension_cycles = 0u;
uint lane_shadow_cycles = 0u;
uint subgroup_vertex_cycles = 0u;
uint subgroup_extension_cycles = 0u;
uint subgroup_shadow_cycles = 0u;
uint subgroup_restart_cycles = 0u;  // uniform where read: regenerate_path runs uniformly
uvec4 subgroup_steps = uvec4(0u);  // node steps and lanes, triangle steps and lanes
// This lane's sections whose clock went backwards or jumped 2^30 cycles or more (half a
// second: no section lasts that long), left out of their sums (shared.rs).
uint lane_dropped_readings = 0u;
#define CYCLES_BEGIN(t) uint t = TIMES_SECTIONS ? cycle_clock() : 0u
#define CYCLES_END(t, sum)                 \
    if (TIMES_SECTIONS) {                  \
        uint elapsed = cycle_clock() - t;  \
        if (elapsed < 0x40000000u) {       \
            sum += elapsed;                \
        } else {                           \
            lane_dropped_readings += 1u;   \
        }                                  \
    }

// Called in uniform control flow after each bounce, as fold_counts.
void fold_cycles() {
    subgroup_vertex_cycles += subgroupMax(lane_vertex_cycles);
    subgroup_extension_cycles += subgroupMax(lane_extension_cycles);
    subgroup_shadow_cycles += subgroupMax(lane_shadow_cycles);
    subgroup_steps += uvec4(subgroupAdd(bvh_node_steps), subgroupAdd(bvh_node_lanes),
                            subgroupAdd(bvh_triangle_steps), subgroupAdd(bvh_triangle_lanes));
    lane_vertex_cycles = 0u;
    lane_extension_cycles = 0u;
    lane_shadow_cycles = 0u;
    bvh_node_steps = 0u;
    bvh_node_lanes = 0u;
    bvh_triangle_steps = 0u;
    bvh_triangle_lanes = 0u;
}

// Adds `value` to the 64-bit counter k of this dispatch's phase: a carry out of the low
// word goes to the high one.
void add_cycles(uint k, uint value) {
    uint phase = ALLOW_REGENERATION ? 0u : 1u;
    uint before = atomicAdd(phase_cycles[phase][k].x, value);
    if (before + value < before) {
        atomicAdd(phase_cycles[phase][k].y, 1u);
    }
}
#else
#define CYCLES_BEGIN(t)
#define CYCLES_END(t, sum)
#endif

// Whether restarts reuse the lane's primary hit (§3.2); the host sets
// FRAME_REUSE_PRIMARY_HIT for that variant only (never with a thin lens).
bool reuses_primary_hit() {
    return (frame.flags & FRAME_REUSE_PRIMARY_HIT) != 0u;
}

// A lane keeps in registers only what every bounce reads (the ray, throughput, path
// radiance, bsdf pdf, random state, depth, flags and job): with fold_counts below,
// the megakernels take 80 registers, not 125-128 (docs/results/gpu/h200-wave9). What
// a bounce seldom touches stays in the lane's PATH_STATES slot and is read and written
// there: the primary-hit cache and, under primary-hit reuse, the lane's radiance sum
// and path count (its sample's weight); profiling, its restarts. The slot's segment
// count, and its path count without reuse, are not kept: the dispatch's counters hold
// the totals.
uint state_slot;
// This bounce's paths ended, their segments, and restarts (with camera_rays ...
// nonfinite_paths of path_tracing.glsl), until fold_counts sums them.
uint lane_paths = 0u;
uint lane_segments = 0u;
uint lane_restarts = 0u;

PathState load_path_state(uint slot) {
    PathState s;
    s.ray_origin = path_states[slot].ray_origin;
    s.ray_direction = path_states[slot].ray_direction;
    s.throughput = path_states[slot].throughput;
    s.path_radiance = path_states[slot].path_radiance;
    s.bsdf_pdf = path_states[slot].bsdf_pdf;
    s.rng = path_states[slot].rng;
    s.depth = path_states[slot].depth;
    s.flags = path_states[slot].flags;
    s.job = path_states[slot].job;
    return s;
}

void store_path_state(uint slot, PathState s) {
    path_states[slot].ray_origin = s.ray_origin;
    path_states[slot].ray_direction = s.ray_direction;
    path_states[slot].throughput = s.throughput;
    path_states[slot].path_radiance = s.path_radiance;
    path_states[slot].bsdf_pdf = s.bsdf_pdf;
    path_states[slot].rng = s.rng;
    path_states[slot].depth = s.depth;
    path_states[slot].flags = s.flags;
    path_states[slot].job = s.job;
}

// Each bounce's counts are summed over the subgroup at once, in uniform control flow,
// so that no lane carries counters through the next bounce's traversals: 2-3% more
// rays/s on Sibenik and Sponza, and 80 registers for Sibenik's regeneration pipeline
// (96 before; h200-wave9 run 4). A lane has at most one event of each kind a bounce (one
// segment, shadow ray, path end, restart), so a ballot counts them.
uvec4 subgroup_counts = uvec4(0u);   // camera, extension and shadow rays, paths
uvec3 subgroup_counts2 = uvec3(0u);  // segments, restarts, non-finite paths
void fold_counts() {
    subgroup_counts += uvec4(subgroupBallotBitCount(subgroupBallot(camera_rays != 0u)),
                             subgroupBallotBitCount(subgroupBallot(extension_rays != 0u)),
                             subgroupBallotBitCount(subgroupBallot(shadow_rays != 0u)),
                             subgroupBallotBitCount(subgroupBallot(lane_paths != 0u)));
    subgroup_counts2 += uvec3(subgroupAdd(lane_segments), subgroupBallotBitCount(subgroupBallot(lane_restarts != 0u)),
                              subgroupBallotBitCount(subgroupBallot(nonfinite_paths != 0u)));
    camera_rays = 0u;
    extension_rays = 0u;
    shadow_rays = 0u;
    lane_paths = 0u;
    lane_segments = 0u;
    lane_restarts = 0u;
    nonfinite_paths = 0u;
}

void end_path(inout PathState s) {
    vec3 radiance = finite_radiance(s.path_radiance);
    lane_paths += 1u;
    lane_segments += s.depth;
    s.flags &= ~PATH_ALIVE;
    if (reuses_primary_hit()) {
        // Written once per lane at the batch's end.
        path_states[state_slot].lane_radiance += radiance;
        path_states[state_slot].paths_completed += 1u;
    } else {
        sample_results[s.job] = SampleResult(radiance, 1u);
    }
}

// The megakernel traces the shadow ray at its vertex, once the BSDF is sampled.
void resolve_next_event(inout PathState s, NextEvent e) {
    CYCLES_BEGIN(t);
    bool occluded = trace_any(e.origin, e.direction, e.tmax);
    CYCLES_END(t, lane_shadow_cycles);
    if (!occluded) {
        s.path_radiance += e.contribution;
    }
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
                lane_restarts += 1u;
#ifdef PROFILE
                path_states[state_slot].restarts += 1u;
#endif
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
    lane_restarts += 1u;
#ifdef PROFILE
    path_states[state_slot].restarts += 1u;
#endif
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

// §3.1 with as many lanes as the GPU runs at once. A regeneration dispatch of more
// lanes than that runs them in waves: each workgroup runs its bounces, and the next
// starts only where one has left. The last wave is partly empty (2^18 lanes are 2.59
// waves of an H200's 101 376 at 80 registers), and every dispatch of the batch pays that
// tail. Instead, a subgroup that begins after another has left the batch's first
// dispatch was not resident with it, and stays idle through the batch: the pool's jobs
// go to the resident lanes only, which the GPU then runs in one wave. The host sets
// DISPATCH_RESIDENT_LANES with START_PATHS where lanes draw from the pool: in the first
// batch, which measures the resident lanes for later batches to have as many
// (ResidentLanes::FirstBatch), or in every batch.
bool resident_lanes_only() {
    return ALLOW_REGENERATION && (dispatch.flags & (DISPATCH_START_PATHS | DISPATCH_RESIDENT_LANES))
        == (DISPATCH_START_PATHS | DISPATCH_RESIDENT_LANES);
}

// Called in uniform control flow at the first dispatch's start: each lane of a resident
// subgroup takes its first job from the pool.
void start_if_resident(inout PathState s, bool in_range) {
    uint exits = 0u;
    if (subgroupElect()) {
        exits = atomicOr(first_dispatch_exits, 0u);  // a coherent read
    }
    bool resident = subgroupBroadcastFirst(exits) == 0u;
    uint job = take_jobs(resident && in_range);
    bool starts = resident && in_range && job < job_count();
    if (starts) {
        start_job(s, job);
    }
    uint started = subgroupBallotBitCount(subgroupBallot(starts));
    if (subgroupElect() && started > 0u) {
        atomicAdd(resident_lanes, started);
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
        h.t = path_states[state_slot].primary_t;
        h.triangle = path_states[state_slot].primary_triangle;
        h.b1 = path_states[state_slot].primary_u;
        h.b2 = path_states[state_slot].primary_v;
        s.depth = 1u;
        direction = path_states[state_slot].primary_direction;
        shade_hit(s, direction, h);
        return;
    }
    CYCLES_BEGIN(t);
    h = trace_closest(s.ray_origin, s.ray_direction, INFINITY);
    CYCLES_END(t, lane_extension_cycles);
    if (reuses_primary_hit() && s.depth == 0u && (s.flags & PATH_HAS_PRIMARY) == 0u) {
        if (h.triangle == 0xffffffffu) {
            s.flags |= PATH_LANE_DONE;  // the pixel sample sees nothing: nothing to reuse
        } else {
            path_states[state_slot].primary_origin = s.ray_origin;
            path_states[state_slot].primary_direction = s.ray_direction;
            path_states[state_slot].primary_t = h.t;
            path_states[state_slot].primary_u = h.b1;
            path_states[state_slot].primary_v = h.b2;
            path_states[state_slot].primary_triangle = h.triangle;
            s.flags |= PATH_HAS_PRIMARY;
            if (primary_is_dead_end(h.triangle, s.ray_direction)) {
                s.flags |= PATH_LANE_DONE;
            }
        }
    }
    shade_traced(s, h);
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

// §3.3 compacted (RenderSettings::compact_closing, off by default: PR 3-7% slower on
// an H200, docs/results/gpu/h200-wave15; path_tracer.rs schedules it): as paths end
// in the closing phase, their subgroups would trace on for the few lanes left. Instead a
// closing dispatch can queue its live paths, densely, for the next, whose lanes are
// those paths alone (indirect, by their count). Only the pool's own paths (no primary-hit
// reuse) move between lanes: a path's job holds everything it writes.
bool compacts_in() {
    return !ALLOW_REGENERATION && (dispatch.flags & DISPATCH_COMPACT_IN) != 0u;
}
bool compacts_out() {
    return !ALLOW_REGENERATION && (dispatch.flags & DISPATCH_COMPACT_OUT) != 0u;
}
// The queue a compacting dispatch reads; it writes the other.
uint compact_queue_in() {
    return (dispatch.flags & DISPATCH_COMPACT_ODD) != 0u ? 1u : 0u;
}

// Called in uniform control flow at the dispatch's end: this lane's path, if alive,
// joins the queue the next closing dispatch reads, by one atomic per subgroup.
void queue_live_path(PathState s, bool in_range) {
    bool keeps = in_range && (s.flags & PATH_ALIVE) != 0u;
    uvec4 ballot = subgroupBallot(keeps);
    uint n = subgroupBallotBitCount(ballot);
    uint q = 1u - compact_queue_in();
    uint base = 0u;
    if (subgroupElect() && n > 0u) {
        base = atomicAdd(closing_queues[q].x, n);
        atomicMax(closing_queues[q].y, (base + n + uint(WORKGROUP_SIZE) - 1u) / uint(WORKGROUP_SIZE));
    }
    base = subgroupBroadcastFirst(base);
    if (keeps) {
        store_path_state(q * closing_slots + base + subgroupBallotExclusiveBitCount(ballot), s);
    }
}

void main() {
    CYCLES_BEGIN(dispatch_start);
    uint lane = gl_GlobalInvocationID.x;
    uint lane_count = dispatch.lane_count;
    state_slot = lane;
    if (compacts_in()) {
        lane_count = closing_queues[compact_queue_in()].x;
        state_slot = compact_queue_in() * closing_slots + lane;
    }
    bool in_range = lane < lane_count;

    PathState s;
    if (in_range) {
        if ((dispatch.flags & DISPATCH_START_PATHS) != 0u) {
            path_states[lane].lane_radiance = vec3(0.0);
            path_states[lane].primary_origin = vec3(0.0);
            path_states[lane].primary_direction = vec3(0.0);
            path_states[lane].primary_t = 0.0;
            path_states[lane].primary_u = 0.0;
            path_states[lane].primary_v = 0.0;
            path_states[lane].primary_triangle = 0u;
            path_states[lane].paths_completed = 0u;
            path_states[lane].segments_completed = 0u;
            path_states[lane].restarts = 0u;
            s.flags = 0u;
            if (!resident_lanes_only() && lane < job_count()) {
                start_job(s, lane);  // the host starts the pool's counter past the lanes
            }
        } else {
            s = load_path_state(state_slot);
        }
    } else {
        s.flags = 0u;
    }
    if (resident_lanes_only()) {
        start_if_resident(s, in_range);
    }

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
        CYCLES_BEGIN(vertex_start);
        if (lane_active) {
            trace_bounce(s);
        }
        CYCLES_END(vertex_start, lane_vertex_cycles);
        if (ALLOW_REGENERATION) {
            CYCLES_BEGIN(restart_start);
            regenerate_path(s, lane_active && (s.flags & PATH_ALIVE) == 0u);
            CYCLES_END(restart_start, subgroup_restart_cycles);
        }
        fold_counts();
#ifdef PROFILE_CYCLES
        fold_cycles();
#endif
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
                uint paths = path_states[lane].paths_completed;
                vec3 lane_radiance = path_states[lane].lane_radiance;
                SampleResult r;
                if ((dispatch.flags & DISPATCH_LANE_MEAN) != 0u && paths > 0u) {
                    r.radiance_sum = lane_radiance / float(paths);
                    r.paths = 1u;
                } else {
                    r.radiance_sum = lane_radiance;
                    r.paths = paths;
                }
                sample_results[s.job] = r;
            }
        }
#ifdef PROFILE
        // Each of the batch's lanes once, in its last dispatch on the batch's lanes.
        if (!compacts_in() && (compacts_out() || (dispatch.flags & DISPATCH_FINISH_BATCH) != 0u)) {
            uint restarts = path_states[lane].restarts;
            atomicAdd(restart_histogram[min(restarts, uint(PROFILE_RESTART_BINS) - 1u)], 1u);
        }
#endif
        if (!compacts_out()) {
            store_path_state(state_slot, s);
        }
    }
    if (compacts_out()) {
        queue_live_path(s, in_range);
    }

    if (resident_lanes_only() && subgroupElect()) {
        atomicAdd(first_dispatch_exits, 1u);
    }
    fold_counts();
    uvec4 a = subgroup_counts;
    uvec4 b = uvec4(subgroup_counts2, 0u);
    if (subgroupElect()) {
        atomicAdd(counters.camera_rays, a.x);
        atomicAdd(counters.extension_rays, a.y);
        atomicAdd(counters.shadow_rays, a.z);
        atomicAdd(counters.paths_completed, a.w);
        atomicAdd(counters.path_segments, b.x);
        atomicAdd(counters.restarts, b.y);
        atomicAdd(counters.nonfinite_paths, b.z);
    }
#ifdef PROFILE_CYCLES
    uint dispatch_cycles = 0u;
    CYCLES_END(dispatch_start, dispatch_cycles);
    dispatch_cycles = subgroupMax(dispatch_cycles);
    uint restart_cycles = subgroupMax(subgroup_restart_cycles);
    uint dropped_readings = subgroupAdd(lane_dropped_readings);
    if (subgroupElect()) {
        add_cycles(CYCLES_DISPATCH, dispatch_cycles);
        add_cycles(CYCLES_VERTEX, subgroup_vertex_cycles);
        add_cycles(CYCLES_EXTENSION, subgroup_extension_cycles);
        add_cycles(CYCLES_SHADOW, subgroup_shadow_cycles);
        add_cycles(CYCLES_RESTART, restart_cycles);
        add_cycles(CYCLES_NODE_STEPS, subgroup_steps.x);
        add_cycles(CYCLES_NODE_LANES, subgroup_steps.y);
        add_cycles(CYCLES_TRIANGLE_STEPS, subgroup_steps.z);
        add_cycles(CYCLES_TRIANGLE_LANES, subgroup_steps.w);
        add_cycles(CYCLES_DROPPED_READINGS, dropped_readings);
    }
#endif
}
