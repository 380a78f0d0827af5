// Emitters for next-event estimation: one distribution over every emitter by power
// (emissive triangles, KHR_lights_punctual lights, the environment; binding LIGHTS),
// a point on the chosen one, and the solid-angle pdfs of those choices for MIS.
#ifndef LIGHTS_GLSL
#define LIGHTS_GLSL

#include "sampling.glsl"
#include "scene.glsl"

// The punctual lights; the environment map (equirectangular RGB texels, row 0 at +Y,
// src/scene/emitters.rs EnvironmentMap); its tables: EnvironmentParams, then the marginal
// CDF over rows (height floats) and the conditional CDF of each row (width floats each).
// Read through load_punctual_light, environment_map_radiance, load_environment and
// environment_cdf_at, as storage or texel buffers (scene.glsl).
#ifdef SCENE_TEXEL_BUFFERS
layout(set = 0, binding = BINDING_PUNCTUAL_LIGHTS) uniform usamplerBuffer punctual_light_texels;
layout(set = 0, binding = BINDING_ENVIRONMENT_MAP) uniform usamplerBuffer environment_map_texels;
layout(set = 0, binding = BINDING_ENVIRONMENT_TABLES) uniform usamplerBuffer environment_table_texels;
PunctualLight load_punctual_light(uint i) {
    PunctualLight p;
    p.position = RECORD_VEC3(punctual_light_texels, 4u, i, 0u);
    p.kind = RECORD_WORD(punctual_light_texels, 4u, i, 3u);
    p.direction = RECORD_VEC3(punctual_light_texels, 4u, i, 4u);
    p.inv_range = RECORD_FLOAT(punctual_light_texels, 4u, i, 7u);
    p.intensity = RECORD_VEC3(punctual_light_texels, 4u, i, 8u);
    p.cone_scale = RECORD_FLOAT(punctual_light_texels, 4u, i, 11u);
    p.cone_offset = RECORD_FLOAT(punctual_light_texels, 4u, i, 12u);
    for (uint k = 0u; k < 3u; k++) {
        p._pad[k] = RECORD_WORD(punctual_light_texels, 4u, i, 13u + k);
    }
    return p;
}
// Word i of a texel buffer of words.
#define TEXEL_WORD(buf, i) texelFetch(buf, int((i) / 4u))[(i) % 4u]
vec3 environment_map_radiance(uint i) {
    return uintBitsToFloat(uvec3(TEXEL_WORD(environment_map_texels, 3u * i), TEXEL_WORD(environment_map_texels, 3u * i + 1u),
                                 TEXEL_WORD(environment_map_texels, 3u * i + 2u)));
}
EnvironmentParams load_environment() {
    EnvironmentParams e;
    e.radiance = RECORD_VEC3(environment_table_texels, 2u, 0u, 0u);
    e.kind = RECORD_WORD(environment_table_texels, 2u, 0u, 3u);
    e.width = RECORD_WORD(environment_table_texels, 2u, 0u, 4u);
    e.height = RECORD_WORD(environment_table_texels, 2u, 0u, 5u);
    e.pick_probability = RECORD_FLOAT(environment_table_texels, 2u, 0u, 6u);
    e._pad = RECORD_WORD(environment_table_texels, 2u, 0u, 7u);
    return e;
}
float environment_cdf_at(uint i) { return uintBitsToFloat(TEXEL_WORD(environment_table_texels, 8u + i)); }
#else
layout(scalar, set = 0, binding = BINDING_PUNCTUAL_LIGHTS) readonly buffer PunctualLights { PunctualLight punctual_lights[]; };
layout(scalar, set = 0, binding = BINDING_ENVIRONMENT_MAP) readonly buffer EnvironmentMap { vec3 environment_texels[]; };
layout(scalar, set = 0, binding = BINDING_ENVIRONMENT_TABLES) readonly buffer EnvironmentTables {
    EnvironmentParams environment_params;
    float environment_cdf[];
};
PunctualLight load_punctual_light(uint i) { return punctual_lights[i]; }
vec3 environment_map_radiance(uint i) { return environment_texels[i]; }
EnvironmentParams load_environment() { return environment_params; }
float environment_cdf_at(uint i) { return environment_cdf[i]; }
#endif

struct LightSample {
    vec3 position;
    vec3 normal;
    // Emitted radiance toward the shading point (0 if it sees the back of a one-sided
    // emitter).
    vec3 radiance;
    // Area pdf: pick probability / triangle area.
    float pdf_area;
    // Barycentrics of the point on the light's triangle.
    vec2 b;
};

