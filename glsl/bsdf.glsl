// The BSDF: evaluation, sampling and pdf in both directions. Today every surface is
// Lambertian with albedo a: f = a / pi, sampled by cos(theta) / pi. wo points away from
// the surface toward where the light goes (the camera side for eye paths), wi toward
// where it comes from; for a reciprocal BSDF, eval(wo, wi) = eval(wi, wo).
#ifndef BSDF_GLSL
#define BSDF_GLSL

#include "sampling.glsl"
#include "surface.glsl"

// f(wo, wi) |cos(theta_i)| on the shading normal; 0 below the geometric surface.
vec3 bsdf_eval_cos(Surface s, vec3 wo, vec3 wi) {
    float cos_i = dot(s.shading_normal, wi);
    if (cos_i <= 0.0 || dot(s.geometric_normal, wi) <= 0.0 || dot(s.geometric_normal, wo) <= 0.0) {
        return vec3(0.0);
    }
    return s.albedo * (INV_PI * cos_i);
}

// Solid-angle pdf of bsdf_sample choosing wi given wo.
float bsdf_pdf(Surface s, vec3 wo, vec3 wi) {
    float cos_i = dot(s.shading_normal, wi);
    return cos_i > 0.0 && dot(s.geometric_normal, wi) > 0.0 ? cos_i * INV_PI : 0.0;
}

// The hemispherical reflectance, for Russian roulette when the throughput is unknown.
float bsdf_albedo_max(Surface s) {
    return clamp(max(s.albedo.r, max(s.albedo.g, s.albedo.b)), 0.0, 1.0);
}

// Samples wi given wo: returns f cos / pdf (the throughput weight) and the pdf, or a
// zero weight when the direction falls below the geometric surface (a shading-normal
// artefact).
vec3 bsdf_sample(Surface s, vec3 wo, vec2 u, out vec3 wi, out float pdf) {
    wi = sample_cosine_hemisphere(s.shading_normal, u.x, u.y, pdf);
    if (dot(wi, s.geometric_normal) <= 0.0 || !(pdf > 0.0)) {
        pdf = 0.0;
        return vec3(0.0);
    }
    return s.albedo;  // Lambert: f cos / pdf = albedo
}

#endif
