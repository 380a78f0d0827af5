// Scene buffers shared by every kernel that traces rays.
#ifndef SCENE_GLSL
#define SCENE_GLSL

#include "layout.glsl"

// The scene's shading features (src/render/shared.rs scene_feature): the host specializes
// every scene kernel to what the scene uses, so `if (HAS_X)` code of an unused feature
// is compiled away. Left at its default, every feature is on.
layout(constant_id = SPEC_SCENE_FEATURES) const uint SCENE_FEATURES = 0xffffffffu;
const bool HAS_TEXTURES = (SCENE_FEATURES & FEATURE_TEXTURES) != 0u;
const bool HAS_NORMAL_MAPS = (SCENE_FEATURES & FEATURE_NORMAL_MAPS) != 0u;
const bool HAS_SPECULAR = (SCENE_FEATURES & FEATURE_SPECULAR) != 0u;
const bool HAS_ALPHA = (SCENE_FEATURES & FEATURE_ALPHA) != 0u;
const bool HAS_PUNCTUAL_LIGHTS = (SCENE_FEATURES & FEATURE_PUNCTUAL_LIGHTS) != 0u;
const bool HAS_TRANSMISSION = (SCENE_FEATURES & FEATURE_TRANSMISSION) != 0u;
const bool HAS_ENVIRONMENT = (SCENE_FEATURES & FEATURE_ENVIRONMENT) != 0u;

// A uniform block (src/gpu/resources.rs uniform_block): every invocation reads it alike.
layout(scalar, set = 0, binding = BINDING_FRAME) uniform FrameBuffer { FrameParams frame; };
// The scene arrays every trace reads (BVH nodes, triangles, shading, materials, lights,
// textures), through accessors: bvh_node_word (a CwBvhNode of obvhs is five uvec4),
// bvh_node_count, load_triangle, load_triangle_shading, load_material, load_light,
// load_texture_ref, load_triangle_uvs, texel_word. Built with
// SCENE_TEXEL_BUFFERS (the "_texel" SPIR-V, src/render/kernels.rs scene_kernel) they
// are uniform texel buffers of uvec4: llvmpipe gathers a texel fetch for its 8 lanes,
// where it loads a storage buffer lane by lane (docs/results/lavapipe/cpu-peer). Each
// record is a whole number of texels (layout.rs pads them); the decoders read its
// words in layout.glsl's order, and tests/gpu_layout.rs checks both builds' accessors.
#ifdef SCENE_TEXEL_BUFFERS
layout(set = 0, binding = BINDING_BVH_NODES) uniform usamplerBuffer bvh_node_texels;
layout(set = 0, binding = BINDING_TRIANGLES) uniform usamplerBuffer triangle_texels;
layout(set = 0, binding = BINDING_TRIANGLE_SHADING) uniform usamplerBuffer triangle_shading_texels;
layout(set = 0, binding = BINDING_MATERIALS) uniform usamplerBuffer material_texels;
layout(set = 0, binding = BINDING_LIGHTS) uniform usamplerBuffer light_texels;
uvec4 bvh_node_word(uint i) { return texelFetch(bvh_node_texels, int(i)); }
// Whole nodes only: an empty BVH is bound as one zero texel (create_buffer's minimum).
uint bvh_node_count() { return uint(textureSize(bvh_node_texels)) / 5u; }
Triangle load_triangle(uint i) {
    Triangle t;
    t.v0 = uintBitsToFloat(texelFetch(triangle_texels, int(3u * i)));
    t.v1 = uintBitsToFloat(texelFetch(triangle_texels, int(3u * i + 1u)));
    t.v2 = uintBitsToFloat(texelFetch(triangle_texels, int(3u * i + 2u)));
    return t;
}
// Word k (a constant) of record i, `texels` texels long, of `buf`. Repeated fetches of
// one texel are one fetch after common-subexpression elimination.
#define RECORD_WORD(buf, texels, i, k) texelFetch(buf, int((i) * (texels) + (k) / 4u))[(k) % 4u]
#define RECORD_FLOAT(buf, texels, i, k) uintBitsToFloat(RECORD_WORD(buf, texels, i, k))
#define RECORD_VEC3(buf, texels, i, k) \
    vec3(RECORD_FLOAT(buf, texels, i, k), RECORD_FLOAT(buf, texels, i, k + 1u), RECORD_FLOAT(buf, texels, i, k + 2u))