// The first light whose cumulative pick probability exceeds u (binary search).
uint pick_light(float u) {
    uint lo = 0u;
    uint hi = frame.light_count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (load_light(mid).cdf > u) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

// A uniform point on the emissive triangle `light`, seen from `from`; pdf_area 0 if
// degenerate.
// The point at barycentrics b of emissive triangle `light`: its position, the wound
// unit normal (0 if degenerate) and the area pdf of picking it (0 if degenerate).
vec3 light_triangle_point(Light light, vec2 b, out vec3 normal, out float pdf_area) {
    Triangle lt = load_triangle(light.index);
    vec3 n = cross(lt.v1.xyz - lt.v0.xyz, lt.v2.xyz - lt.v0.xyz);
    float len = length(n);
    normal = len > 0.0 ? n / len : vec3(0.0);
    pdf_area = len > 0.0 ? light.pick_probability / light.area : 0.0;
    return lt.v0.xyz * (1.0 - b.x - b.y) + lt.v1.xyz * b.x + lt.v2.xyz * b.y;
}

LightSample sample_light_point(vec3 from, Light light, vec2 u) {
    LightSample ls;
    Material lm = load_material(load_triangle_shading(light.index).material);
    vec2 b = sample_triangle(u.x, u.y);
    ls.b = b;
    ls.position = light_triangle_point(light, b, ls.normal, ls.pdf_area);
    bool front = dot(ls.normal, from - ls.position) > 0.0;
    ls.radiance = front || (lm.flags & MATERIAL_DOUBLE_SIDED) != 0u ? lm.emission : vec3(0.0);
    if (HAS_TEXTURES && lm.emissive_texture >= 0) {
        ls.radiance *= sample_texture_ref(lm.emissive_texture, light.index, b.x, b.y).rgb;
    }
    if (HAS_ALPHA && alpha_passes(light.index, b.x, b.y, from, ls.position - from)) {
        ls.radiance = vec3(0.0);  // a cut-out (or, by chance, passed-through) emitter point
    }
    return ls;
}

// Area pdf to solid angle at a receiver `dist2` away seeing the light at cos_light.
float light_pdf_solid_angle(float pdf_area, float dist2, float cos_light) {
    return cos_light > 0.0 ? pdf_area * dist2 / cos_light : 0.0;
}

// Light arriving at `from` from punctual light `pl` (KHR_lights_punctual): direction wi
// toward it, distance (infinite for directional lights) and the irradiance it gives a
// surface facing it, I / d² times the spec's cone falloff and range window for point
// and spot lights, E for directional ones (units: docs/lights.md). A delta light: no
// pdf, no MIS.
vec3 punctual_irradiance(PunctualLight pl, vec3 from, out vec3 wi, out float dist) {
    if (pl.kind == PUNCTUAL_DIRECTIONAL) {
        wi = -pl.direction;
        dist = uintBitsToFloat(0x7f800000u);
        return pl.intensity;
    }
    vec3 d = pl.position - from;
    float dist2 = dot(d, d);
    dist = sqrt(dist2);
    if (!(dist2 > 0.0)) {
        wi = vec3(0.0, 0.0, 1.0);
        return vec3(0.0);
    }
    wi = d / dist;
    // The spec's recommended window: max(min(1 - (d / range)^4, 1), 0).
    float x = dist * pl.inv_range;
    float window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
    // The spec's reference falloff: saturate(cos * scale + offset)², from the axis.
    float cone = clamp(dot(pl.direction, -wi) * pl.cone_scale + pl.cone_offset, 0.0, 1.0);
    return pl.intensity * (window * cone * cone / dist2);
}

// Equirectangular (u, v) of unit direction d: theta from +Y, u = 1/2 + atan(x, -z) / 2pi
// (src/scene/emitters.rs direction_to_uv).
vec2 environment_uv(vec3 d) {
    return vec2(0.5 + atan(d.x, -d.z) * (0.5 * INV_PI), acos(clamp(d.y, -1.0, 1.0)) * INV_PI);
}

ivec2 environment_texel(vec3 d) {
    EnvironmentParams env = load_environment();
    vec2 uv = environment_uv(d);
    int w = int(env.width);
    int h = int(env.height);
    return ivec2(clamp(int(uv.x * float(w)), 0, w - 1), clamp(int(uv.y * float(h)), 0, h - 1));
}

// Radiance of the environment along unit direction d (nearest texel: the sampling
// tables are piecewise constant).
vec3 environment_radiance(vec3 d) {
    EnvironmentParams env = load_environment();
    if (env.kind == ENVIRONMENT_KIND_CONSTANT) {
        return env.radiance;
    }
    if (env.kind != ENVIRONMENT_KIND_MAP) {
        return vec3(0.0);
    }
    ivec2 t = environment_texel(d);
    return env.radiance * environment_map_radiance(uint(t.y * int(env.width) + t.x));
}

// Probability of entry i of the CDF starting at environment_cdf_at(base).
float cdf_probability(uint base, uint i) {
    return environment_cdf_at(base + i) - (i > 0u ? environment_cdf_at(base + i - 1u) : 0.0);
}

// The first of `count` entries from environment_cdf_at(base) that exceeds u.
uint search_cdf(uint base, uint count, float u) {
    uint lo = 0u;
    uint hi = count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (environment_cdf_at(base + mid) > u) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

// Solid-angle pdf of sample_environment choosing d (given that the environment was
// picked): uniform over the sphere for a constant one; for a map p(u, v) / (2 pi² sin
// theta) with p(u, v) = P(row) P(column | row) width height (PBRT 3rd ed. §14.2.4).
float environment_pdf(vec3 d) {
    EnvironmentParams env = load_environment();
    if (env.kind == ENVIRONMENT_KIND_CONSTANT) {
        return 0.25 * INV_PI;
    }
    if (env.kind != ENVIRONMENT_KIND_MAP) {
        return 0.0;
    }
    float sin_theta = length(d.xz);  // precise near the poles, where 1 - y² is not
    if (!(sin_theta > 0.0)) {
        return 0.0;
    }
    ivec2 t = environment_texel(d);
    uint w = env.width;
    uint h = env.height;
    float p_uv = cdf_probability(0u, uint(t.y)) * cdf_probability(h + uint(t.y) * w, uint(t.x)) * float(w * h);
    return p_uv / (2.0 * PI * PI * sin_theta);
}

// A direction toward the environment and its solid-angle pdf: a row by the marginal
// CDF, a texel by its row's conditional CDF, a uniform point inside it (mirrors
// EnvironmentDistribution::sample).
vec3 sample_environment(vec4 u, out float pdf) {
    EnvironmentParams env = load_environment();
    if (env.kind == ENVIRONMENT_KIND_CONSTANT) {
        float z = 1.0 - 2.0 * u.x;
        float r = sqrt(max(0.0, 1.0 - z * z));
        float phi = 2.0 * PI * u.y;
        pdf = 0.25 * INV_PI;
        return vec3(r * cos(phi), z, r * sin(phi));
    }
    uint w = env.width;
    uint h = env.height;
    uint y = search_cdf(0u, h, u.x);
    uint x = search_cdf(h + y * w, w, u.y);
    float phi = 2.0 * PI * ((float(x) + u.z) / float(w) - 0.5);
    float theta = PI * (float(y) + u.w) / float(h);
    float s = sin(theta);
    vec3 d = vec3(s * sin(phi), cos(theta), -s * cos(phi));
    pdf = environment_pdf(d);
    return d;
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
    // The emissive triangle (BVH order) and the point's barycentrics on it.
    uint triangle;
    vec2 b;
};

LightEmission sample_light_emission(float u_pick, vec2 u_point, float u_side, vec2 u_direction) {
    LightEmission e;
    Light light = load_light(pick_light(u_pick));
    Material lm = load_material(load_triangle_shading(light.index).material);
    vec2 b = sample_triangle(u_point.x, u_point.y);
    e.triangle = light.index;
    e.b = b;
    e.position = light_triangle_point(light, b, e.normal, e.pdf_area);
    if (!(e.pdf_area > 0.0)) {
        e.normal = vec3(0.0, 0.0, 1.0);
    }
    bool double_sided = (lm.flags & MATERIAL_DOUBLE_SIDED) != 0u;
    if (double_sided && u_side < 0.5) {
        e.normal = -e.normal;
    }
    float pdf;
    e.direction = sample_cosine_hemisphere(e.normal, u_direction.x, u_direction.y, pdf);
    e.pdf_direction = light_emission_direction_pdf(dot(e.normal, e.direction), double_sided);
    e.radiance = lm.emission;
    if (HAS_TEXTURES && lm.emissive_texture >= 0) {
        e.radiance *= sample_texture_ref(lm.emissive_texture, light.index, b.x, b.y).rgb;
    }
    return e;
}

#endif
