// The path tracer's vertex shading (§3), shared by the megakernel (trace_paths.comp:
// NO and PR) and the wavefront stages (wavefront.comp): starting a job's camera path,
// emission with MIS, next-event estimation, BSDF sampling and Russian roulette. The two
// schedules differ only in where a shadow ray is traced and when a finished path's
// radiance is written, so each kernel defines `resolve_next_event` and `end_path`.
#ifndef PATH_TRACING_GLSL
#define PATH_TRACING_GLSL

#include "bsdf.glsl"
#include "camera.glsl"
#include "job_pool.glsl"
#include "lights.glsl"
#include "sampling.glsl"
#include "surface.glsl"

layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_SAMPLE_RESULTS) writeonly buffer SampleResults { SampleResult sample_results[]; };
layout(scalar, set = 0, binding = BINDING_COUNTERS) buffer CounterBuffer { Counters counters; };

#define INFINITY uintBitsToFloat(0x7f800000u)

// Rays traced by this invocation in this dispatch.
uint camera_rays = 0u;
uint extension_rays = 0u;
uint shadow_rays = 0u;
uint nonfinite_paths = 0u;

uint job_count() {
    return dispatch.pixel_count * dispatch.sample_count;
}

uint job_pixel(uint job) {
    return dispatch.pixel_offset + job % dispatch.pixel_count;
}

const uint PATH_MEDIUM_BITS = PATH_IN_MEDIUM | (0xffffu << PATH_MEDIUM_SHIFT);

void start_camera_path(inout PathState s) {
    vec2 jitter = vec2(random_float(s.rng), random_float(s.rng));
    vec2 lens = vec2(random_float(s.rng), random_float(s.rng));
    generate_camera_ray(job_pixel(s.job), jitter, lens, s.ray_origin, s.ray_direction);
    s.throughput = vec3(1.0);
    s.path_radiance = vec3(0.0);
    s.bsdf_pdf = 0.0;
    s.depth = 0u;
    s.flags |= PATH_ALIVE;
    if (HAS_TRANSMISSION) {
        s.flags &= ~PATH_MEDIUM_BITS;  // cameras are outside every solid
    }
}

// Starts pool job `job`: a new pixel sample with its own random stream.
void start_job(inout PathState s, uint job) {
    s.job = job;
    uint sample_index = dispatch.sample_base + job / dispatch.pixel_count;
    s.rng = seed_sample(job_pixel(job), sample_index, frame.seed);
    s.lane_radiance = vec3(0.0);
    s.flags &= ~(PATH_HAS_PRIMARY | PATH_LANE_DONE | PATH_PRIMARY_PENDING);
    start_camera_path(s);
}


// A shadow ray of next-event estimation and what it carries if unoccluded (the
// emitter's radiance times f cos over the light pdf, MIS-weighted; shade_hit then
// multiplies in the path's throughput at the vertex).
struct NextEvent {
    bool valid;
    vec3 origin;
    vec3 direction;
    float tmax;
    vec3 contribution;
};

NextEvent no_next_event() {
    NextEvent e;
    e.valid = false;
    e.origin = vec3(0.0);
    e.direction = vec3(0.0, 0.0, 1.0);
    e.tmax = 0.0;
    e.contribution = vec3(0.0);
    return e;
}

NextEvent shadow_query(vec3 origin, vec3 direction, float tmax, vec3 contribution) {
    NextEvent e;
    e.valid = true;
    e.origin = origin;
    e.direction = direction;
    e.tmax = tmax;
    e.contribution = contribution;
    return e;
}

// Defined by each kernel: the megakernel traces the shadow ray at once and adds its
// contribution if unoccluded; the wavefront queues it for its shadow stage.
void resolve_next_event(inout PathState s, NextEvent e);
// Defined by each kernel: the path is over (clears PATH_ALIVE); the megakernel writes
// its radiance at once, the wavefront once its last shadow ray is resolved.
void end_path(inout PathState s);

// A path's radiance as it is written: a non-finite one counts and contributes nothing.
vec3 finite_radiance(vec3 radiance) {
    if (any(isnan(radiance)) || any(isinf(radiance))) {
        nonfinite_paths += 1u;
        return vec3(0.0);
    }
    return radiance;
}

// The origin of a shadow ray toward wi: off the side of the surface wi leaves from (the
// back, for light behind a transmissive surface).
vec3 shadow_ray_origin(Surface surf, vec3 origin, vec3 wi) {
    if (HAS_TRANSMISSION && dot(wi, surf.geometric_normal) < 0.0) {
        return offset_ray_origin(surf.position, -surf.geometric_normal);
    }
    return origin;
}

