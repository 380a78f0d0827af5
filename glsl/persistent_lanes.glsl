// Persistent lanes that replace terminated rays (Aila and Laine 2009, §4): the
// traversal's own path regeneration. A lane whose ray is done takes the next item at
// once, inside the traversal loop (bvh.glsl's bvh_step), instead of idling until its
// subgroup's longest ray ends. Once a quarter of the subgroup is idle, the subgroup
// claims as many items with one atomic. The CUDA twin (scripts/gpu/cuda-twin) measured a
// quarter against one lane and a half (docs/results/gpu/h100-wave7).
//
// The including kernel defines the three hooks below, for its items 0 .. count-1:
//   refill_claim(n):   claims n items, returns the first (an atomic on its counter);
//   refill_start(i):   bvh_start's item i's ray;
//   refill_finish(i):  stores item i's result from bvh_hit.
//
// llvmpipe ends every loop of an invocation once all its loops together have gone round
// 65 535 times (Mesa's LP_MAX_TGSI_LOOP_ITERATIONS, one counter an invocation), and runs
// a workgroup's subgroups one after another, so that its first subgroup would drain the
// pool: there `items_per_lane` caps what a subgroup claims (0: no cap).
#ifndef PERSISTENT_LANES_GLSL
#define PERSISTENT_LANES_GLSL

#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_vote : require

#include "bvh.glsl"

uint refill_claim(uint n);
void refill_start(uint item);
void refill_finish(uint item);

// Called by every lane of the subgroup, in uniform control flow. Returns the lane's
// steps with a ray and the steps the subgroup ran (lane utilization).
uvec2 trace_refilling(uint count, uint items_per_lane, bool any_hit) {
    // With the if-if traversal pass, an eighth and three eighths of the subgroup lost 5%
    // somewhere and gained less elsewhere (docs/results/gpu/h100-wave14, a909053).
    uint refill_at = max(1u, gl_SubgroupSize / 4u);
    // What this subgroup may still claim.
    uint quota = items_per_lane == 0u ? 0xffffffffu : items_per_lane * gl_SubgroupSize;
    uint item = 0u;
    bool tracing = false;
    bool pool_open = true;
    uvec2 steps = uvec2(0u);
    while (true) {
        uvec4 idle = subgroupBallot(!tracing);
        uint idle_count = subgroupBallotBitCount(idle);
        if (pool_open && idle_count >= min(refill_at, quota)) {
            uint claim = min(idle_count, quota);
            uint base = 0u;
            if (subgroupElect()) {
                base = refill_claim(claim);
            }
            base = subgroupBroadcastFirst(base);
            uint rank = subgroupBallotExclusiveBitCount(idle);
            if (!tracing && rank < claim && base + rank < count) {
                item = base + rank;
                refill_start(item);
                tracing = true;
            }
            quota -= claim;
            pool_open = base + claim < count && quota > 0u;
        }
        if (subgroupAll(!tracing)) {
            if (!pool_open) {
                break;
            }
            continue;
        }
        steps += uvec2(tracing ? 1u : 0u, 1u);
        if (tracing && !bvh_step(any_hit)) {
            refill_finish(item);
            tracing = false;
        }
    }
    return steps;
}

#endif
