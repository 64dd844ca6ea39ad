#pragma once
// Rough surfaces: the GGX (Trowbridge-Reitz) distribution of microfacet
// normals with Smith's height-correlated masking-shadowing (Heitz,
// "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs",
// JCGT 3(2), 2014), sampled by its visible normals (Heitz, "Sampling the GGX
// Distribution of Visible Normals", JCGT 7(4), 2018), and the rough conductor
// made of it (Walter et al., "Microfacet Models for Refraction through Rough
// Surfaces", EGSR 2007, eq. 20). Every direction is in the shading frame
// (Local): the macro normal is +z, and the directions point away from the
// surface. Isotropic: one alpha for both tangent directions.
//
// The scene's `roughness` r is mapped to alpha = r^2, as glTF, the Disney
// BRDF and pbrt-v4's remapped roughness do: a row of spheres from 0 to 1 then
// looks evenly spaced. Mitsuba 3's `alpha` is this alpha.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "integrators/dielectric.h"
#include "math/frame.h"

namespace rt::ggx {

constexpr float pi = std::numbers::pi_v<float>;

inline float alpha_of(float roughness) { return roughness * roughness; }

// The orthonormal frame about a unit normal n, with to() and from() local.
struct Local {
    glm::vec3 x, y, z;
    explicit Local(const glm::vec3& n) : z(n) { orthonormal_basis(z, x, y); }
    glm::vec3 to(const glm::vec3& w) const { return {glm::dot(w, x), glm::dot(w, y), glm::dot(w, z)}; }
    glm::vec3 from(const glm::vec3& w) const { return w.x * x + w.y * y + w.z * z; }
};

// D(h): the density of microfacet normals per unit projected area of the
// macro surface (its integral of D(h) h.z over the hemisphere is 1).
inline float D(const glm::vec3& h, float alpha) {
    if (!(h.z > 0.0f)) return 0.0f;
    const float a2 = alpha * alpha;
    const float e = (h.x * h.x + h.y * h.y) / a2 + h.z * h.z;
    return 1.0f / (pi * a2 * e * e);
}

// Smith's Lambda for direction w: G1(w) = 1 / (1 + Lambda(w)).
inline float Lambda(const glm::vec3& w, float alpha) {
    const float cos2 = w.z * w.z;
    if (!(cos2 > 0.0f)) return INFINITY;
    const float tan2 = std::max(0.0f, 1.0f - cos2) / cos2;
    return 0.5f * (std::sqrt(1.0f + alpha * alpha * tan2) - 1.0f);
}
inline float G1(const glm::vec3& w, float alpha) { return 1.0f / (1.0f + Lambda(w, alpha)); }
// Height-correlated masking-shadowing of the pair (Heitz 2014, eq. 99).
inline float G2(const glm::vec3& wo, const glm::vec3& wi, float alpha) {
    return 1.0f / (1.0f + Lambda(wo, alpha) + Lambda(wi, alpha));
}

// The density of the normals visible from wo (wo.z > 0):
// D_wo(h) = G1(wo) max(0, wo . h) D(h) / wo.z, per steradian of h.
inline float visible_pdf(const glm::vec3& wo, const glm::vec3& h, float alpha) {
    return G1(wo, alpha) * std::max(0.0f, glm::dot(wo, h)) * D(h, alpha) / wo.z;
}

// A normal drawn from D_wo for u in [0, 1)^2 (Heitz 2018, listing 1): the
// view stretched to alpha 1, a point of the projected hemisphere, back.
inline glm::vec3 sample_visible(const glm::vec3& wo, float alpha, const glm::vec2& u) {
    const glm::vec3 v = glm::normalize(glm::vec3(alpha * wo.x, alpha * wo.y, wo.z));
    const float len2 = v.x * v.x + v.y * v.y;
    const glm::vec3 t1 = len2 > 0.0f ? glm::vec3(-v.y, v.x, 0.0f) / std::sqrt(len2) : glm::vec3(1.0f, 0.0f, 0.0f);
    const glm::vec3 t2 = glm::cross(v, t1);
    const float r = std::sqrt(u.x), phi = 2.0f * pi * u.y;
    const float p1 = r * std::cos(phi);
    const float s = 0.5f * (1.0f + v.z);
    const float p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * r * std::sin(phi);
    const glm::vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * v;
    return glm::normalize(glm::vec3(alpha * nh.x, alpha * nh.y, std::max(0.0f, nh.z)));
}

// Schlick's approximation of a conductor's Fresnel reflectance with f0 its
// reflectance at normal incidence (Schlick 1994): tint is taken for f0.
inline glm::vec3 schlick(const glm::vec3& f0, float cos) {
    const float m = 1.0f - std::clamp(cos, 0.0f, 1.0f);
    const float m2 = m * m;
    return f0 + (glm::vec3(1.0f) - f0) * (m2 * m2 * m);
}

// The rough conductor's BRDF f(wo, wi), both above the surface, else 0:
// F(wo . h) D(h) G2(wo, wi) / (4 wo.z wi.z), h the half vector.
inline glm::vec3 conductor_f(const glm::vec3& wo, const glm::vec3& wi, float alpha, const glm::vec3& tint) {
    if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) return glm::vec3(0.0f);
    const glm::vec3 s = wo + wi;
    const float l = glm::length(s);
    if (!(l > 0.0f)) return glm::vec3(0.0f);
    const glm::vec3 h = s / l;
    return schlick(tint, glm::dot(wo, h)) * (D(h, alpha) * G2(wo, wi, alpha) / (4.0f * wo.z * wi.z));
}

