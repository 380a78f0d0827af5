// The driver-rt benchmark peer (src/render/rt_peer.rs): the payload its stages share.
// The peer traces the very rays of `trace_rays.comp` (the same array at binding RAYS)
// through the driver's own acceleration structure and writes the same HITS records, so
// the bench compares two traversals of one workload, hit for hit.
#ifndef DRIVER_RT_GLSL
#define DRIVER_RT_GLSL

#extension GL_EXT_ray_tracing : require

#include "layout.glsl"

// What the closest-hit or miss stage reports back to the ray generation stage.
struct DriverRtPayload {
    float t;
    uint triangle;  // BVH order (the BLAS's primitive index); 0xffffffff on a miss
};

#endif
