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
// CwBvhNode (obvhs, 80 bytes) read as five uvec4, and the 48-byte triangles. Every
// kernel reads them through bvh_node_word / bvh_node_count / load_triangle. Built with
// SCENE_TEXEL_BUFFERS (the "_texel" SPIR-V, src/render/kernels.rs scene_kernel) they
// are uniform texel buffers: llvmpipe gathers a texel fetch for its 8 lanes, where it
// loads a storage buffer lane by lane (PR 25% faster, docs/results/lavapipe/cpu-peer).
#ifdef SCENE_TEXEL_BUFFERS
layout(set = 0, binding = BINDING_BVH_NODES) uniform usamplerBuffer bvh_node_texels;
layout(set = 0, binding = BINDING_TRIANGLES) uniform usamplerBuffer triangle_texels;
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
#else
layout(scalar, set = 0, binding = BINDING_BVH_NODES) readonly buffer BvhNodes { uvec4 bvh_nodes[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLES) readonly buffer Triangles { Triangle triangles[]; };
uvec4 bvh_node_word(uint i) { return bvh_nodes[i]; }
uint bvh_node_count() { return uint(bvh_nodes.length()) / 5u; }
Triangle load_triangle(uint i) { return triangles[i]; }
#endif
layout(scalar, set = 0, binding = BINDING_TRIANGLE_SHADING) readonly buffer TriangleShadings { TriangleShading triangle_shading[]; };
layout(scalar, set = 0, binding = BINDING_MATERIALS) readonly buffer Materials { Material materials[]; };
layout(scalar, set = 0, binding = BINDING_LIGHTS) readonly buffer Lights { Light lights[]; };
// Textures (read only under HAS_TEXTURES / HAS_NORMAL_MAPS / HAS_ALPHA; a scene without
// them binds one-element stand-ins).
layout(scalar, set = 0, binding = BINDING_TEXTURE_REFS) readonly buffer TextureRefs { TextureRef texture_refs[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLE_UVS) readonly buffer TriangleUvsBuffer { TriangleUvs triangle_uvs[]; };
// Every texel of every texture, RGBA8 packed little-endian (R in the low byte).
layout(scalar, set = 0, binding = BINDING_TEXTURES) readonly buffer Texels { uint texels[]; };

#include "textures.glsl"

#endif
