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
    return ls;
}

// Area pdf to solid angle at a receiver `dist2` away seeing the light at cos_light.
float light_pdf_solid_angle(float pdf_area, float dist2, float cos_light) {
    return cos_light > 0.0 ? pdf_area * dist2 / cos_light : 0.0;
}

// The solid-angle pdf of sample_light_emission choosing a direction at cos_light from
// the emitter's normal: cosine-weighted, over both sides (half each) of a double-sided
// emitter.
float light_emission_direction_pdf(float cos_light, bool double_sided) {
    return cos_light > 0.0 ? cos_light * INV_PI * (double_sided ? 0.5 : 1.0) : 0.0;
}

// The first vertex y_0 of a BDPT light subpath and its first direction: a light chosen
// by power, a uniform point on it (the pdf of sample_light_point), a side (half each for
// a double-sided emitter) and a cosine-weighted direction.
struct LightEmission {
    vec3 position;
    // Unit geometric normal of the side that emits.
    vec3 normal;
    vec3 direction;
    vec3 radiance;
    // Area pdf of the point (pick probability / area) and solid-angle pdf of the direction.
    float pdf_area;
    float pdf_direction;
};

LightEmission sample_light_emission(float u_pick, vec2 u_point, float u_side, vec2 u_direction) {
    LightEmission e;
    Light light = lights[pick_light(u_pick)];
    Triangle lt = triangles[light.triangle];
    Material lm = materials[triangle_shading[light.triangle].material];
    vec2 b = sample_triangle(u_point.x, u_point.y);
    e.position = lt.v0 * (1.0 - b.x - b.y) + lt.v1 * b.x + lt.v2 * b.y;
    vec3 n = cross(lt.v1 - lt.v0, lt.v2 - lt.v0);
    float len = length(n);
    e.normal = len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);
    bool double_sided = (lm.flags & MATERIAL_DOUBLE_SIDED) != 0u;
    if (double_sided && u_side < 0.5) {
        e.normal = -e.normal;
    }
    float pdf;
    e.direction = sample_cosine_hemisphere(e.normal, u_direction.x, u_direction.y, pdf);
    e.pdf_direction = light_emission_direction_pdf(dot(e.normal, e.direction), double_sided);
    e.pdf_area = len > 0.0 ? light.pick_probability / light.area : 0.0;
    e.radiance = lm.emission;
    return e;
}

#endif
