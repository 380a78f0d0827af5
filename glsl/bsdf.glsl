// The BSDF: evaluation, sampling and pdf in both directions. wo points away from the
// surface toward where the light goes (the camera side for eye paths), wi toward where
// it comes from; for a reciprocal BSDF, eval(wo, wi) = eval(wi, wo).
//
// The glTF 2.0 metallic-roughness BRDF (spec Appendix B) with KHR_materials_specular,
// KHR_materials_ior and KHR_materials_transmission (thin-walled):
//   material        = mix(dielectric_brdf, metal_brdf, metallic)
//   metal_brdf      = conductor_fresnel(f0 = baseColor, specular_brdf(alpha))
//   dielectric_brdf = fresnel_mix(f0_color = specularColor, ior, weight = specular,
//                         base  = mix(diffuse_brdf(baseColor),
//                                     specular_btdf(alpha) * baseColor, transmission),
//                         layer = specular_brdf(alpha))
//   fresnel_mix     = (1 - weight max(F)) base + weight F layer,
//                     F = f0 + (1 - f0)(1 - |V.H|)^5, f0 = min(((ior-1)/(ior+1))^2 f0_color, 1)
//   conductor_fresnel = bsdf (f0 + (1 - f0)(1 - |V.H|)^5)
// with alpha = roughness^2, specular_brdf = D V: the Trowbridge-Reitz (GGX) distribution
// D and the height-correlated Smith masking-shadowing V = G2 / (4 |N.L| |N.V|),
// G2 = 1 / (1 + Lambda(V) + Lambda(L)) (Heitz 2014; the Khronos sample renderer's
// V_GGX; the spec text writes the separable G1(V) G1(L), both Smith). specular_btdf is
// the extension's thin-walled microfacet BTDF: specular_brdf with L mirrored through
// the surface (H_T = normalize(V + L - 2 (N.L) N)), so a smooth thin pane passes light
// straight through.
//
// KHR_materials_volume (a solid dielectric, Surface.thin_walled false; only in kernels
// that track media, TRACKS_MEDIA): specular_btdf is the rough dielectric BTDF of Walter,
// Marschner, Li and Torrance 2007 ("Microfacet Models for Refraction through Rough
// Surfaces", eqs. 16, 21 and 38: the generalized half vector, GGX D, the Smith G2 and the
// Jacobian of refraction), and the layer's F is the exact dielectric Fresnel
// reflectance (times specularColor) with total internal reflection, for the relative
// ior eta = n(behind the frame's normal) / n(in front), ior entering, 1 / ior leaving.
// The BTDF is in radiance form: divided by eta^2 (pbrt-v4 TransportMode::Radiance,
// Veach 1997 §5.2), so f(wo, wi) / n(wo side)^2 = f(wi, wo) / n(wi side)^2. Below
// BSDF_DELTA_ALPHA it is Snell's refraction, a delta lobe.
//
// Lobes: diffuse (cosine sampled), GGX reflection and GGX thin transmission (visible
// normals, Dupuy and Benyoub 2023 spherical caps). bsdf_sample picks one lobe with
// probability from its estimated weight at wo (one-sample MIS) and bsdf_pdf is the
// mixture pdf, sum of p_lobe pdf_lobe, so MIS against light sampling is right for every
// lobe. Below BSDF_DELTA_ALPHA the GGX lobes are perfect mirror and pass-through (delta)
// lobes: bsdf_eval_cos and bsdf_pdf leave them out (their value is a Dirac), and only
// bsdf_sample reaches them, flagging the sample as delta.
//
// With metallic 0, specular 0 and transmission 0 (and always in a kernel specialized to
// neither HAS_SPECULAR nor HAS_TRANSMISSION) the BSDF is Lambert, f = baseColor / pi,
// evaluated and sampled by the same code as before the glTF BRDF.
#ifndef BSDF_GLSL
#define BSDF_GLSL

#include "sampling.glsl"
#include "surface.glsl"

// GGX alpha below which the lobes are treated as smooth (delta): roughness < 0.0316.
const float BSDF_DELTA_ALPHA = 1e-3;

bool bsdf_is_lambert(Surface s) {
    return !(HAS_SPECULAR || HAS_TRANSMISSION)
        || (s.metallic == 0.0 && s.specular == 0.0 && s.transmission == 0.0);
}