// Next-event estimation from a KHR_lights_punctual light: a delta light, so no MIS
// (weight 1) and no pdf but the pick probability.
NextEvent next_event_punctual(Surface surf, vec3 wo, vec3 origin, Light light) {
    vec3 wi;
    float dist;
    vec3 irradiance = punctual_irradiance(load_punctual_light(light.index), origin, wi, dist);
    if (all(equal(irradiance, vec3(0.0)))) {
        return no_next_event();
    }
    vec3 f_cos = bsdf_eval_cos(surf, wo, wi);
    if (all(equal(f_cos, vec3(0.0)))) {
        return no_next_event();
    }
    return shadow_query(shadow_ray_origin(surf, origin, wi), wi, isinf(dist) ? INFINITY : dist * (1.0 - 1e-4),
                        irradiance * f_cos / light.pick_probability);
}

// Next-event estimation from the environment: a direction by its sampling tables (or
// uniform for a constant one), MIS-weighted against BSDF sampling (power heuristic).
NextEvent next_event_environment(inout PathState s, Surface surf, vec3 wo, vec3 origin, Light light, vec2 u) {
    vec4 u4 = vec4(u, random_float(s.rng), random_float(s.rng));
    float pdf;
    vec3 wi = sample_environment(u4, pdf);
    float light_pdf = light.pick_probability * pdf;
    if (!(light_pdf > 0.0)) {
        return no_next_event();
    }
    vec3 f_cos = bsdf_eval_cos(surf, wo, wi);
    vec3 radiance = environment_radiance(wi);
    if (all(equal(f_cos, vec3(0.0))) || all(equal(radiance, vec3(0.0)))) {
        return no_next_event();
    }
    float w = power_heuristic(light_pdf, bsdf_pdf(surf, wo, wi));
    return shadow_query(shadow_ray_origin(surf, origin, wi), wi, INFINITY, radiance * f_cos * (w / light_pdf));
}

// Radiance of the environment seen by a ray that left the scene, MIS-weighted against
// next-event estimation when a BSDF sample (bsdf_pdf > 0) made it; camera rays see it
// in full.
vec3 escaped_radiance(vec3 direction, float bsdf_pdf) {
    vec3 radiance = environment_radiance(direction);
    float w = 1.0;
    float pick = load_environment().pick_probability;
    if (bsdf_pdf > 0.0 && pick > 0.0) {
        w = power_heuristic(bsdf_pdf, pick * environment_pdf(direction));
    }
    return radiance * w;
}

// Next-event estimation (§3): one emitter chosen by power from the distribution over
// all of them; a point on an emissive triangle is MIS-weighted against BSDF sampling
// with the power heuristic.
NextEvent next_event(inout PathState s, Surface surf, vec3 wo) {
    float u_pick = random_float(s.rng);
    vec2 u;
    u.x = random_float(s.rng);
    u.y = random_float(s.rng);
    vec3 origin = offset_ray_origin(surf.position, surf.geometric_normal);
    Light light = load_light(pick_light(u_pick));
    if (HAS_PUNCTUAL_LIGHTS && light.kind == LIGHT_KIND_PUNCTUAL) {
        return next_event_punctual(surf, wo, origin, light);
    }
    if (HAS_ENVIRONMENT && light.kind == LIGHT_KIND_ENVIRONMENT) {
        return next_event_environment(s, surf, wo, origin, light, u);
    }
    LightSample ls = sample_light_point(origin, light, u);
    vec3 d = ls.position - origin;
    float dist2 = dot(d, d);
    if (!(ls.pdf_area > 0.0) || !(dist2 > 0.0) || all(equal(ls.radiance, vec3(0.0)))) {
        return no_next_event();
    }
    float dist = sqrt(dist2);
    vec3 wi = d / dist;
    if (HAS_TRANSMISSION && dot(wi, surf.geometric_normal) < 0.0) {
        // A light behind a transmissive surface: the shadow ray leaves from its back.
        origin = shadow_ray_origin(surf, origin, wi);
        d = ls.position - origin;
        dist2 = dot(d, d);
        dist = sqrt(dist2);
        wi = d / dist;
    }
    vec3 f_cos = bsdf_eval_cos(surf, wo, wi);
    float light_pdf = light_pdf_solid_angle(ls.pdf_area, dist2, abs(dot(ls.normal, wi)));
    if (all(equal(f_cos, vec3(0.0))) || !(light_pdf > 0.0)) {
        return no_next_event();
    }
    float w = power_heuristic(light_pdf, bsdf_pdf(surf, wo, wi));
    return shadow_query(origin, wi, dist * (1.0 - 1e-4), ls.radiance * f_cos * (w / light_pdf));
}

