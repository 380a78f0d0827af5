// Adds each lane's pass result (radiance sum, completed paths) to its pixel of the f64
// film. One lane per pixel in a pass, so no two invocations share a pixel.
#version 460
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
#include "layout.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_LANE_RESULTS) readonly buffer LaneResults { LaneResult lane_results[]; };
layout(scalar, set = 0, binding = BINDING_FILM) buffer Film { FilmPixel film[]; };

void main() {
    uint local_lane = gl_GlobalInvocationID.x;
    if (local_lane >= dispatch.lane_count) {
        return;
    }
    uint pixel = dispatch.lane_offset + local_lane;
    LaneResult r = lane_results[local_lane];
    film[pixel].radiance_sum += dvec3(r.radiance_sum);
    film[pixel].paths += double(r.paths);
}
