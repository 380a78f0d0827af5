// A ray's hit turned into the surface point every kernel shades or reports: position,
// geometric and shading normals, material and albedo. The one place a hit record is
// decoded (vk_mini_path_tracer's getObjectHitInfo).
#ifndef SURFACE_GLSL
#define SURFACE_GLSL

#include "bvh.glsl"

struct Surface {
    vec3 position;
    // Unit geometric normal, on the side the ray came from when the material is
    // double-sided (else as wound).
    vec3 geometric_normal;
    // Unit interpolated normal, flipped into the geometric normal's hemisphere.
    vec3 shading_normal;
    uint material;
    // Base colour times the vertex colour (COLOR_0) and the base colour texture.
    vec3 albedo;
    // The material's factors at this point (textures applied): what bsdf.glsl shades.
    float metallic;
    float roughness;
    // The dielectric's specular layer (KHR_materials_specular, _ior) and its
    // transmission (KHR_materials_transmission); read only by specular and
    // transmissive kernels (HAS_SPECULAR, HAS_TRANSMISSION), else 0.
    float specular;
    vec3 specular_color;
    float ior;
    float transmission;
    // KHR_materials_volume: false for a solid dielectric (a closed mesh wound outward),
    // shaded by kernels that track the medium a path is in (TRACKS_MEDIA: refraction
    // and absorption); true (the thin-walled BTDF) for every other surface, and in
    // kernels that don't track media (BDPT), which render volumes thin-walled.
    bool thin_walled;
    // For a solid dielectric: the ray arrived from outside (against the wound normal),
    // so the geometric normal's side is outside (ior 1) and its back is inside.
    bool entering;
    // Emitted radiance (emissive texture applied).
    vec3 emission;
    // The ray arrived at the back of a one-sided surface, which is black.
    bool back_of_one_sided;
    // Area pdf of picking this point for next-event estimation (0 if it does not emit).
    float light_pdf_area;
    // Index of the triangle in scene order.
    uint source_index;
};

// The geometric normal as wound (not normalized).
vec3 triangle_normal(uint triangle_index) {
    Triangle tri = load_triangle(triangle_index);
    return cross(tri.v1.xyz - tri.v0.xyz, tri.v2.xyz - tri.v0.xyz);
}

// Whether a ray along `ray_dir` sees the black back of a one-sided triangle.
bool hits_back_of_one_sided(uint triangle_index, vec3 ray_dir) {
    Material mat = load_material(load_triangle_shading(triangle_index).material);
    return dot(triangle_normal(triangle_index), ray_dir) >= 0.0
        && (mat.flags & MATERIAL_DOUBLE_SIDED) == 0u;
}

// The normal map's shading normal (glTF §3.9.3): the tangent-space texel, its xy
// scaled by normalTexture.scale, in the frame of the interpolated tangent (w: the
// bitangent's sign) orthonormalized against the interpolated normal `n`. Kept above
// the geometric surface `ng` (both of the triangle's front side).
vec3 normal_mapped(Material mat, uint tri, float b1, float b2, vec3 n, vec3 ng) {
    TriangleUvs t = load_triangle_uvs(tri);
    float b0 = 1.0 - b1 - b2;
    vec4 tangent = t.t0 * b0 + t.t1 * b1 + t.t2 * b2;
    vec3 tv = tangent.xyz - n * dot(n, tangent.xyz);
    float len = length(tv);
    if (!(len > 0.0)) {
        return n;  // no usable tangent: the interpolated normal
    }
    tv /= len;
    vec3 bv = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, tv);
    vec3 texel = sample_texture_ref(mat.normal_texture, tri, b1, b2).xyz * 2.0 - 1.0;
    texel.xy *= mat.normal_scale;
    vec3 m = texel.x * tv + texel.y * bv + texel.z * n;
    float m_len = length(m);
    if (!(m_len > 0.0)) {
        return n;
    }
    m /= m_len;
    float c = dot(m, ng);
    if (c < 1e-3) {
        m = normalize(m + ng * (1e-3 - c));  // a texel below the surface: onto its horizon
    }
    return m;
}

Surface surface_at(TriangleHit h, vec3 ray_dir) {
    Triangle tri = load_triangle(h.triangle);
    TriangleShading sh = load_triangle_shading(h.triangle);
    Material mat = load_material(sh.material);
    Surface s;
    float b0 = 1.0 - h.b1 - h.b2;
    s.position = tri.v0.xyz * b0 + tri.v1.xyz * h.b1 + tri.v2.xyz * h.b2;
    vec3 ng = normalize(cross(tri.v1.xyz - tri.v0.xyz, tri.v2.xyz - tri.v0.xyz));
    vec3 ns = sh.n0 * b0 + sh.n1 * h.b1 + sh.n2 * h.b2;
    float ns_len = length(ns);
    ns = ns_len > 0.0 ? ns / ns_len : ng;
    if (HAS_NORMAL_MAPS && mat.normal_texture >= 0) {
        ns = normal_mapped(mat, h.triangle, h.b1, h.b2, ns, ng);
    }
    s.back_of_one_sided = false;
    s.thin_walled = true;
    s.entering = true;
#ifdef TRACKS_MEDIA
    if (HAS_TRANSMISSION && (mat.flags & MATERIAL_VOLUME) != 0u) {
        s.thin_walled = false;
        s.entering = dot(ng, ray_dir) < 0.0;  // ng as wound: closed meshes wind outward
    }
#endif
    if (dot(ng, ray_dir) >= 0.0) {
        if ((mat.flags & MATERIAL_DOUBLE_SIDED) == 0u) {
            s.back_of_one_sided = true;
        } else {
            ng = -ng;
        }
    }
    if (dot(ns, ng) < 0.0) {
        ns = -ns;
    }
    s.geometric_normal = ng;
    s.shading_normal = ns;
    s.material = sh.material;
    // Interpolated so that a uniform colour is exact (white leaves the base colour bit
    // for bit).
    s.albedo = mat.base_color * (sh.c0 + h.b1 * (sh.c1 - sh.c0) + h.b2 * (sh.c2 - sh.c0));
    s.metallic = mat.metallic;
    s.roughness = mat.roughness;
    s.specular = 0.0;
    s.specular_color = vec3(1.0);
    s.ior = 1.5;
    s.transmission = 0.0;
    if (HAS_SPECULAR || HAS_TRANSMISSION) {
        s.specular = mat.specular;
        s.specular_color = mat.specular_color;
        s.ior = mat.ior;
        s.transmission = mat.transmission;
    }
    s.emission = mat.emission;
    if (HAS_TEXTURES) {
        // glTF §3.9.2: textures multiply their factors (base colour and emissive are
        // sRGB, decoded by the sampler; roughness in G, metalness in B, linear).
        if (mat.base_color_texture >= 0) {
            s.albedo *= sample_texture_ref(mat.base_color_texture, h.triangle, h.b1, h.b2).rgb;
        }
        if (mat.metallic_roughness_texture >= 0) {
            vec4 mr = sample_texture_ref(mat.metallic_roughness_texture, h.triangle, h.b1, h.b2);
            s.roughness *= mr.g;
            s.metallic *= mr.b;
        }
        if (mat.emissive_texture >= 0 && any(greaterThan(mat.emission, vec3(0.0)))) {
            s.emission *= sample_texture_ref(mat.emissive_texture, h.triangle, h.b1, h.b2).rgb;
        }
    }
    s.light_pdf_area = sh.light_pdf_area;
    s.source_index = sh.source_index;
    return s;
}

#endif
