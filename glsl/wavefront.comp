// Path tracing as a wavefront (Laine, Karras, Aila 2013, "Megakernels Considered
// Harmful"): the path tracer of path_tracing.glsl cut into one kernel per stage, the
// path state kept in memory between them, and queues of path slots compacted by
// subgroup ballots and prefix sums. Path regeneration (§3.1) is the queue refill: the
// slot of a path that ended takes the pool's next job, so the queues stay full until
// the pool is empty. The estimator is path tracing's: each job's random stream is
// seeded by its pixel and sample alone and consumed in the same order, so a job's
// radiance is the megakernel's (trace_paths.comp) whichever slot and wave ran it.
//
// One wave (src/render/wavefront.rs records it; `dispatch.bounce_base` is its index):
//   extend  trace each queued path's ray (closest hit) into WAVE_HITS, by refilling
//           lanes (persistent_lanes.glsl), as shadow does;
//   shade   shade the hit (emission, the lm cut, NEE, BSDF sampling, RR): a live path
//           joins the next wave's queue, an ended one the refill queue, and NEE's
//           shadow ray the shadow queue;
//   args    size the shadow and refill dispatches (indirect);
//   shadow  trace each shadow ray (any hit) and add its contribution if unoccluded;
//   refill  write each ended path's radiance to its job's slot, then start the pool's
//           next job in that path slot and queue it for the next wave;
//   rotate  the next wave's queue becomes the current one; size extend and shade.
// A batch begins with generate (as wave -1: lane i starts job i) and a rotate.
#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#define TRACKS_MEDIA
#include "path_tracing.glsl"
#include "persistent_lanes.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const uint STAGE = WAVE_EXTEND;
// The extend and shadow stages as refilling lanes (persistent_lanes.glsl): at most
// this many lanes a dispatch, each tracing queue entries until the queue is done, with
// `dispatch.rays_per_lane` entries at most a lane (llvmpipe; 0: no cap). The host sets it.
layout(constant_id = 2) const uint REFILL_LANES = 1u;

// The header (shared.rs `wave`), then two extend queues of lane_count path slots each
// (wave w reads queue w & 1 and fills the other) and the refill queue.
layout(scalar, set = 0, binding = BINDING_WAVE_QUEUES) buffer WaveQueues { uint queues[]; };
layout(scalar, set = 0, binding = BINDING_WAVE_HITS) buffer WaveHits { TriangleHit wave_hits[]; };
layout(scalar, set = 0, binding = BINDING_WAVE_SHADOW_RAYS) buffer WaveShadowRays { ShadowRay shadow_queue[]; };
// Path states as a structure of arrays: group g of slot i at [g * lane_count + i], so a
// subgroup's loads of one group are contiguous (shared.rs wave::STATE_GROUPS). The
// megakernel's AoS PathState would cost a 132-byte-strided access per word.
layout(scalar, set = 0, binding = BINDING_WAVE_STATES) buffer WaveStates { uvec4 wave_states[]; };

uint state_word(uint group, uint slot) {
    return group * dispatch.lane_count + slot;
}

PathState load_state(uint slot) {
    uvec4 g0 = wave_states[state_word(0u, slot)];
    uvec4 g1 = wave_states[state_word(1u, slot)];
    uvec4 g2 = wave_states[state_word(2u, slot)];
    uvec4 g3 = wave_states[state_word(3u, slot)];
    uvec4 g4 = wave_states[state_word(4u, slot)];
    PathState s;
    s.ray_origin = uintBitsToFloat(g0.xyz);
    s.bsdf_pdf = uintBitsToFloat(g0.w);
    s.ray_direction = uintBitsToFloat(g1.xyz);
    s.rng = g1.w;
    s.throughput = uintBitsToFloat(g2.xyz);
    s.depth = g2.w;
    s.path_radiance = uintBitsToFloat(g3.xyz);
    s.flags = g3.w;
    s.job = g4.x;
    s.paths_completed = g4.y;
    s.segments_completed = g4.z;
    s.restarts = g4.w;
    // Only the megakernel's primary-hit reuse (§3.2) needs these.
    s.lane_radiance = vec3(0.0);
    s.primary_origin = vec3(0.0);
    s.primary_direction = vec3(0.0);
    s.primary_t = 0.0;
    s.primary_u = 0.0;
    s.primary_v = 0.0;
    s.primary_triangle = 0u;
    return s;
}

void store_state(uint slot, PathState s) {
    wave_states[state_word(0u, slot)] = uvec4(floatBitsToUint(s.ray_origin), floatBitsToUint(s.bsdf_pdf));
    wave_states[state_word(1u, slot)] = uvec4(floatBitsToUint(s.ray_direction), s.rng);
    wave_states[state_word(2u, slot)] = uvec4(floatBitsToUint(s.throughput), s.depth);
    wave_states[state_word(3u, slot)] = uvec4(floatBitsToUint(s.path_radiance), s.flags);
    wave_states[state_word(4u, slot)] = uvec4(s.job, s.paths_completed, s.segments_completed, s.restarts);
}

