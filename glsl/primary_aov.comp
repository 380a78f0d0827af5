// One camera ray through each pixel centre: hit distance, triangle id, shading normal
// and albedo, facing the camera's side of double-sided surfaces (the depth, primid,
// normal and albedo AOVs). Pixel lane_offset + i goes to slot pixel - pixel_offset, so a band of
// rows fits a buffer of its own size.
#version 460
#include "camera.glsl"
#include "surface.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_HITS) writeonly buffer Hits { Hit hits[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= dispatch.lane_count) {
        return;
    }
    uint pixel = dispatch.lane_offset + i;
    vec3 origin, direction;
    generate_camera_ray(pixel, vec2(0.5), vec2(0.5), origin, direction);
    TriangleHit h = trace_closest(origin, direction, uintBitsToFloat(0x7f800000u));
    Hit out_hit;
    out_hit.t = h.t;
    out_hit.triangle = 0xffffffffu;
    out_hit.normal = vec3(0.0);
    out_hit.albedo = vec3(0.0);
    if (h.triangle != 0xffffffffu) {
        Surface s = surface_at(h, direction);
        out_hit.triangle = s.source_index;
        out_hit.normal = s.shading_normal;
        out_hit.albedo = s.albedo;
    }
    hits[pixel - dispatch.pixel_offset] = out_hit;
}