// The density per steradian of wi with which conductor_sample draws it:
// D_wo(h) / (4 wo . h) = G1(wo) D(h) / (4 wo.z).
inline float conductor_pdf(const glm::vec3& wo, const glm::vec3& wi, float alpha) {
    if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) return 0.0f;
    const glm::vec3 s = wo + wi;
    const float l = glm::length(s);
    if (!(l > 0.0f)) return 0.0f;
    return G1(wo, alpha) * D(s / l, alpha) / (4.0f * wo.z);
}

// A reflected direction for wo.z > 0: wi, its density (conductor_pdf) and
// f wi.z / pdf = F G2 / G1(wo). False when wi falls below the surface (the
// sample is lost: that is the single-scattering model's energy loss).
struct Sampled {
    glm::vec3 wi;
    glm::vec3 weight;
    float pdf;
};
inline bool conductor_sample(const glm::vec3& wo, float alpha, const glm::vec3& tint, const glm::vec2& u,
                             Sampled& out) {
    const glm::vec3 h = sample_visible(wo, alpha, u);
    const float oh = glm::dot(wo, h);
    out.wi = 2.0f * oh * h - wo;
    if (!(out.wi.z > 0.0f) || !(oh > 0.0f)) return false;
    const float lo = Lambda(wo, alpha), li = Lambda(out.wi, alpha);
    out.weight = schlick(tint, oh) * ((1.0f + lo) / (1.0f + lo + li));
    out.pdf = D(h, alpha) / ((1.0f + lo) * 4.0f * wo.z);
    return out.pdf > 0.0f;
}

// Rough glass (Walter et al. 2007): reflection and transmission through the
// same GGX microfacets, each facet's exact Fresnel reflectance F(wo . h)
// (fresnel_dielectric, integrators/dielectric.h) choosing between them. eta = n1 / n2, n1 the index on
// wo's side (+z). Radiance is not scaled by (n1 / n2)^2 on transmission, as
// for smooth glass here (scenes/README.md), so both lobes' sampled weights
// are G2 / G1(wo), and a rough slab conserves energy but for what single
// scattering loses.
//
// f(wo, wi) for wi on either side (wo.z > 0): reflection F D G2 / (4 wo.z
// wi.z); transmission (1 - F) D G2 |wo.h| |wi.h| / (wo.z |wi.z| (n1 wo.h /
// n2 + wi.h)^2) with h = -(eta wo + wi), normalised and turned to +z (Walter
// eq. 21 without the eta^2).
// The facet normal that takes wo to wi through rough glass (wo.z > 0, eta =
// n1 / n2): the half vector of a reflection (wi.z > 0), or of a refraction,
// -(eta wo + wi) turned to +z, with wo and wi on the facet's proper sides.
// False where no facet does.
struct GlassFacet {
    glm::vec3 h;
    float oh, ih;  // wo . h, wi . h
    bool reflected;
};
inline bool glass_facet(const glm::vec3& wo, const glm::vec3& wi, float eta, GlassFacet& f) {
    if (!(wo.z > 0.0f) || wi.z == 0.0f) return false;
    f.reflected = wi.z > 0.0f;
    glm::vec3 h = f.reflected ? wo + wi : -(eta * wo + wi);
    const float l = glm::length(h);
    if (!(l > 0.0f)) return false;
    h /= l;
    if (h.z < 0.0f) h = -h;
    f.h = h;
    f.oh = glm::dot(wo, h);
    f.ih = glm::dot(wi, h);
    return f.oh > 0.0f && (f.reflected || f.ih < 0.0f);
}

