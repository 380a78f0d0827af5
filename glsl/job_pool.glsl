// The pool of jobs (pixel samples) that path regeneration (§3.1) hands out to lanes whose
// paths ended: its counter, and take_jobs, which serves a whole subgroup with one atomic.
#ifndef JOB_POOL_GLSL
#define JOB_POOL_GLSL

#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require

#include "layout.glsl"

// Next job to hand out: the host sets it before a batch, to the lane count where lane i
// starts with job i, else to 0. With DISPATCH_RESIDENT_LANES (trace_paths.comp), the
// subgroups that have left the batch's first dispatch, and the lanes that started a path
// in it (both 0 at the start).
// Then the closing phase's compaction (trace_paths.comp): queue q's paths are at path
// states q * closing_slots + i, and each queue is (path count, indirect workgroups x y z).
// Words as shared.rs pool_word.
layout(scalar, set = 0, binding = BINDING_SAMPLE_POOL) buffer SamplePool {
    uint next_job;
    uint first_dispatch_exits;
    uint resident_lanes;
    uint closing_slots;
    uvec4 closing_queues[2];
};

// The pool's next jobs for the lanes that `wants` one: one atomic per subgroup, each
// lane's job by the ballot's prefix count (the lanes' order), where an atomic per lane
// would contend on the one counter. Called in uniform control flow by the whole
// subgroup; the job may be past the pool's end.
uint take_jobs(bool wants) {
    uvec4 ballot = subgroupBallot(wants);
    uint n = subgroupBallotBitCount(ballot);
    uint base = 0u;
    if (subgroupElect() && n > 0u) {
        base = atomicAdd(next_job, n);
    }
    return subgroupBroadcastFirst(base) + subgroupBallotExclusiveBitCount(ballot);
}

#endif