uint wave_index() {
    return dispatch.bounce_base;
}

uint extend_queue(uint wave) {
    return WAVE_HEADER_WORDS + (wave & 1u) * dispatch.lane_count;
}

uint refill_queue() {
    return WAVE_HEADER_WORDS + 2u * dispatch.lane_count;
}

// Appends one entry per lane that `wants` to the queue whose length is header word
// `count_word`: one atomic per subgroup, each lane's place by the ballot's prefix count.
// Called in uniform control flow by the whole subgroup.
uint append(uint count_word, bool wants) {
    uvec4 ballot = subgroupBallot(wants);
    uint n = subgroupBallotBitCount(ballot);
    uint base = 0u;
    if (subgroupElect() && n > 0u) {
        base = atomicAdd(queues[count_word], n);
    }
    return subgroupBroadcastFirst(base) + subgroupBallotExclusiveBitCount(ballot);
}

// Lane utilization of this stage: active and launched lanes, per subgroup.
void count_lanes(bool busy) {
    uint active_lanes = subgroupBallotBitCount(subgroupBallot(busy));
    uint launched = subgroupBallotBitCount(subgroupBallot(true));
    if (subgroupElect()) {
        atomicAdd(queues[WAVE_LANES + 2u * STAGE], active_lanes);
        atomicAdd(queues[WAVE_LANES + 2u * STAGE + 1u], launched);
    }
}

// The refilling stages' utilization: steps with a ray over steps, summed per subgroup.
void count_lane_steps(uvec2 steps) {
    uvec2 sum = subgroupAdd(steps);
    if (subgroupElect()) {
        atomicAdd(queues[WAVE_LANES + 2u * STAGE], sum.x);
        atomicAdd(queues[WAVE_LANES + 2u * STAGE + 1u], sum.y);
    }
}

// The shade stage's shadow ray, queued once the whole subgroup has shaded.
bool pending_shadow = false;
ShadowRay pending_ray;

void resolve_next_event(inout PathState s, NextEvent e) {
    pending_shadow = true;
    pending_ray.origin = e.origin;
    pending_ray.tmax = e.tmax;
    pending_ray.direction = e.direction;
    pending_ray.contribution = e.contribution;
}

// The path's radiance is written by the refill stage, after its last shadow ray.
void end_path(inout PathState s) {
    s.flags &= ~PATH_ALIVE;
}

uint groups_for(uint n) {
    return (n + WORKGROUP_SIZE - 1u) / WORKGROUP_SIZE;
}

void write_args(uint word, uint n) {
    queues[word] = groups_for(n);
    queues[word + 1u] = 1u;
    queues[word + 2u] = 1u;
}

// Lanes a trace stage launches for a queue of n entries.
uint trace_lanes(uint n) {
    return min(n, REFILL_LANES);
}

uint paths = 0u;
uint segments = 0u;
uint restarts = 0u;

void flush_counters() {
    uvec4 a = subgroupAdd(uvec4(camera_rays, extension_rays, shadow_rays, paths));
    uvec4 b = subgroupAdd(uvec4(segments, restarts, nonfinite_paths, 0u));
    if (subgroupElect()) {
        if (a.x != 0u) atomicAdd(counters.camera_rays, a.x);
        if (a.y != 0u) atomicAdd(counters.extension_rays, a.y);
        if (a.z != 0u) atomicAdd(counters.shadow_rays, a.z);
        if (a.w != 0u) atomicAdd(counters.paths_completed, a.w);
        if (b.x != 0u) atomicAdd(counters.path_segments, b.x);
        if (b.y != 0u) atomicAdd(counters.restarts, b.y);
        if (b.z != 0u) atomicAdd(counters.nonfinite_paths, b.z);
    }
}

void generate() {
    uint lane = gl_GlobalInvocationID.x;
    bool starts = lane < min(dispatch.lane_count, job_count());
    PathState s;
    if (starts) {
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
        start_job(s, lane);  // the host starts the pool's counter past the lanes
        store_state(lane, s);
    }
    uint at = append(WAVE_NEXT_COUNT, starts);
    if (starts) {
        queues[extend_queue(wave_index() + 1u) + at] = lane;
    }
    count_lanes(starts);
}

void extend() {
    count_lane_steps(trace_refilling(queues[WAVE_EXTEND_COUNT], dispatch.rays_per_lane, false));
}

