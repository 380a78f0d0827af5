// Traces a buffer of rays (closest hit, or any hit with ANY_HIT): the difftest against
// obvhs on the CPU and the raw traversal benchmark.
#version 460
#include "persistent_lanes.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ANY_HIT = false;
// Persistent lanes that replace terminated rays (persistent_lanes.glsl): a launch of
// about as many lanes as the GPU holds, the host capping each lane's rays on llvmpipe.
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

uint refill_claim(uint n) {
    return atomicAdd(next_ray, n);
}

void refill_start(uint i) {
    Ray r = rays[dispatch.lane_offset + i];
    bvh_start(r.origin, r.direction, r.tmin, r.tmax);
}

void refill_finish(uint i) {
    write_hit(i, bvh_hit);
}

void main() {
    if (REFILL) {
        trace_refilling(dispatch.lane_count, dispatch.rays_per_lane, ANY_HIT);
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
