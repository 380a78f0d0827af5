// Host-GPU structs, mirrored field for field from src/render/layout.rs (the source of
// truth). Buffers holding them use layout(scalar): a vec3 is 12 bytes, no padding.
#ifndef LAYOUT_GLSL
#define LAYOUT_GLSL

#extension GL_EXT_scalar_block_layout : require

struct FrameParams {
    vec3 camera_origin;
    vec3 camera_forward;
    vec3 camera_right;
    vec3 camera_up;
    float lens_radius;
    float focus_distance;
    float scene_scale;
    uint width;
    uint height;
    uint max_depth;
    uint light_count;
    uint seed;
    uint flags;
    uint lanes_per_pass;
    uint projection;
};

struct DispatchParams {
    uint lane_offset;
    uint lane_count;
    uint bounce_base;
    uint bounce_count;
    uint flags;
    uint pixel_offset;
    uint pixel_count;
    uint sample_base;
    uint sample_count;
    uint rays_per_lane;
};

// A vertex is a vec4 (w unused, 0) so that each is one aligned 16-byte load in
// traversal's triangle tests (48-byte records, as Ylitie et al. 2017 use): 3-6% more
// rays/s on an H100 than 36-byte ones (docs/results/gpu/h100-wave3).
struct Triangle {
    vec4 v0;
    vec4 v1;
    vec4 v2;
};

struct TriangleShading {
    vec3 n0;
    vec3 n1;
    vec3 n2;
    uint material;
    float light_pdf_area;
    uint source_index;
    vec3 c0;
    vec3 c1;
    vec3 c2;
    uint _pad[3];
};

struct Material {
    vec3 base_color;
    float alpha;
    vec3 emission;
    float metallic;
    vec3 specular_color;
    float roughness;
    float ior;
    float specular;
    float transmission;
    float alpha_cutoff;
    float normal_scale;
    uint flags;
    int base_color_texture;
    int metallic_roughness_texture;
    int normal_texture;
    int emissive_texture;
    float reflectance;
    vec3 absorption;
    uint _pad[2];
};

struct TextureRef {
    uint texel_offset;
    uint width;
    uint height;
    uint flags;
    uint texcoord;
    vec2 m0;
    vec2 m1;
    vec2 offset;
    uint _pad;
};

struct TriangleUvs {
    vec2 uv0[3];
    vec2 uv1[3];
    vec4 t0;
    vec4 t1;
    vec4 t2;
    vec3 alpha;
    uint _pad;
};

struct Light {
    uint kind;
    uint index;
    float cdf;
    float pick_probability;
    float area;
    uint _pad[3];
};

struct PunctualLight {
    vec3 position;
    uint kind;
    vec3 direction;
    float inv_range;
    vec3 intensity;
    float cone_scale;
    float cone_offset;
    uint _pad[3];
};

struct EnvironmentParams {
    vec3 radiance;
    uint kind;
    uint width;
    uint height;
    float pick_probability;
    uint _pad;
};

struct PathState {
    vec3 ray_origin;
    vec3 ray_direction;
    vec3 throughput;
    vec3 path_radiance;
    vec3 lane_radiance;
    vec3 primary_origin;
    vec3 primary_direction;
    float primary_t;
    float primary_u;
    float primary_v;
    uint primary_triangle;
    float bsdf_pdf;
    uint rng;
    uint depth;
    uint paths_completed;
    uint segments_completed;
    uint restarts;
    uint flags;
    uint job;
};

struct SampleResult {
    vec3 radiance_sum;
    uint paths;
};

struct Counters {
    uint camera_rays;
    uint extension_rays;
    uint shadow_rays;
    uint paths_completed;
    uint path_segments;
    uint restarts;
    uint nonfinite_paths;
    uint light_paths;
};

struct BounceCounters {
    uint active_lanes;
    uint total_lanes;
    uint active_subgroups;
};

struct Ray {
    vec3 origin;
    float tmin;
    vec3 direction;
    float tmax;
};

struct Hit {
    float t;
    uint triangle;
    vec3 normal;
    vec3 albedo;
};

struct TriangleHit {
    float t;
    uint triangle;  // BVH order; 0xffffffff on a miss
    float b1;       // barycentric weight of v1
    float b2;       // barycentric weight of v2
};

struct ShadowRay {
    vec3 origin;
    float tmax;
    vec3 direction;
    uint slot;
    vec3 contribution;
};

struct FilmPixel {
    dvec3 radiance_sum;
    double paths;
};

struct FilterGuide {
    vec3 normal;
    float depth;
    vec3 albedo;
    uint guide_class;
};

struct FilterDispatchParams {
    uint width;
    uint height;
    uint radius;
    uint tiles_x;
    uint tile_offset;
    float k_spatial;
    float k_normal;
    float k_depth;
    float k_albedo;
    float k_color;
    uint mixed_radius;
    float k_spatial_mixed;
};

struct BsdfProbeParams {
    vec3 base_color;
    float metallic;
    vec3 specular_color;
    float roughness;
    vec3 normal;
    float ior;
    vec3 wo;
    float specular;
    float transmission;
    uint mode;
    uint count;
    uint seed;
    uint volume;
    uint _pad[3];
};

struct SubpathState {
    vec3 ray_origin;
    vec3 ray_direction;
    vec3 throughput;
    vec3 radiance;
    float d_vcm;
    float d_vc;
    uint rng;
    uint depth;
    uint job;
    uint flags;
    uint paths_completed;
    uint segments_completed;
    uint restarts;
};

struct LightVertex {
    vec3 position;
    uint triangle;
    vec3 arrival;
    float b1;
    vec3 throughput;
    float b2;
    float d_vcm;
    float d_vc;
    uint path_vertices;
    uint _pad;
};

struct BdptParams {
    uint vertex_stride;
    uint strategy_s;
    uint strategy_t;
    uint path_length;
    uint flags;
    uint record_base;
    uint record_slots;
    uint _pad0;
};

struct SplatPixel {
    uint fraction[3];
    uint whole[3];
};

#endif
