// Texture lookups of glTF materials (spec §3.9.2-3.9.6) and the alpha test of
// traversal (§3.9.5 alphaMode). Included by scene.glsl after the scene bindings.
//
// Texels come from the scene's texel array (scene.glsl texel_word) and are filtered
// here, as a sampler would: the wrap modes of glTF samplers (§3.8.4: repeat, mirrored
// repeat, clamp to edge), sRGB decoded to linear before filtering, bilinear between
// texel centres or nearest (magFilter). Level of detail: a compute shader has no derivatives, and every lookup
// reads the full-resolution texture. The pixel filter's jittered samples integrate the
// texture over each pixel, so this converges to the glTF surface's exact pixel mean; a
// mip level from a ray cone would blur it (a bias) to save bandwidth and early noise.
// Hence no mip chain is built and minFilter is not used (README, "Textures").
#ifndef TEXTURES_GLSL
#define TEXTURES_GLSL

// Texel index i of a row of n texels under wrap mode `mode` (as Vulkan addresses).
int wrap_texel(int i, int n, uint mode) {
    if (mode == TEXTURE_WRAP_CLAMP) {
        return clamp(i, 0, n - 1);
    }
    if (mode == TEXTURE_WRAP_MIRRORED_REPEAT) {
        int t = i - (2 * n) * int(floor(float(i) / float(2 * n)));
        t = clamp(t, 0, 2 * n - 1);
        return t >= n ? 2 * n - 1 - t : t;
    }
    int t = i - n * int(floor(float(i) / float(n)));
    return clamp(t, 0, n - 1);
}

float srgb_to_linear(float c) {
    return c <= 0.04045 ? c * (1.0 / 12.92) : pow((c + 0.055) * (1.0 / 1.055), 2.4);
}

// Texel (x, y) of `r` (wrapped), linear RGBA.
vec4 fetch_texel(TextureRef r, int x, int y) {
    int w = int(r.width);
    int h = int(r.height);
    int xi = wrap_texel(x, w, (r.flags >> TEXTURE_WRAP_S_SHIFT) & 3u);
    int yi = wrap_texel(y, h, (r.flags >> TEXTURE_WRAP_T_SHIFT) & 3u);
    vec4 c = unpackUnorm4x8(texel_word(r.texel_offset + uint(yi) * r.width + uint(xi)));
    if ((r.flags & TEXTURE_SRGB) != 0u) {
        c.rgb = vec3(srgb_to_linear(c.r), srgb_to_linear(c.g), srgb_to_linear(c.b));
    }
    return c;
}

// The texture `r` at `uv` (glTF: (0, 0) is the first texel of the first row).
vec4 sample_texture(TextureRef r, vec2 uv) {
    vec2 p = uv * vec2(float(r.width), float(r.height));
    if (any(isnan(p)) || any(isinf(p))) {
        return vec4(1.0);
    }
    p = clamp(p, vec2(-1e8), vec2(1e8));  // keeps the integer texel indices in range
    if ((r.flags & TEXTURE_NEAREST) != 0u) {
        return fetch_texel(r, int(floor(p.x)), int(floor(p.y)));
    }
    p -= 0.5;
    vec2 f = p - floor(p);
    int x = int(floor(p.x));
    int y = int(floor(p.y));
    vec4 top = mix(fetch_texel(r, x, y), fetch_texel(r, x + 1, y), f.x);
    vec4 bottom = mix(fetch_texel(r, x, y + 1), fetch_texel(r, x + 1, y + 1), f.x);
    return mix(top, bottom, f.y);
}

// TEXCOORD_n (n = ref.texcoord) at barycentrics (b1, b2) of `tri`, mapped by the
// reference's KHR_texture_transform.
vec2 texture_uv(TextureRef r, uint tri, float b1, float b2) {
    TriangleUvs t = load_triangle_uvs(tri);
    float b0 = 1.0 - b1 - b2;
    vec2 uv = r.texcoord == 0u ? t.uv0[0] * b0 + t.uv0[1] * b1 + t.uv0[2] * b2
                               : t.uv1[0] * b0 + t.uv1[1] * b1 + t.uv1[2] * b2;
    return uv.x * r.m0 + uv.y * r.m1 + r.offset;
}

// TEXTURE_REFS entry `ref` at the point (b1, b2) of BVH triangle `tri`: linear RGBA.
vec4 sample_texture_ref(int ref, uint tri, float b1, float b2) {
    TextureRef r = load_texture_ref(ref);
    return sample_texture(r, texture_uv(r, tri, b1, b2));
}

// glTF alpha: baseColorFactor.a x the base colour texture's alpha x COLOR_0 alpha.
float surface_alpha(Material mat, uint tri, float b1, float b2) {
    vec3 va = load_triangle_uvs(tri).alpha;
    float a = mat.alpha * (va.x + b1 * (va.y - va.x) + b2 * (va.z - va.x));
    if (HAS_TEXTURES && mat.base_color_texture >= 0) {
        a *= sample_texture_ref(mat.base_color_texture, tri, b1, b2).a;
    }
    return a;
}

// A uniform number in [0, 1) from a ray and a triangle (a PCG-style integer hash): the
// same ray always decides the same way at the same triangle, and distinct rays decide
// independently, so stochastic transparency is deterministic and unbiased.
float alpha_hash(vec3 origin, vec3 direction, uint tri) {
    uvec3 o = floatBitsToUint(origin);
    uvec3 d = floatBitsToUint(direction);
    uint h = tri * 747796405u + 2891336453u;
    uint words[6] = uint[6](o.x, o.y, o.z, d.x, d.y, d.z);
    for (int i = 0; i < 6; i++) {
        h ^= words[i] + 0x9e3779b9u + (h << 6u) + (h >> 2u);
        h = h * 747796405u + 2891336453u;
        h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
        h ^= h >> 22u;
    }
    return float(h >> 8u) * (1.0 / 16777216.0);
}

// Whether a ray passes through BVH triangle `tri` at (b1, b2): MASK cuts out where
// alpha < alphaCutoff; BLEND lets the ray through with probability 1 - alpha
// (stochastic transparency). Opaque materials never pass.
bool alpha_passes(uint tri, float b1, float b2, vec3 origin, vec3 direction) {
    Material mat = load_material(load_triangle_shading(tri).material);
    if ((mat.flags & (MATERIAL_ALPHA_MASK | MATERIAL_ALPHA_BLEND)) == 0u) {
        return false;
    }
    float a = surface_alpha(mat, tri, b1, b2);
    if ((mat.flags & MATERIAL_ALPHA_MASK) != 0u) {
        return a < mat.alpha_cutoff;
    }
    return alpha_hash(origin, direction, tri) >= a;
}

#endif
