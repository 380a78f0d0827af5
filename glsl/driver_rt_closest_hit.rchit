// The driver-rt peer: the closest hit's distance and triangle (the BLAS has one
// geometry of the BVH-order triangles without an index buffer, so the primitive index
// is the BVH-order slot that trace_bvh reports).
#version 460
#include "driver_rt.glsl"

layout(location = 0) rayPayloadInEXT DriverRtPayload payload;

void main() {
    payload.t = gl_HitTEXT;
    payload.triangle = uint(gl_PrimitiveID);
}