// BSDF sampling, one lobe by one-sample MIS (bsdf.glsl), then Russian roulette with
// the throughput's growth this bounce as continuation probability: the largest channel
// of T'/T = f cos / pdf, at most 1 (for Lambert, the albedo). Sets the next segment and
// returns true, or returns false where the path ends here.
bool scatter(inout PathState s, Surface surf, vec3 wo) {
    float u_rr = random_float(s.rng);
    if (!(HAS_SPECULAR || HAS_TRANSMISSION) && !(u_rr < bsdf_albedo_max(surf))) {
        return false;  // Lambert-only kernel: the same test, before sampling
    }
    vec3 u;
    u.x = random_float(s.rng);
    u.y = random_float(s.rng);
    u.z = HAS_SPECULAR || HAS_TRANSMISSION ? random_float(s.rng) : 0.0;
    vec3 wi;
    float pdf;
    bool delta;
    vec3 weight = bsdf_sample(surf, wo, u, wi, pdf, delta);
    if (!(pdf > 0.0)) {
        return false;
    }
    float q = clamp(max3(weight), 0.0, 1.0);
    if (!(u_rr < q)) {
        return false;
    }
    s.throughput *= weight / q;
    bool behind = HAS_TRANSMISSION && dot(wi, surf.geometric_normal) < 0.0;
    if (behind && !surf.thin_walled) {
        // Through a solid's surface: into its medium, or out of it.
        s.flags &= ~PATH_MEDIUM_BITS;
        if (surf.entering && surf.material <= 0xffffu) {
            s.flags |= PATH_IN_MEDIUM | (surf.material << PATH_MEDIUM_SHIFT);
        }
    }
    s.ray_origin = offset_ray_origin(surf.position, behind ? -surf.geometric_normal : surf.geometric_normal);
    s.ray_direction = wi;
    // After a delta lobe the next emitter hit is not MIS-weighted (light sampling
    // cannot find that path): bsdf_pdf 0 marks it, as for the camera ray.
    s.bsdf_pdf = delta ? 0.0 : pdf;
    return true;
}

// Shades the vertex at the end of the ray just traced (or the cached primary hit):
// emission, the lm cut, NEE, BSDF sampling, Russian roulette.
void shade_hit(inout PathState s, vec3 ray_dir, TriangleHit h) {
    if (HAS_TRANSMISSION && (s.flags & PATH_IN_MEDIUM) != 0u) {
        // Beer-Lambert over the segment travelled inside the solid (KHR_materials_volume:
        // attenuationColor^(t / attenuationDistance) = exp(-sigma_a t)).
        s.throughput *= exp(-load_material(s.flags >> PATH_MEDIUM_SHIFT).absorption * h.t);
    }
    Surface surf = surface_at(h, ray_dir);
    if (surf.back_of_one_sided) {
        end_path(s);  // the back of a one-sided surface is black
        return;
    }
    vec3 wo = -ray_dir;
    vec3 emission = surf.emission;
    if (any(greaterThan(emission, vec3(0.0)))) {
        float w = 1.0;
        if (s.bsdf_pdf > 0.0 && surf.light_pdf_area > 0.0) {
            float cos_l = dot(surf.geometric_normal, wo);
            w = power_heuristic(s.bsdf_pdf, light_pdf_solid_angle(surf.light_pdf_area, h.t * h.t, cos_l));
        }
        s.path_radiance += s.throughput * emission * w;
    }
    if (s.depth >= frame.max_depth) {
        end_path(s);  // the lm cut (§3.3)
        return;
    }
    NextEvent e = no_next_event();
    if (frame.light_count > 0u) {
        e = next_event(s, surf, wo);
        e.contribution *= s.throughput;
    }
    bool scattered = scatter(s, surf, wo);
    // The shadow ray is traced (or queued) once the surface is no longer needed, so
    // that the megakernel's traversal does not keep it in registers; random numbers
    // are drawn in the same order as if it were traced first.
    if (e.valid) {
        shadow_rays += 1u;
        resolve_next_event(s, e);
    }
    if (!scattered) {
        end_path(s);
    }
}

// The vertex at the end of the segment just traced (camera or extension ray): the
// environment if it escaped, else the shading of its hit.
void shade_traced(inout PathState s, TriangleHit h) {
    if (s.depth == 0u) {
        camera_rays += 1u;
    } else {
        extension_rays += 1u;
    }
    s.depth += 1u;
    if (h.triangle == 0xffffffffu) {
        if (HAS_ENVIRONMENT) {
            s.path_radiance += s.throughput * escaped_radiance(s.ray_direction, s.bsdf_pdf);
        }
        end_path(s);
        return;
    }
    shade_hit(s, s.ray_direction, h);
}

#endif
