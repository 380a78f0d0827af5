// One camera ray through each pixel centre: hit distance, triangle id and shading
// normal (the depth, primid and normal AOVs). Pixel lane_offset + i goes to slot
// pixel - pixel_offset, so a band of rows fits a buffer of its own size.
#version 460
#include "bvh.glsl"
#include "camera.glsl"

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
    if (h.triangle != 0xffffffffu) {
        TriangleShading sh = triangle_shading[h.triangle];
        out_hit.triangle = sh.source_index;
        float b0 = 1.0 - h.b1 - h.b2;
        vec3 n = sh.n0 * b0 + sh.n1 * h.b1 + sh.n2 * h.b2;
        Triangle tri = triangles[h.triangle];
        vec3 ng = normalize(cross(tri.v1 - tri.v0, tri.v2 - tri.v0));
        out_hit.normal = length(n) > 0.0 ? normalize(n) : ng;
    }
    hits[pixel - dispatch.pixel_offset] = out_hit;
}
