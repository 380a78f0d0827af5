// Layout probe: reads every field of every host-GPU struct from PROBE_IN (filled by the
// host with a distinct sentinel per 32-bit word) and writes the words out in
// declaration order. Any offset that differs from src/render/layout.rs shows up as a
// wrong or missing sentinel (tests/gpu_layout.rs).
#version 460
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
// Built with SCENE_PROBE (kernel "scene_probe", and "scene_probe_texel" with texel reads)
// it writes record 1 of each scene array that scene.glsl's accessors read instead, so
// both builds' accessors are checked against layout.rs.
#ifdef SCENE_PROBE
#include "lights.glsl"
#else
#include "layout.glsl"
#endif

layout(local_size_x = 1) in;
#ifndef SCENE_PROBE
layout(scalar, set = 0, binding = BINDING_PROBE_IN) readonly buffer ProbeIn {
    FilmPixel film;
    FrameParams frame;
    DispatchParams dispatch;
    Triangle triangle;
    TriangleShading shading;
    Material material;
    TextureRef texture_ref;
    TriangleUvs uvs;
    Light light;
    PunctualLight punctual;
    EnvironmentParams environment;
    PathState state;
    SampleResult lane;
    Counters counters;
    BounceCounters bounce;
    Ray ray;
    Hit hit;
    FilterGuide guide;
    FilterDispatchParams filter_dispatch;
    BsdfProbeParams bsdf_probe;
    SubpathState subpath;
    LightVertex light_vertex;
    BdptParams bdpt;
    SplatPixel splat;
    TriangleHit triangle_hit;
    ShadowRay shadow_ray;
} probe;
#endif
layout(scalar, set = 0, binding = BINDING_PROBE_OUT) writeonly buffer ProbeOut { uint words[]; };

uint k = 0u;
void U(uint x) { words[k++] = x; }
void F(float x) { U(floatBitsToUint(x)); }
void V(vec3 v) { F(v.x); F(v.y); F(v.z); }
void V4(vec4 v) { V(v.xyz); F(v.w); }
void D(double d) { uvec2 w = unpackDouble2x32(d); U(w.x); U(w.y); }

void triangle_words(Triangle t) { V4(t.v0); V4(t.v1); V4(t.v2); }

void shading_words(TriangleShading s) {
    V(s.n0); V(s.n1); V(s.n2);
    U(s.material); F(s.light_pdf_area); U(s.source_index);
    V(s.c0); V(s.c1); V(s.c2);
    U(s._pad[0]); U(s._pad[1]); U(s._pad[2]);
}

void material_words(Material m) {
    V(m.base_color); F(m.alpha); V(m.emission); F(m.metallic);
    V(m.specular_color); F(m.roughness); F(m.ior); F(m.specular);
    F(m.transmission); F(m.alpha_cutoff); F(m.normal_scale); U(m.flags);
    U(uint(m.base_color_texture)); U(uint(m.metallic_roughness_texture));
    U(uint(m.normal_texture)); U(uint(m.emissive_texture));
    F(m.reflectance); V(m.absorption);
    U(m._pad[0]); U(m._pad[1]);
}

void texture_ref_words(TextureRef r) {
    U(r.texel_offset); U(r.width); U(r.height); U(r.flags); U(r.texcoord);
    F(r.m0.x); F(r.m0.y); F(r.m1.x); F(r.m1.y); F(r.offset.x); F(r.offset.y);
    U(r._pad);
}

void triangle_uvs_words(TriangleUvs t) {
    for (int i = 0; i < 3; i++) { F(t.uv0[i].x); F(t.uv0[i].y); }
    for (int i = 0; i < 3; i++) { F(t.uv1[i].x); F(t.uv1[i].y); }
    V4(t.t0); V4(t.t1); V4(t.t2);
    V(t.alpha); U(t._pad);
}

void punctual_words(PunctualLight p) {
    V(p.position); U(p.kind); V(p.direction); F(p.inv_range);
    V(p.intensity); F(p.cone_scale); F(p.cone_offset);
    U(p._pad[0]); U(p._pad[1]); U(p._pad[2]);
}

void environment_words(EnvironmentParams e) {
    V(e.radiance); U(e.kind); U(e.width); U(e.height); F(e.pick_probability); U(e._pad);
}

void light_words(Light l) {
    U(l.kind); U(l.index); F(l.cdf); F(l.pick_probability); F(l.area);
    U(l._pad[0]); U(l._pad[1]); U(l._pad[2]);
}

