// Emitters: picking an emissive triangle by power and a uniform point on it for
// next-event estimation, and the solid-angle pdf of that choice for MIS.
#ifndef LIGHTS_GLSL
#define LIGHTS_GLSL

#include "sampling.glsl"
#include "scene.glsl"

struct LightSample {
    vec3 position;
    vec3 normal;
    // Emitted radiance toward the shading point (0 if it sees the back of a one-sided
    // emitter).
    vec3 radiance;
    // Area pdf: pick probability / triangle area.
    float pdf_area;
};

// The first light whose cumulative pick probability exceeds u (binary search).
uint pick_light(float u) {
    uint lo = 0u;
    uint hi = frame.light_count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (lights[mid].cdf > u) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

// A point on a light chosen by power, seen from `from`; pdf_area 0 if degenerate.
LightSample sample_light_point(vec3 from, float u_pick, vec2 u) {
    LightSample ls;
    Light light = lights[pick_light(u_pick)];
    Triangle lt = triangles[light.triangle];
    Material lm = materials[triangle_shading[light.triangle].material];
    vec2 b = sample_triangle(u.x, u.y);
    ls.position = lt.v0 * (1.0 - b.x - b.y) + lt.v1 * b.x + lt.v2 * b.y;
    vec3 n = cross(lt.v1 - lt.v0, lt.v2 - lt.v0);
    float len = length(n);
    ls.pdf_area = len > 0.0 ? light.pick_probability / light.area : 0.0;
    ls.normal = len > 0.0 ? n / len : vec3(0.0);
    bool front = dot(ls.normal, from - ls.position) > 0.0;
    ls.radiance = front || (lm.flags & MATERIAL_DOUBLE_SIDED) != 0u ? lm.emission : vec3(0.0);
    if (HAS_TEXTURES && lm.emissive_texture >= 0) {
        ls.radiance *= sample_texture_ref(lm.emissive_texture, light.triangle, b.x, b.y).rgb;
    }
    if (HAS_ALPHA && alpha_passes(light.triangle, b.x, b.y, from, ls.position - from)) {
        ls.radiance = vec3(0.0);  // a cut-out (or, by chance, passed-through) emitter point
    }
    return ls;
}

// Area pdf to solid angle at a receiver `dist2` away seeing the light at cos_light.
float light_pdf_solid_angle(float pdf_area, float dist2, float cos_light) {
    return cos_light > 0.0 ? pdf_area * dist2 / cos_light : 0.0;
}

#endif
