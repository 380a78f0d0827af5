// Scene buffers shared by every kernel that traces rays.
#ifndef SCENE_GLSL
#define SCENE_GLSL

#include "layout.glsl"

layout(scalar, set = 0, binding = BINDING_FRAME) readonly buffer FrameBuffer { FrameParams frame; };
// CwBvhNode (obvhs, 80 bytes) read as five uvec4.
layout(scalar, set = 0, binding = BINDING_BVH_NODES) readonly buffer BvhNodes { uvec4 bvh_nodes[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLES) readonly buffer Triangles { Triangle triangles[]; };
layout(scalar, set = 0, binding = BINDING_TRIANGLE_SHADING) readonly buffer TriangleShadings { TriangleShading triangle_shading[]; };
layout(scalar, set = 0, binding = BINDING_MATERIALS) readonly buffer Materials { Material materials[]; };
layout(scalar, set = 0, binding = BINDING_LIGHTS) readonly buffer Lights { Light lights[]; };

#endif