void shade() {
    uint i = gl_GlobalInvocationID.x;
    bool busy = i < queues[WAVE_EXTEND_COUNT];
    uint slot = 0u;
    bool alive = false;
    if (busy) {
        slot = queues[extend_queue(wave_index()) + i];
        PathState s = load_state(slot);
        shade_traced(s, wave_hits[slot]);
        alive = (s.flags & PATH_ALIVE) != 0u;
        store_state(slot, s);
    }
    uint next_at = append(WAVE_NEXT_COUNT, busy && alive);
    if (busy && alive) {
        queues[extend_queue(wave_index() + 1u) + next_at] = slot;
    }
    uint refill_at = append(WAVE_REFILL_COUNT, busy && !alive);
    if (busy && !alive) {
        queues[refill_queue() + refill_at] = slot;
    }
    uint shadow_at = append(WAVE_SHADOW_COUNT, pending_shadow);
    if (pending_shadow) {
        pending_ray.slot = slot;
        shadow_queue[shadow_at] = pending_ray;
    }
    count_lanes(busy);
}

// Adds an unoccluded shadow ray's contribution to its path.
void add_next_event(ShadowRay r) {
    // A path has at most one shadow ray a wave: no other lane writes its state.
    uint at = state_word(3u, r.slot);
    wave_states[at].xyz = floatBitsToUint(uintBitsToFloat(wave_states[at].xyz) + r.contribution);
}

void shadow() {
    count_lane_steps(trace_refilling(queues[WAVE_SHADOW_COUNT], dispatch.rays_per_lane, true));
}

// The trace stages' items (persistent_lanes.glsl): extend's queue entries and shadow's
// rays, traced as trace_closest and trace_any would.
uint refill_claim(uint n) {
    return atomicAdd(queues[STAGE == WAVE_EXTEND ? WAVE_EXTEND_CLAIMED : WAVE_SHADOW_CLAIMED], n);
}

void refill_start(uint i) {
    if (STAGE == WAVE_EXTEND) {
        uint slot = queues[extend_queue(wave_index()) + i];
        vec3 origin = uintBitsToFloat(wave_states[state_word(0u, slot)].xyz);
        vec3 direction = uintBitsToFloat(wave_states[state_word(1u, slot)].xyz);
        bvh_start(origin, direction, 0.0, INFINITY);
    } else {
        ShadowRay r = shadow_queue[i];
        bvh_start(r.origin, r.direction, 0.0, r.tmax);
    }
}

void refill_finish(uint i) {
    if (STAGE == WAVE_EXTEND) {
        wave_hits[queues[extend_queue(wave_index()) + i]] = bvh_hit;
    } else if (bvh_hit.triangle == 0xffffffffu) {
        add_next_event(shadow_queue[i]);
    }
}

void refill() {
    uint i = gl_GlobalInvocationID.x;
    bool busy = i < queues[WAVE_REFILL_COUNT];
    uint slot = 0u;
    PathState s;
    if (busy) {
        slot = queues[refill_queue() + i];
        s = load_state(slot);
        sample_results[s.job] = SampleResult(finite_radiance(s.path_radiance), 1u);
        paths += 1u;
        segments += s.depth;
        s.paths_completed += 1u;
        s.segments_completed += s.depth;
    }
    // §3.1: the slot starts the pool's next job at once.
    uint job = take_jobs(busy);
    bool restarts_path = busy && job < job_count();
    if (restarts_path) {
        restarts += 1u;
        s.restarts += 1u;
        start_job(s, job);
    }
    if (busy) {
        store_state(slot, s);
    }
    uint at = append(WAVE_NEXT_COUNT, restarts_path);
    if (restarts_path) {
        queues[extend_queue(wave_index() + 1u) + at] = slot;
    }
    count_lanes(busy);
}

void main() {
    if (STAGE == WAVE_ARGS || STAGE == WAVE_ROTATE) {
        if (gl_GlobalInvocationID.x == 0u) {
            if (STAGE == WAVE_ARGS) {
                write_args(WAVE_SHADOW_ARGS, trace_lanes(queues[WAVE_SHADOW_COUNT]));
                write_args(WAVE_REFILL_ARGS, queues[WAVE_REFILL_COUNT]);
                queues[WAVE_SHADOW_CLAIMED] = 0u;
            } else {
                uint n = queues[WAVE_NEXT_COUNT];
                queues[WAVE_EXTEND_COUNT] = n;
                queues[WAVE_NEXT_COUNT] = 0u;
                queues[WAVE_SHADOW_COUNT] = 0u;
                queues[WAVE_REFILL_COUNT] = 0u;
                write_args(WAVE_EXTEND_ARGS, n);
                write_args(WAVE_EXTEND_TRACE_ARGS, trace_lanes(n));
                queues[WAVE_EXTEND_CLAIMED] = 0u;
                if (n != 0u) {
                    queues[WAVE_WAVES_RUN] += 1u;  // the coming wave has work
                }
            }
        }
        return;
    }
    if (STAGE == WAVE_GENERATE) {
        generate();
    } else if (STAGE == WAVE_EXTEND) {
        extend();
    } else if (STAGE == WAVE_SHADE) {
        shade();
    } else if (STAGE == WAVE_SHADOW) {
        shadow();
    } else {
        refill();
    }
    flush_counters();
}
