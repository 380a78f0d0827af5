// Traces a buffer of rays (closest hit, or any hit with ANY_HIT): the difftest against
// obvhs on the CPU and the raw traversal benchmark.
#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_vote : require
#include "bvh.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ANY_HIT = false;
// Persistent threads that replace terminated rays (Aila and Laine 2009, §4): a launch
// of about as many lanes as the GPU holds, where a lane whose ray is done takes the next
// one inside the traversal loop instead of idling until its subgroup's longest ray ends.
layout(constant_id = 2) const bool REFILL = false;
layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_RAYS) readonly buffer Rays { Ray rays[]; };
layout(scalar, set = 0, binding = BINDING_HITS) writeonly buffer Hits { Hit hits[]; };
layout(set = 0, binding = BINDING_RAY_FETCH) buffer RayFetch { uint next_ray; };

void write_hit(uint i, TriangleHit h) {
    Hit out_hit;
    out_hit.t = h.t;
    out_hit.triangle = h.triangle == 0xffffffffu ? 0xffffffffu : load_triangle_shading(h.triangle).source_index;
    out_hit.normal = vec3(0.0);
    out_hit.albedo = vec3(0.0);
    if (h.triangle != 0xffffffffu) {
        Triangle tri = load_triangle(h.triangle);
        out_hit.normal = normalize(cross(tri.v1.xyz - tri.v0.xyz, tri.v2.xyz - tri.v0.xyz));
    }
    hits[dispatch.lane_offset + i] = out_hit;
}

// Each step, once a quarter of the subgroup is idle, the subgroup claims as many rays
// with one atomic and its idle lanes start them: the traversal's own path
// regeneration. (The CUDA twin, scripts/gpu/cuda-twin, measured a quarter against
// one lane and a half: docs/results/gpu/h100-wave7.) llvmpipe ends every loop of an
// invocation once all its loops together have gone round 65 535 times (Mesa's
// LP_MAX_TGSI_LOOP_ITERATIONS, one counter per shader), so the host gives each lane
// only a few rays there (Renderer::trace_rays_repeated).
void trace_refilling() {
    uint refill_at = max(1u, gl_SubgroupSize / 4u);
    // What this subgroup may still claim (rays_per_lane 0: the whole pool).
    uint quota = dispatch.rays_per_lane == 0u ? 0xffffffffu : dispatch.rays_per_lane * gl_SubgroupSize;
    uint ray = 0u;
    bool tracing = false;
    bool pool_open = true;
    while (true) {
        uvec4 idle = subgroupBallot(!tracing);
        uint idle_count = subgroupBallotBitCount(idle);
        if (pool_open && idle_count >= min(refill_at, quota)) {
            uint claim = min(idle_count, quota);
            uint base = 0u;
            if (subgroupElect()) {
                base = atomicAdd(next_ray, claim);
            }
            base = subgroupBroadcastFirst(base);
            uint rank = subgroupBallotExclusiveBitCount(idle);
            if (!tracing && rank < claim) {
                ray = base + rank;
                if (ray < dispatch.lane_count) {
                    Ray r = rays[dispatch.lane_offset + ray];
                    bvh_start(r.origin, r.direction, r.tmin, r.tmax);
                    tracing = true;
                }
            }
            quota -= claim;
            pool_open = base + claim < dispatch.lane_count && quota > 0u;
        }
        if (subgroupAll(!tracing)) {
            if (!pool_open) {
                break;
            }
            continue;
        }
        if (tracing && !bvh_step(ANY_HIT)) {
            write_hit(ray, bvh_hit);
            tracing = false;
        }
    }
}

void main() {
    if (REFILL) {
        trace_refilling();
        return;
    }
    // Grid-stride: a dispatch of fewer invocations than rays (one dispatch may hold more
    // rays than the 65535-workgroup limit allows lanes) walks them in strides.
    uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    for (uint i = gl_GlobalInvocationID.x; i < dispatch.lane_count; i += stride) {
        Ray r = rays[dispatch.lane_offset + i];
        write_hit(i, trace_bvh(r.origin, r.direction, r.tmin, r.tmax, ANY_HIT));
    }
}