#ifdef SCENE_PROBE
void main() {
    for (uint w = 0u; w < 5u; w++) {
        uvec4 q = bvh_node_word(5u + w);
        U(q.x); U(q.y); U(q.z); U(q.w);
    }
    triangle_words(load_triangle(1u));
    shading_words(load_triangle_shading(1u));
    material_words(load_material(1u));
    light_words(load_light(1u));
    texture_ref_words(load_texture_ref(1u));
    triangle_uvs_words(load_triangle_uvs(1u));
    // Texture words 4 to 7: record 1 of an array of 16-byte records.
    for (uint w = 4u; w < 8u; w++) {
        U(texel_word(w));
    }
    punctual_words(load_punctual_light(1u));
    V(environment_map_radiance(1u));
    // The tables: EnvironmentParams (words 0 to 7), then CDF words 8 to 11.
    environment_words(load_environment());
    for (uint i = 0u; i < 4u; i++) {
        F(environment_cdf_at(i));
    }
}
#else
void main() {
    D(probe.film.radiance_sum.x); D(probe.film.radiance_sum.y); D(probe.film.radiance_sum.z); D(probe.film.paths);

    V(probe.frame.camera_origin); V(probe.frame.camera_forward); V(probe.frame.camera_right); V(probe.frame.camera_up);
    F(probe.frame.lens_radius); F(probe.frame.focus_distance); F(probe.frame.scene_scale);
    U(probe.frame.width); U(probe.frame.height); U(probe.frame.max_depth); U(probe.frame.light_count);
    U(probe.frame.seed); U(probe.frame.flags); U(probe.frame.lanes_per_pass); U(probe.frame.projection);

    U(probe.dispatch.lane_offset); U(probe.dispatch.lane_count); U(probe.dispatch.bounce_base);
    U(probe.dispatch.bounce_count); U(probe.dispatch.flags); U(probe.dispatch.pixel_offset);
    U(probe.dispatch.pixel_count); U(probe.dispatch.sample_base); U(probe.dispatch.sample_count);
    U(probe.dispatch.rays_per_lane);

    triangle_words(probe.triangle);

    shading_words(probe.shading);

    material_words(probe.material);

    texture_ref_words(probe.texture_ref);

    triangle_uvs_words(probe.uvs);

    light_words(probe.light);

    punctual_words(probe.punctual);

    environment_words(probe.environment);

    V(probe.state.ray_origin); V(probe.state.ray_direction); V(probe.state.throughput);
    V(probe.state.path_radiance); V(probe.state.lane_radiance); V(probe.state.primary_origin);
    V(probe.state.primary_direction); F(probe.state.primary_t); F(probe.state.primary_u); F(probe.state.primary_v);
    U(probe.state.primary_triangle); F(probe.state.bsdf_pdf); U(probe.state.rng); U(probe.state.depth);
    U(probe.state.paths_completed); U(probe.state.segments_completed); U(probe.state.restarts); U(probe.state.flags);
    U(probe.state.job);

    V(probe.lane.radiance_sum); U(probe.lane.paths);

    U(probe.counters.camera_rays); U(probe.counters.extension_rays); U(probe.counters.shadow_rays);
    U(probe.counters.paths_completed); U(probe.counters.path_segments); U(probe.counters.restarts);
    U(probe.counters.nonfinite_paths); U(probe.counters.light_paths);

    U(probe.bounce.active_lanes); U(probe.bounce.total_lanes); U(probe.bounce.active_subgroups);

    V(probe.ray.origin); F(probe.ray.tmin); V(probe.ray.direction); F(probe.ray.tmax);

    F(probe.hit.t); U(probe.hit.triangle); V(probe.hit.normal); V(probe.hit.albedo);

    V(probe.guide.normal); F(probe.guide.depth); V(probe.guide.albedo); U(probe.guide.guide_class);

    U(probe.filter_dispatch.width); U(probe.filter_dispatch.height); U(probe.filter_dispatch.radius); U(probe.filter_dispatch.tiles_x);
    U(probe.filter_dispatch.tile_offset); F(probe.filter_dispatch.k_spatial); F(probe.filter_dispatch.k_normal);
    F(probe.filter_dispatch.k_depth); F(probe.filter_dispatch.k_albedo); F(probe.filter_dispatch.k_color);
    U(probe.filter_dispatch.mixed_radius); F(probe.filter_dispatch.k_spatial_mixed);

    V(probe.bsdf_probe.base_color); F(probe.bsdf_probe.metallic); V(probe.bsdf_probe.specular_color);
    F(probe.bsdf_probe.roughness); V(probe.bsdf_probe.normal); F(probe.bsdf_probe.ior); V(probe.bsdf_probe.wo);
    F(probe.bsdf_probe.specular); F(probe.bsdf_probe.transmission); U(probe.bsdf_probe.mode);
    U(probe.bsdf_probe.count); U(probe.bsdf_probe.seed); U(probe.bsdf_probe.volume);
    U(probe.bsdf_probe._pad[0]); U(probe.bsdf_probe._pad[1]); U(probe.bsdf_probe._pad[2]);
    V(probe.subpath.ray_origin); V(probe.subpath.ray_direction); V(probe.subpath.throughput); V(probe.subpath.radiance);
    F(probe.subpath.d_vcm); F(probe.subpath.d_vc); U(probe.subpath.rng); U(probe.subpath.depth); U(probe.subpath.job);
    U(probe.subpath.flags); U(probe.subpath.paths_completed); U(probe.subpath.segments_completed); U(probe.subpath.restarts);

    V(probe.light_vertex.position); U(probe.light_vertex.triangle); V(probe.light_vertex.arrival); F(probe.light_vertex.b1);
    V(probe.light_vertex.throughput); F(probe.light_vertex.b2); F(probe.light_vertex.d_vcm); F(probe.light_vertex.d_vc);
    U(probe.light_vertex.path_vertices); U(probe.light_vertex._pad);

    U(probe.bdpt.vertex_stride); U(probe.bdpt.strategy_s); U(probe.bdpt.strategy_t); U(probe.bdpt.path_length);
    U(probe.bdpt.flags); U(probe.bdpt.record_base); U(probe.bdpt.record_slots); U(probe.bdpt._pad0);

    for (int c = 0; c < 3; c++) { U(probe.splat.fraction[c]); }
    for (int c = 0; c < 3; c++) { U(probe.splat.whole[c]); }

    F(probe.triangle_hit.t); U(probe.triangle_hit.triangle); F(probe.triangle_hit.b1); F(probe.triangle_hit.b2);

    V(probe.shadow_ray.origin); F(probe.shadow_ray.tmax); V(probe.shadow_ray.direction); U(probe.shadow_ray.slot);
    V(probe.shadow_ray.contribution);
}
#endif