// ---- Lambert (today's BSDF, the whole BSDF of a Lambert-only kernel) ----

vec3 lambert_eval_cos(Surface s, vec3 wo, vec3 wi) {
    float cos_i = dot(s.shading_normal, wi);
    if (cos_i <= 0.0 || dot(s.geometric_normal, wi) <= 0.0 || dot(s.geometric_normal, wo) <= 0.0) {
        return vec3(0.0);
    }
    return s.albedo * (INV_PI * cos_i);
}

float lambert_pdf(Surface s, vec3 wi) {
    float cos_i = dot(s.shading_normal, wi);
    return cos_i > 0.0 && dot(s.geometric_normal, wi) > 0.0 ? cos_i * INV_PI : 0.0;
}

// ---- GGX (Trowbridge-Reitz) in the shading frame, z along the shading normal ----

float max3(vec3 v) {
    return max(v.x, max(v.y, v.z));
}

float mean3(vec3 v) {
    return (v.x + v.y + v.z) * (1.0 / 3.0);
}

// D(h) for unit h with h.z > 0, written with h.xy so a narrow lobe keeps its precision
// (no 1 - cos^2 cancellation).
float ggx_d(vec3 h, float alpha) {
    float a2 = alpha * alpha;
    float k = (h.x * h.x + h.y * h.y) / a2 + h.z * h.z;
    return 1.0 / (PI * a2 * k * k);
}

// Smith Lambda(w) for unit w with w.z > 0.
float ggx_lambda(vec3 w, float alpha) {
    float tan2 = (w.x * w.x + w.y * w.y) / (w.z * w.z);
    return 0.5 * (sqrt(1.0 + alpha * alpha * tan2) - 1.0);
}

// D V cos(theta_l) = D G2 / (4 cos(theta_o)) of specular_brdf for wo, wl above the
// surface (z > 0).
float ggx_reflection_cos(vec3 wo, vec3 wl, vec3 h, float alpha) {
    float g2 = 1.0 / (1.0 + ggx_lambda(wo, alpha) + ggx_lambda(wl, alpha));
    return ggx_d(h, alpha) * g2 / (4.0 * wo.z);
}

// Solid-angle pdf of wl reflected about a visible normal sampled for wo:
// D_wo(h) / (4 |wo.h|) = G1(wo) D(h) / (4 wo.z) (Heitz 2018, eq. 17).
float ggx_reflection_pdf(vec3 wo, vec3 h, float alpha) {
    float g1 = 1.0 / (1.0 + ggx_lambda(wo, alpha));
    return g1 * ggx_d(h, alpha) / (4.0 * wo.z);
}

// A visible normal for wo (wo.z > 0): Dupuy and Benyoub 2023, "Sound and Complete
// Visible Normal Sampling of Microfacet Distributions" (spherical caps), in the
// configuration stretched to alpha 1 (Heitz 2018).
vec3 sample_ggx_visible_normal(vec3 wo, float alpha, vec2 u) {
    vec3 v = normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));
    float phi = 2.0 * PI * u.x;
    float z = (1.0 - u.y) * (1.0 + v.z) - v.z;
    float sin_t = sqrt(clamp(1.0 - z * z, 0.0, 1.0));
    vec3 h = vec3(sin_t * cos(phi), sin_t * sin(phi), z) + v;
    return normalize(vec3(alpha * h.x, alpha * h.y, max(h.z, 0.0)));
}