TriangleShading load_triangle_shading(uint i) {
    TriangleShading s;
    s.n0 = RECORD_VEC3(triangle_shading_texels, 6u, i, 0u);
    s.n1 = RECORD_VEC3(triangle_shading_texels, 6u, i, 3u);
    s.n2 = RECORD_VEC3(triangle_shading_texels, 6u, i, 6u);
    s.material = RECORD_WORD(triangle_shading_texels, 6u, i, 9u);
    s.light_pdf_area = RECORD_FLOAT(triangle_shading_texels, 6u, i, 10u);
    s.source_index = RECORD_WORD(triangle_shading_texels, 6u, i, 11u);
    s.c0 = RECORD_VEC3(triangle_shading_texels, 6u, i, 12u);
    s.c1 = RECORD_VEC3(triangle_shading_texels, 6u, i, 15u);
    s.c2 = RECORD_VEC3(triangle_shading_texels, 6u, i, 18u);
    for (uint k = 0u; k < 3u; k++) {
        s._pad[k] = RECORD_WORD(triangle_shading_texels, 6u, i, 21u + k);
    }
    return s;
}
Material load_material(uint i) {
    Material m;
    m.base_color = RECORD_VEC3(material_texels, 7u, i, 0u);
    m.alpha = RECORD_FLOAT(material_texels, 7u, i, 3u);
    m.emission = RECORD_VEC3(material_texels, 7u, i, 4u);
    m.metallic = RECORD_FLOAT(material_texels, 7u, i, 7u);
    m.specular_color = RECORD_VEC3(material_texels, 7u, i, 8u);
    m.roughness = RECORD_FLOAT(material_texels, 7u, i, 11u);
    m.ior = RECORD_FLOAT(material_texels, 7u, i, 12u);
    m.specular = RECORD_FLOAT(material_texels, 7u, i, 13u);
    m.transmission = RECORD_FLOAT(material_texels, 7u, i, 14u);
    m.alpha_cutoff = RECORD_FLOAT(material_texels, 7u, i, 15u);
    m.normal_scale = RECORD_FLOAT(material_texels, 7u, i, 16u);
    m.flags = RECORD_WORD(material_texels, 7u, i, 17u);
    m.base_color_texture = int(RECORD_WORD(material_texels, 7u, i, 18u));
    m.metallic_roughness_texture = int(RECORD_WORD(material_texels, 7u, i, 19u));
    m.normal_texture = int(RECORD_WORD(material_texels, 7u, i, 20u));
    m.emissive_texture = int(RECORD_WORD(material_texels, 7u, i, 21u));
    m.reflectance = RECORD_FLOAT(material_texels, 7u, i, 22u);
    m.absorption = RECORD_VEC3(material_texels, 7u, i, 23u);
    m._pad[0] = RECORD_WORD(material_texels, 7u, i, 26u);
    m._pad[1] = RECORD_WORD(material_texels, 7u, i, 27u);
    return m;
}
Light load_light(uint i) {
    Light l;
    l.kind = RECORD_WORD(light_texels, 2u, i, 0u);
    l.index = RECORD_WORD(light_texels, 2u, i, 1u);
    l.cdf = RECORD_FLOAT(light_texels, 2u, i, 2u);
    l.pick_probability = RECORD_FLOAT(light_texels, 2u, i, 3u);
    l.area = RECORD_FLOAT(light_texels, 2u, i, 4u);
    for (uint k = 0u; k < 3u; k++) {
        l._pad[k] = RECORD_WORD(light_texels, 2u, i, 5u + k);
    }
    return l;
}
// Textures (read only under HAS_TEXTURES / HAS_NORMAL_MAPS / HAS_ALPHA; a scene without
// them binds one-element stand-ins): texture records, per-triangle UVs, and every texel
// of every texture as RGBA8 packed little-endian in a word (R in the low byte).
layout(set = 0, binding = BINDING_TEXTURE_REFS) uniform usamplerBuffer texture_ref_texels;
layout(set = 0, binding = BINDING_TRIANGLE_UVS) uniform usamplerBuffer triangle_uvs_texels;
layout(set = 0, binding = BINDING_TEXTURES) uniform usamplerBuffer texture_texels;
TextureRef load_texture_ref(uint i) {
    TextureRef r;
    r.texel_offset = RECORD_WORD(texture_ref_texels, 3u, i, 0u);
    r.width = RECORD_WORD(texture_ref_texels, 3u, i, 1u);
    r.height = RECORD_WORD(texture_ref_texels, 3u, i, 2u);
    r.flags = RECORD_WORD(texture_ref_texels, 3u, i, 3u);
    r.texcoord = RECORD_WORD(texture_ref_texels, 3u, i, 4u);
    r.m0 = vec2(RECORD_FLOAT(texture_ref_texels, 3u, i, 5u), RECORD_FLOAT(texture_ref_texels, 3u, i, 6u));
    r.m1 = vec2(RECORD_FLOAT(texture_ref_texels, 3u, i, 7u), RECORD_FLOAT(texture_ref_texels, 3u, i, 8u));
    r.offset = vec2(RECORD_FLOAT(texture_ref_texels, 3u, i, 9u), RECORD_FLOAT(texture_ref_texels, 3u, i, 10u));
    r._pad = RECORD_WORD(texture_ref_texels, 3u, i, 11u);
    return r;
}
TriangleUvs load_triangle_uvs(uint i) {
    TriangleUvs t;
    for (uint k = 0u; k < 3u; k++) {
        t.uv0[k] = vec2(RECORD_FLOAT(triangle_uvs_texels, 7u, i, 2u * k), RECORD_FLOAT(triangle_uvs_texels, 7u, i, 2u * k + 1u));
        t.uv1[k] = vec2(RECORD_FLOAT(triangle_uvs_texels, 7u, i, 6u + 2u * k), RECORD_FLOAT(triangle_uvs_texels, 7u, i, 7u + 2u * k));
    }
    t.t0 = uintBitsToFloat(texelFetch(triangle_uvs_texels, int(i * 7u + 3u)));
    t.t1 = uintBitsToFloat(texelFetch(triangle_uvs_texels, int(i * 7u + 4u)));
    t.t2 = uintBitsToFloat(texelFetch(triangle_uvs_texels, int(i * 7u + 5u)));
    t.alpha = RECORD_VEC3(triangle_uvs_texels, 7u, i, 24u);
    t._pad = RECORD_WORD(triangle_uvs_texels, 7u, i, 27u);
    return t;
}
// Word i of the texels (the host pads them to whole texels).
uint texel_word(uint i) { return texelFetch(texture_texels, int(i / 4u))[i % 4u]; }
#else
layout(scalar, set = 0, binding = BINDING_BVH_NODES) readonly buffer BvhNodes { uvec4 bvh_nodes[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLES) readonly buffer Triangles { Triangle triangles[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLE_SHADING) readonly buffer TriangleShadings { TriangleShading triangle_shading[]; };
layout(scalar, set = 0, binding = BINDING_MATERIALS) readonly buffer Materials { Material materials[]; };
layout(scalar, set = 0, binding = BINDING_LIGHTS) readonly buffer Lights { Light lights[]; };
uvec4 bvh_node_word(uint i) { return bvh_nodes[i]; }
uint bvh_node_count() { return uint(bvh_nodes.length()) / 5u; }
Triangle load_triangle(uint i) { return triangles[i]; }
TriangleShading load_triangle_shading(uint i) { return triangle_shading[i]; }
Material load_material(uint i) { return materials[i]; }
Light load_light(uint i) { return lights[i]; }
// Textures (read only under HAS_TEXTURES / HAS_NORMAL_MAPS / HAS_ALPHA; a scene without
// them binds one-element stand-ins).
layout(scalar, set = 0, binding = BINDING_TEXTURE_REFS) readonly buffer TextureRefs { TextureRef texture_refs[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLE_UVS) readonly buffer TriangleUvsBuffer { TriangleUvs triangle_uvs[]; };
// Every texel of every texture, RGBA8 packed little-endian (R in the low byte).
layout(scalar, set = 0, binding = BINDING_TEXTURES) readonly buffer Texels { uint texels[]; };
TextureRef load_texture_ref(uint i) { return texture_refs[i]; }
TriangleUvs load_triangle_uvs(uint i) { return triangle_uvs[i]; }
uint texel_word(uint i) { return texels[i]; }
#endif

#include "textures.glsl"

#endif
