// Traces a buffer of rays (closest hit, or any hit with ANY_HIT): the difftest against
// obvhs on the CPU and the raw traversal benchmark.
#version 460
#include "bvh.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const bool ANY_HIT = false;
// Persistent threads with dynamic ray fetch (Aila and Laine 2009): a launch of about
// as many lanes as the GPU holds at once, each lane claiming the next ray from a global
// counter when it is done with its last, rather than one lane per ray.
layout(constant_id = 2) const bool DYNAMIC_FETCH = false;
layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_RAYS) readonly buffer Rays { Ray rays[]; };
layout(scalar, set = 0, binding = BINDING_HITS) writeonly buffer Hits { Hit hits[]; };
layout(set = 0, binding = BINDING_RAY_FETCH) buffer RayFetch { uint next_ray; };

void trace_one(uint i) {
    Ray r = rays[dispatch.lane_offset + i];
    TriangleHit h = trace_bvh(r.origin, r.direction, r.tmin, r.tmax, ANY_HIT);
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

void main() {
    if (DYNAMIC_FETCH) {
        // One atomic per ray. Benchmark only: slower than one lane per ray on an H100
        // except for diffuse rays (docs/results/gpu/h100-wave3), where its hits agree
        // exactly; on llvmpipe 22.3 it returns a miss for some 1 in 2 000 rays that one
        // lane per ray hits (cause not found), so `bench` reports the disagreement.
        while (true) {
            uint i = atomicAdd(next_ray, 1u);
            if (i >= dispatch.lane_count) {
                break;
            }
            trace_one(i);
        }
        return;
    }
    // Grid-stride: a dispatch of fewer invocations than rays (one dispatch may hold more
    // rays than the 65535-workgroup limit allows lanes) walks them in strides.
    uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    for (uint i = gl_GlobalInvocationID.x; i < dispatch.lane_count; i += stride) {
        trace_one(i);
    }
}