vec3 schlick_fresnel(vec3 f0, float cos_h) {
    float m = clamp(1.0 - cos_h, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

// f0 of the dielectric (KHR_materials_ior, times specularColor, clamped to 1 before
// the specular weight: KHR_materials_specular).
vec3 dielectric_f0(Surface s) {
    float r = (s.ior - 1.0) / (s.ior + 1.0);
    return min(r * r * s.specular_color, vec3(1.0));
}

// The unpolarized Fresnel reflectance of a dielectric interface for cos_i >= 0 on the
// incident side, eta = n_transmitted / n_incident; 1 under total internal reflection
// (pbrt-v4 FrDielectric).
float fresnel_dielectric(float cos_i, float eta) {
    cos_i = clamp(cos_i, 0.0, 1.0);
    float sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) {
        return 1.0;
    }
    float cos_t = sqrt(1.0 - sin2_t);
    float r_parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
}

// The same for a refraction whose transmitted cosine cos_t is known: no square root of
// 1 - sin^2, which loses 1 - F near the critical angle in single precision (and so the
// BTDF's reciprocity).
float fresnel_dielectric(float cos_i, float cos_t, float eta) {
    float r_parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5 * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
}

// ---- The glTF BSDF ----

// The shading frame, flipped so wo is on the front: a thin-walled surface is the same
// from both sides (reversed calls, for BDPT, may put wo behind).
// A solid dielectric (`solid`) is not: the frame's front is outside (ior 1) or inside
// (ior) and `eta` is the ior behind over the ior in front.
struct BsdfFrame {
    vec3 t;
    vec3 b;
    vec3 n;
    vec3 ng;
    float alpha;
    bool delta;
    bool solid;
    float eta;
};

BsdfFrame bsdf_frame(Surface s, vec3 wo) {
    BsdfFrame f;
    f.n = s.shading_normal;
    f.ng = s.geometric_normal;
    bool flipped = HAS_TRANSMISSION && dot(f.ng, wo) < 0.0;
    if (flipped) {
        f.n = -f.n;
        f.ng = -f.ng;
    }
    make_basis(f.n, f.t, f.b);
    f.alpha = s.roughness * s.roughness;
    f.delta = f.alpha < BSDF_DELTA_ALPHA;
    f.solid = false;
    f.eta = 1.0;
    // An index-matched volume (ior 1) does not refract: shaded thin-walled.
    if (HAS_TRANSMISSION && !s.thin_walled && s.transmission > 0.0 && abs(s.ior - 1.0) > 1e-3) {
        f.solid = true;
        f.eta = s.entering != flipped ? s.ior : 1.0 / s.ior;
    }
    return f;
}

// F of the dielectric's specular layer at cos_h: Schlick's (glTF), or for a solid
// dielectric the exact reflectance of its interface (total internal reflection
// inside).
vec3 layer_fresnel(Surface s, BsdfFrame f, float cos_h) {
    if (HAS_TRANSMISSION && f.solid) {
        return min(fresnel_dielectric(cos_h, f.eta) * s.specular_color, vec3(1.0));
    }
    return schlick_fresnel(dielectric_f0(s), cos_h);
}

// The generalized half vector of a refraction from wo (front, z > 0) to wl (behind)
// with eta = n(behind) / n(front), Walter et al. 2007 eq. 16, turned to the front;
// false where wo and wl are not on opposite sides of it (no microfacet refracts one
// into the other).
bool refraction_half_vector(vec3 wo, vec3 wl, float eta, out vec3 h) {
    h = wo + eta * wl;
    float len = length(h);
    if (!(len > 0.0)) {
        return false;
    }
    h = h.z < 0.0 ? -h / len : h / len;
    return dot(wo, h) > 0.0 && dot(wl, h) < 0.0;
}

// D G2 |wi.h| |wo.h| / (|wo.z| (wi.h + wo.h / eta)^2): Walter et al. 2007 eq. 21 times
// |cos(theta_i)|, without (1 - F) and the 1 / eta^2 of radiance.
float ggx_refraction_cos(vec3 wo, vec3 wl, vec3 h, float alpha, float eta) {
    float cos_oh = dot(wo, h);
    float cos_ih = dot(wl, h);
    float denom = cos_ih + cos_oh / eta;
    float g2 = 1.0 / (1.0 + ggx_lambda(wo, alpha) + ggx_lambda(wl, alpha));
    return ggx_d(h, alpha) * g2 * abs(cos_ih * cos_oh) / (wo.z * denom * denom);
}

// Solid-angle pdf of wl refracted through a visible normal sampled for wo:
// D_wo(h) |dh/dwi| = G1(wo) D(h) (wo.h) / wo.z * |wi.h| / (wi.h + wo.h / eta)^2
// (Walter et al. 2007 eq. 17; Heitz 2018).
float ggx_refraction_pdf(vec3 wo, vec3 wl, vec3 h, float alpha, float eta) {
    float cos_oh = dot(wo, h);
    float cos_ih = dot(wl, h);
    float denom = cos_ih + cos_oh / eta;
    float g1 = 1.0 / (1.0 + ggx_lambda(wo, alpha));
    return g1 * ggx_d(h, alpha) * cos_oh / wo.z * abs(cos_ih) / (denom * denom);
}

vec3 to_local(BsdfFrame f, vec3 w) {
    return vec3(dot(w, f.t), dot(w, f.b), dot(w, f.n));
}

vec3 to_world(BsdfFrame f, vec3 w) {
    return f.t * w.x + f.b * w.y + f.n * w.z;
}

// Probabilities of choosing the diffuse, reflection and transmission lobes for wo
// (local): each lobe's weight with the Fresnel terms at the shading normal (the
// mean over RGB), normalized. A lobe that can be non-zero always has p > 0.
vec3 lobe_probabilities(Surface s, BsdfFrame f, vec3 wo) {
    float m = HAS_SPECULAR ? s.metallic : 0.0;
    float t = HAS_TRANSMISSION ? s.transmission : 0.0;
    vec3 fd = layer_fresnel(s, f, abs(wo.z));
    // Inside a solid beyond the critical angle F(wo) is 1, yet the diffuse base's
    // 1 - F is taken at the half vector of wo and wi (gltf_eval_cos), below 1 for
    // some wi; and a rough solid's microfacets may refract where its mean surface
    // reflects totally. Those lobes keep a probability, or BSDF sampling would miss
    // light they carry.
    float f_keep = HAS_TRANSMISSION && f.solid ? min(max3(fd), 0.9) : max3(fd);
    float diffuse = (1.0 - m) * (1.0 - s.specular * f_keep) * (1.0 - t) * mean3(s.albedo);
    float reflection = 0.0;
    float transmission = 0.0;
    if (wo.z > 0.0) {
        reflection = (1.0 - m) * s.specular * mean3(fd) + m * mean3(schlick_fresnel(s.albedo, wo.z));
        float ft = HAS_TRANSMISSION && f.solid && !f.delta ? f_keep : max3(fd);
        transmission = (1.0 - m) * (1.0 - s.specular * ft) * t * mean3(s.albedo);
    }
    float sum = diffuse + reflection + transmission;
    return sum > 0.0 ? vec3(diffuse, reflection, transmission) / sum : vec3(0.0);
}

// f cos of the non-delta lobes for local wo, wl (wl on the front, z > 0: reflection;
// behind: transmission).
vec3 gltf_eval_cos(Surface s, BsdfFrame f, vec3 wo, vec3 wl) {
    float m = HAS_SPECULAR ? s.metallic : 0.0;
    float t = HAS_TRANSMISSION ? s.transmission : 0.0;
    vec3 f0 = dielectric_f0(s);
    if (wl.z > 0.0) {
        vec3 h = normalize(wo + wl);
        float cos_h = abs(dot(wo, h));
        vec3 fd = layer_fresnel(s, f, cos_h);
        float base = (1.0 - m) * (1.0 - s.specular * max3(fd));
        vec3 value = s.albedo * (base * (1.0 - t) * INV_PI * wl.z);
        if (!f.delta && wo.z > 0.0) {
            vec3 fresnel = (1.0 - m) * s.specular * fd + m * schlick_fresnel(s.albedo, cos_h);
            value += fresnel * ggx_reflection_cos(wo, wl, h, f.alpha);
        }
        return value;
    }
    if (!HAS_TRANSMISSION || t == 0.0 || f.delta || wo.z <= 0.0) {
        return vec3(0.0);
    }
    if (f.solid) {
        // Walter et al. 2007 eq. 21 weighted as the glTF base, 1 - specular max(F),
        // in radiance form (/ eta^2).
        vec3 h;
        if (!refraction_half_vector(wo, wl, f.eta, h)) {
            return vec3(0.0);
        }
        float fr = fresnel_dielectric(dot(wo, h), -dot(wl, h), f.eta);
        vec3 fd = min(fr * s.specular_color, vec3(1.0));
        float base = (1.0 - m) * (1.0 - s.specular * max3(fd));
        float btdf = ggx_refraction_cos(wo, wl, h, f.alpha, f.eta) / (f.eta * f.eta);
        return s.albedo * (base * t * btdf);
    }
    // Thin-walled specular_btdf: the reflection lobe of wl mirrored to the front.
    vec3 wm = vec3(wl.xy, -wl.z);
    vec3 h = normalize(wo + wm);
    vec3 fd = schlick_fresnel(f0, abs(dot(wo, h)));
    float base = (1.0 - m) * (1.0 - s.specular * max3(fd));
    return s.albedo * (base * t * ggx_reflection_cos(wo, wm, h, f.alpha));
}

float gltf_pdf(Surface s, BsdfFrame f, vec3 wo, vec3 wl) {
    vec3 p = lobe_probabilities(s, f, wo);
    if (wl.z > 0.0) {
        float pdf = p.x * wl.z * INV_PI;
        if (!f.delta && p.y > 0.0) {
            pdf += p.y * ggx_reflection_pdf(wo, normalize(wo + wl), f.alpha);
        }
        return pdf;
    }
    if (f.delta || !(p.z > 0.0)) {
        return 0.0;
    }
    if (HAS_TRANSMISSION && f.solid) {
        vec3 h;
        return refraction_half_vector(wo, wl, f.eta, h) ? p.z * ggx_refraction_pdf(wo, wl, h, f.alpha, f.eta) : 0.0;
    }
    vec3 wm = vec3(wl.xy, -wl.z);
    return p.z * ggx_reflection_pdf(wo, normalize(wo + wm), f.alpha);
}

// Whether wi is on a consistent side of both normals for a lobe of this kind.
bool bsdf_side_ok(BsdfFrame f, vec3 wo, vec3 wi) {
    float si = dot(f.n, wi);
    float gi = dot(f.ng, wi);
    return dot(f.ng, wo) > 0.0 && (si > 0.0 ? gi > 0.0 : (HAS_TRANSMISSION && si < 0.0 && gi < 0.0));
}

// f(wo, wi) |cos(theta_i)| on the shading normal (non-delta lobes); 0 where wi is
// below the geometric surface on the reflection side (and above it for transmission).
vec3 bsdf_eval_cos(Surface s, vec3 wo, vec3 wi) {
    if (bsdf_is_lambert(s)) {
        return lambert_eval_cos(s, wo, wi);
    }
    BsdfFrame f = bsdf_frame(s, wo);
    if (!bsdf_side_ok(f, wo, wi)) {
        return vec3(0.0);
    }
    return gltf_eval_cos(s, f, to_local(f, wo), to_local(f, wi));
}

// Solid-angle pdf of bsdf_sample choosing wi given wo (the non-delta lobes' mixture).
float bsdf_pdf(Surface s, vec3 wo, vec3 wi) {
    if (bsdf_is_lambert(s)) {
        return lambert_pdf(s, wi);
    }
    BsdfFrame f = bsdf_frame(s, wo);
    if (!bsdf_side_ok(f, wo, wi)) {
        return 0.0;
    }
    return gltf_pdf(s, f, to_local(f, wo), to_local(f, wi));
}

// The hemispherical reflectance, for Russian roulette when the throughput is unknown.
float bsdf_albedo_max(Surface s) {
    return clamp(max(s.albedo.r, max(s.albedo.g, s.albedo.b)), 0.0, 1.0);
}

// The lobe u_lobe picks from probabilities p: 0 diffuse, 1 reflection, 2 transmission
// (never one of probability 0, whatever the rounding of the sums).
int pick_lobe(vec3 p, float u_lobe) {
    if (u_lobe < p.x || (p.y == 0.0 && p.z == 0.0)) {
        return 0;
    }
    return (u_lobe < p.x + p.y && p.y > 0.0) || p.z == 0.0 ? 1 : 2;
}

// Samples wi given wo with u.xy for the direction and u.z for the lobe: returns
// f cos / pdf (the throughput weight) and the pdf, or a zero weight and pdf when the
// direction falls below the geometric surface (a shading-normal artefact) or the
// surface is black. A delta sample (a smooth mirror or pane) sets `delta` and returns
// as pdf the probability of its lobe; it must not be MIS-weighted against light
// sampling (bsdf_pdf of that direction is 0).
vec3 bsdf_sample(Surface s, vec3 wo, vec3 u, out vec3 wi, out float pdf, out bool delta) {
    delta = false;
    if (bsdf_is_lambert(s)) {
        wi = sample_cosine_hemisphere(s.shading_normal, u.x, u.y, pdf);
        if (dot(wi, s.geometric_normal) <= 0.0 || !(pdf > 0.0)) {
            pdf = 0.0;
            return vec3(0.0);
        }
        return s.albedo;  // Lambert: f cos / pdf = albedo
    }
    BsdfFrame f = bsdf_frame(s, wo);
    vec3 wol = to_local(f, wo);
    vec3 p = lobe_probabilities(s, f, wol);
    pdf = 0.0;
    wi = vec3(0.0);
    if (!(p.x + p.y + p.z > 0.0) || dot(f.ng, wo) <= 0.0) {
        return vec3(0.0);
    }
    int lobe = pick_lobe(p, u.z);
    vec3 wl;
    if (lobe == 0) {
        float cos_pdf;
        wi = sample_cosine_hemisphere(f.n, u.x, u.y, cos_pdf);
        wl = to_local(f, wi);
    } else if (f.delta) {
        // Perfect mirror (wo reflected about n) or pane (straight through), or for a
        // solid Snell's refraction: wo refracted about n with eta.
        wl = lobe == 2 ? -wol : vec3(-wol.xy, wol.z);
        float radiance_scale = 1.0;
        if (HAS_TRANSMISSION && f.solid && lobe == 2) {
            float sin2_t = (1.0 - wol.z * wol.z) / (f.eta * f.eta);
            if (sin2_t >= 1.0) {
                return vec3(0.0);  // total internal reflection: no refracted ray
            }
            wl = vec3(-wol.xy / f.eta, -sqrt(1.0 - sin2_t));
            radiance_scale = 1.0 / (f.eta * f.eta);
        }
        wi = to_world(f, wl);
        if (!bsdf_side_ok(f, wo, wi)) {
            return vec3(0.0);
        }
        float m = HAS_SPECULAR ? s.metallic : 0.0;
        vec3 fd = layer_fresnel(s, f, wol.z);
        vec3 value;
        if (lobe == 2) {
            value = s.albedo * ((1.0 - m) * (1.0 - s.specular * max3(fd)) * s.transmission * radiance_scale);
            pdf = p.z;
        } else {
            value = (1.0 - m) * s.specular * fd + m * schlick_fresnel(s.albedo, wol.z);
            pdf = p.y;
        }
        delta = true;
        return value / pdf;
    } else if (HAS_TRANSMISSION && f.solid && lobe == 2) {
        // wo refracted through a visible normal (Walter et al. 2007 §5.3).
        vec3 h = sample_ggx_visible_normal(wol, f.alpha, u.xy);
        float c = dot(wol, h);
        float sin2_t = (1.0 - c * c) / (f.eta * f.eta);
        if (sin2_t >= 1.0) {
            return vec3(0.0);  // total internal reflection at this microfacet
        }
        wl = -wol / f.eta + (c / f.eta - sqrt(1.0 - sin2_t)) * h;
        if (!(wl.z < 0.0)) {
            return vec3(0.0);  // refracted above the surface: masked
        }
        wi = to_world(f, wl);
    } else {
        vec3 h = sample_ggx_visible_normal(wol, f.alpha, u.xy);
        wl = 2.0 * dot(wol, h) * h - wol;
        if (!(wl.z > 0.0)) {
            return vec3(0.0);  // reflected below the surface: masked
        }
        if (lobe == 2) {
            wl.z = -wl.z;
        }
        wi = to_world(f, wl);
    }
    if (!bsdf_side_ok(f, wo, wi)) {
        return vec3(0.0);
    }
    pdf = gltf_pdf(s, f, wol, wl);
    if (!(pdf > 0.0)) {
        pdf = 0.0;
        return vec3(0.0);
    }
    return gltf_eval_cos(s, f, wol, wl) / pdf;
}

// The probability with which bsdf_sample(s, wo) picks the delta lobe that turns wo
// into wi (the mirror if wi is on wo's side, the pane or refraction if behind): what a
// delta vertex contributes to a path's pdf in the direction wo -> wi (BDPT's MIS: the
// Dirac factors of both directions cancel in their ratio).
float bsdf_delta_lobe_probability(Surface s, vec3 wo, vec3 wi) {
    if (bsdf_is_lambert(s)) {
        return 0.0;
    }
    BsdfFrame f = bsdf_frame(s, wo);
    vec3 p = lobe_probabilities(s, f, to_local(f, wo));
    return dot(wi, f.ng) < 0.0 ? p.z : p.y;
}

#endif
