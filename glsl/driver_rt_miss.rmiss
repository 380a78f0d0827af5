// The driver-rt peer: a ray that meets nothing keeps the miss record the ray generation
// stage set up (t = the ray's tmax, no triangle), as trace_bvh returns it.
#version 460
#include "driver_rt.glsl"

layout(location = 0) rayPayloadInEXT DriverRtPayload payload;

void main() {
    payload.triangle = 0xffffffffu;
}