inline float dielectric_f(const glm::vec3& wo, const glm::vec3& wi, float alpha, float eta) {
    GlassFacet f;
    if (!glass_facet(wo, wi, eta, f)) return 0.0f;
    const float F = fresnel_dielectric(f.oh, eta), d = D(f.h, alpha), g = G2(wo, wi, alpha);
    if (f.reflected) return F * d * g / (4.0f * wo.z * wi.z);
    const float denom = eta * f.oh + f.ih;
    return (1.0f - F) * d * g * f.oh * -f.ih / (wo.z * -wi.z * denom * denom);
}

// The density per steradian with which dielectric_sample draws wi:
// reflection F D_wo(h) / (4 wo.h); transmission (1 - F) D_wo(h) |wi.h| /
// (eta wo.h + wi.h)^2.
inline float dielectric_pdf(const glm::vec3& wo, const glm::vec3& wi, float alpha, float eta) {
    GlassFacet f;
    if (!glass_facet(wo, wi, eta, f)) return 0.0f;
    const float F = fresnel_dielectric(f.oh, eta), vis = visible_pdf(wo, f.h, alpha);
    if (f.reflected) return F * vis / (4.0f * f.oh);
    const float denom = eta * f.oh + f.ih;
    return (1.0f - F) * vis * -f.ih / (denom * denom);
}

// A direction for wo.z > 0 through rough glass: a visible normal h drawn
// from u, then reflection with probability F(wo . h) (u_choice < F), else
// refraction through h; weight G2 / G1(wo). False when wi falls on the wrong
// side of the macro surface (lost: single scattering's loss).
struct DielectricSampled {
    glm::vec3 wi;
    float weight;
    float pdf;
    bool reflected;
};
inline bool dielectric_sample(const glm::vec3& wo, float alpha, float eta, const glm::vec2& u, float u_choice,
                              DielectricSampled& out) {
    const glm::vec3 h = sample_visible(wo, alpha, u);
    const float oh = glm::dot(wo, h);
    if (!(oh > 0.0f)) return false;
    const float F = fresnel_dielectric(oh, eta);
    const float vis = visible_pdf(wo, h, alpha);
    const float lo = Lambda(wo, alpha);
    if (u_choice < F) {
        out.wi = 2.0f * oh * h - wo;
        if (!(out.wi.z > 0.0f)) return false;
        out.reflected = true;
        out.pdf = F * vis / (4.0f * oh);
        out.weight = (1.0f + lo) / (1.0f + lo + Lambda(out.wi, alpha));
        return out.pdf > 0.0f;
    }
    if (!refract(-wo, h, eta, out.wi)) return false;  // Snell through the facet (F = 1 beyond the critical angle)
    if (!(out.wi.z < 0.0f)) return false;
    out.reflected = false;
    const float ih = glm::dot(out.wi, h);
    const float denom = eta * oh + ih;
    out.pdf = (1.0f - F) * vis * -ih / (denom * denom);
    out.weight = (1.0f + lo) / (1.0f + lo + Lambda(out.wi, alpha));
    return out.pdf > 0.0f;
}

}  // namespace rt::ggx
