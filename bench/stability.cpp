// Where methods fail: the naive method and ours against the parameter that
// breaks the naive one, as CSV rows for bench/stability.py's charts.
//   build/rtstability [--rays N] > stability.csv
// Cases:
//   huge_sphere   the relative error of the hit distance against the sphere's
//                 radius (1 to 1e7), the origin 10 units above its surface, for
//                 the textbook float quadratic and ours (Ray Tracing Gems
//                 ch. 7 in double behind a float filter), against long double.
//   acne / leak   secondary rays leaving a sphere of radius s (the scene's
//                 scale, 1e-4 to 1e6) whose centre lies L from the origin:
//                 acne, the share of rays leaving outward that hit the sphere
//                 they leave; leak, the share that miss a shell 1e-3 s outside
//                 it (a thin gap skipped). Fixed epsilon 1e-4 along the normal,
//                 the fixed ulp step we used before, and our offsets from
//                 per-hit error bounds (math/offset.h).
//   gap_ulps      the same rays: the largest step off the surface (the
//                 thinnest gap a method keeps), in ulps of the point's
//                 largest coordinate.
//   fresnel       the reflectance's error against the exact Fresnel equations
//                 in long double, against the angle of incidence (0 to 90
//                 degrees), into glass (eta 1 / 1.5) and out of it (1.5, total
//                 internal reflection from 41.8 degrees): Schlick's
//                 approximation with the incident cosine (as Ray Tracing in
//                 One Weekend writes it, total internal reflection checked
//                 apart) against ours (the exact equations in float).
//   refract_critical / refract_grazing
//                 the refracted direction within 10^-k degrees of the
//                 critical angle (glass to air) and of grazing incidence (air
//                 to glass): worst angle (radians) from Snell's law in long
//                 double on the same float inputs, worst |length - 1|, and the
//                 share of wrong total-internal-reflection decisions; Ray
//                 Tracing in One Weekend's refract() against ours (integrators/dielectric.h).
//   box_case      false misses of the slab test where it divides by zero or
//                 the box is flat (axis-parallel rays, -0 components, rays in
//                 a face plane or starting on a face, zero-thickness boxes):
//                 the plain test on the exact box against ours.
//   box_far       false misses of the slab test: rays from distance D (1 to
//                 1e8) that hit a unit sphere at the origin (exact test) but
//                 whose box test, bounded by that hit's distance, rejects
//                 the box: the plain slab test on the exact bounds
//                 against ours (padded boxes, far distances widened, bvh/bvh.h).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>

#include "bvh/bvh.h"
#include "geometry/sphere.h"
#include "integrators/dielectric.h"
#include "math/aabb.h"
#include "math/offset.h"
#include "math/ray.h"

using namespace rt;

namespace {

// The textbook quadratic in float: t = -b - sqrt(b^2 - c) (origin outside).
bool naive_sphere(const glm::vec3& c, float r, const Ray& ray, float& t) {
    const glm::vec3 f = ray.origin - c;
    const float b = glm::dot(f, ray.dir), cc = glm::dot(f, f) - r * r;
    const float disc = b * b - cc;
    if (disc < 0.0f) return false;
    t = -b - std::sqrt(disc);
    if (t <= 0.0f) t = -b + std::sqrt(disc);
    return t > 0.0f;
}

// The near root in long double (the reference).
long double exact_sphere(const glm::vec3& c, float r, const Ray& ray) {
    const long double fx = (long double)ray.origin.x - c.x, fy = (long double)ray.origin.y - c.y,
                      fz = (long double)ray.origin.z - c.z;
    const long double dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
    const long double a = dx * dx + dy * dy + dz * dz, b = fx * dx + fy * dy + fz * dz;
    const long double cc = fx * fx + fy * fy + fz * fz - (long double)r * r;
    const long double disc = b * b - a * cc;
    if (disc < 0) return -1;
    const long double q = -b - std::copysign(std::sqrt(disc), b);
    return cc / q;  // near root when outside (c > 0, b < 0)
}

// The offset this renderer used before per-hit error bounds (Ray Tracing
// Gems ch. 6): 256 float ulps along the normal, or 1/65536 absolute within
// 1/32 of the origin.
glm::vec3 ulp_step_origin(const glm::vec3& p, const glm::vec3& n) {
    glm::vec3 out;
    for (int a = 0; a < 3; ++a) {
        const std::int32_t step = std::int32_t(256.0f * n[a]);
        const std::int32_t bits = std::bit_cast<std::int32_t>(p[a]);
        const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -step : step));
        out[a] = std::fabs(p[a]) < 1.0f / 32.0f ? p[a] + n[a] / 65536.0f : moved;
    }
    return out;
}

// Ray Tracing in One Weekend's refract() in float, with its total internal
// reflection test (eta sin > 1) apart: the method most small renderers copy.
bool naive_refract(const glm::vec3& uv, const glm::vec3& n, float eta, glm::vec3& out) {
    const float cos_theta = std::fmin(glm::dot(-uv, n), 1.0f);
    const float sin_theta = std::sqrt(1.0f - cos_theta * cos_theta);
    if (eta * sin_theta > 1.0f) return false;
    const glm::vec3 perp = eta * (uv + cos_theta * n);
    const glm::vec3 par = -std::sqrt(std::fabs(1.0f - glm::dot(perp, perp))) * n;
    out = perp + par;
    return true;
}

bool ours_sphere(const glm::vec3& c, float r, const Ray& ray, float& t) {
    return intersect_sphere(c, r, ray, INFINITY, t);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App cli{"rtstability: naive methods against ours where they fail, as CSV on stdout"};
    int rays = 2000;
    cli.add_option("--rays", rays, "rays per point (default 2000)")->check(CLI::Range(10, 10000000));
    CLI11_PARSE(cli, argc, argv);

    std::mt19937 rng(2026);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::printf("case,param,distance,method,worst,median,share\n");

    // Huge spheres: the hit distance's relative error against the radius.
    for (int e = 0; e <= 14; ++e) {
        const float r = std::pow(10.0f, float(e) / 2.0f);  // 1 to 1e7
        const glm::vec3 c(0.0f, -r, 0.0f);                 // the top of the sphere at the origin
        std::vector<double> naive, ours;
        for (int i = 0; i < rays; ++i) {
            // 10 units above the top, whatever the radius, aimed within half a radius of it.
            const glm::vec3 o(u(rng) * 10.0f, 10.0f, u(rng) * 10.0f);
            const float reach = 0.5f * std::min(r, 10.0f);
            const glm::vec3 d = glm::normalize(glm::vec3(u(rng) * reach, 0.0f, u(rng) * reach) - o);
            const Ray ray{o, d};
            const long double exact = exact_sphere(c, r, ray);
            if (!(exact > 0)) continue;
            float t;
            naive.push_back(naive_sphere(c, r, ray, t) ? double(std::fabs((long double)t - exact) / exact) : 1.0);
            ours.push_back(ours_sphere(c, r, ray, t) ? double(std::fabs((long double)t - exact) / exact) : 1.0);
        }
        if (ours.empty()) continue;  // no ray met the sphere (cannot happen as aimed; guards the indexing)
        for (auto* v : {&naive, &ours}) {
            std::sort(v->begin(), v->end());
            std::printf("huge_sphere,%g,10,%s,%.4g,%.4g,\n", double(r), v == &naive ? "textbook float" : "ours",
                        v->back(), (*v)[v->size() / 2]);
        }
    }

    // Fresnel reflectance against the angle of incidence.
    for (float eta : {1.0f / 1.5f, 1.5f}) {
        for (int deg10 = 0; deg10 <= 900; deg10 += 5) {
            const long double th = (long double)deg10 / 10.0L * 3.14159265358979323846L / 180.0L;
            const long double ci = std::cos(th), s2 = (long double)eta * eta * (1.0L - ci * ci);
            long double exact = 1.0L;
            if (s2 < 1.0L) {
                const long double ct = std::sqrt(1.0L - s2);
                const long double rs = (eta * ci - ct) / (eta * ci + ct), rp = (ci - eta * ct) / (ci + eta * ct);
                exact = 0.5L * (rs * rs + rp * rp);
            }
            const float cos_i = float(ci);
            const float ours = fresnel_dielectric(cos_i, eta);
            // Schlick with the incident cosine; 1 where Snell has no solution.
            float schlick = 1.0f;
            if (eta * eta * (1.0f - cos_i * cos_i) < 1.0f) {
                const float r0 =
                    ((1.0f - 1.0f / eta) / (1.0f + 1.0f / eta)) * ((1.0f - 1.0f / eta) / (1.0f + 1.0f / eta));
                schlick = r0 + (1.0f - r0) * std::pow(1.0f - cos_i, 5.0f);
            }
            std::printf("fresnel,%g,%g,Schlick (incident cosine),%.4g,,\n", deg10 / 10.0, double(eta),
                        double(std::fabs((long double)schlick - exact)));
            std::printf("fresnel,%g,%g,ours,%.4g,,\n", deg10 / 10.0, double(eta),
                        double(std::fabs((long double)ours - exact)));
        }
    }

    // Far rays and the boxes of what they hit.
    {
        const Aabb exact_box{glm::vec3(-1.0f), glm::vec3(1.0f)};
        const Aabb padded = exact_box.padded();
        for (int e = 0; e <= 16; ++e) {
            const float dist = std::pow(10.0f, float(e) / 2.0f);  // 1 to 1e8
            int hits = 0, naive_miss = 0, ours_miss = 0;
            for (int i = 0; i < rays; ++i) {
                const glm::vec3 from =
                    glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f)) * (dist + 2.0f);
                // Aimed at a point near the sphere's silhouette, where box and sphere nearly touch.
                const glm::vec3 at = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f)) * 0.999f;
                const Ray ray{from, glm::normalize(at - from)};
                float t;
                if (!intersect_sphere(glm::vec3(0.0f), 1.0f, ray, INFINITY, t)) continue;
                ++hits;
                // A false miss: the box rejects the ray with the hit's own distance as the bound (as a
                // traversal does once that hit is the closest so far), so the hit is not found again.
                const glm::vec3 inv = 1.0f / ray.dir;
                if (intersect_aabb(exact_box, ray.origin, inv, t) == INFINITY) ++naive_miss;
                if (intersect_aabb(padded, ray.origin, inv, t * box_widen, box_widen) == INFINITY) ++ours_miss;
            }
            if (hits == 0) continue;
            std::printf("box_far,1,%g,plain slab test,,,%.4g\n", double(dist), double(naive_miss) / hits);
            std::printf("box_far,1,%g,ours,,,%.4g\n", double(dist), double(ours_miss) / hits);
        }
    }

    // Refraction near the critical angle and at grazing incidence: the
    // refracted direction against Snell's law in long double on the same
    // float inputs, at angles 10^-k degrees below the critical angle (glass
    // to air, eta 1.5) and below 90 degrees (air to glass).
    for (int side = 0; side < 2; ++side) {
        const float eta = side == 0 ? 1.5f : 1.0f / 1.5f;
        const long double limit = side == 0 ? std::asin(1.0L / 1.5L) : 3.14159265358979323846L / 2.0L;
        for (int e = -1; e >= -7; --e) {
            const long double below = std::pow(10.0L, (long double)e) * 3.14159265358979323846L / 180.0L;
            double worst[2] = {0, 0}, worst_len[2] = {0, 0};
            int wrong_tir[2] = {0, 0}, n = 0;
            for (int i = 0; i < rays; ++i) {
                // The angle within `below` of the limit, the plane of incidence turned at random.
                const long double th = limit - below * (0.5L + 0.5L * (long double)u(rng));
                const glm::vec3 nrm = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
                glm::vec3 tangent = glm::normalize(
                    glm::cross(nrm, glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f))));
                const glm::vec3 d = glm::normalize(float(std::sin(th)) * tangent - float(std::cos(th)) * nrm);
                // The exact refraction of these float d and n.
                const long double dx = d.x, dy = d.y, dz = d.z, nx = nrm.x, ny = nrm.y, nz = nrm.z;
                const long double dl = std::sqrt(dx * dx + dy * dy + dz * dz),
                                  nl = std::sqrt(nx * nx + ny * ny + nz * nz);
                const long double ci = -(dx * nx + dy * ny + dz * nz) / (dl * nl);
                const long double s2 = (long double)eta * eta * (1.0L - ci * ci);
                if (!(ci > 0)) continue;
                ++n;
                const bool tir = s2 >= 1.0L;
                long double ex = 0, ey = 0, ez = 0;
                if (!tir) {
                    const long double ct = std::sqrt(1.0L - s2), k = eta * ci - ct;
                    ex = eta * dx / dl + k * nx / nl;
                    ey = eta * dy / dl + k * ny / nl;
                    ez = eta * dz / dl + k * nz / nl;
                }
                for (int m = 0; m < 2; ++m) {
                    glm::vec3 t;
                    const bool ok = m == 0 ? naive_refract(d, nrm, eta, t) : refract(d, nrm, eta, t);
                    if (ok == tir) {
                        ++wrong_tir[m];
                        continue;
                    }
                    if (!ok) continue;
                    const long double tl =
                        std::sqrt((long double)t.x * t.x + (long double)t.y * t.y + (long double)t.z * t.z);
                    const long double c = (t.x * ex + t.y * ey + t.z * ez) / tl;
                    const double ang = double(std::atan2(std::sqrt(std::fmax(0.0L, 1.0L - c * c)), c));
                    worst[m] = std::max(worst[m], std::isfinite(ang) ? ang : 1e9);
                    worst_len[m] = std::max(worst_len[m], double(std::fabs(tl - 1.0L)));
                }
            }
            if (n == 0) continue;
            for (int m = 0; m < 2; ++m) {
                const char* method = m == 0 ? "Ray Tracing in One Weekend" : "ours";
                const char* where = side == 0 ? "critical" : "grazing";
                std::printf("refract_%s,%g,%g,%s,%.4g,%.4g,%.4g\n", where, std::pow(10.0, e), double(eta), method,
                            worst[m], worst_len[m], double(wrong_tir[m]) / n);
            }
        }
    }

    // Boxes: rays that meet the box in exact arithmetic (touching counts), in
    // the situations where the slab test divides by zero or the box is flat.
    // The plain slab test on the exact box against ours (the padded box and
    // widened far distances the BVH stores and uses).
    {
        const Aabb cube{glm::vec3(-1.0f), glm::vec3(1.0f)};
        const Aabb flat{glm::vec3(-1.0f, 0.0f, -1.0f), glm::vec3(1.0f, 0.0f, 1.0f)};  // a floor rectangle's box
        auto pick = [&](float a) { return u(rng) < 0.0f ? -a : a; };
        struct Situation {
            const char* name;
            const Aabb* box;
        };
        const Situation cases[] = {
            {"axis-parallel: inside the slabs", &cube},       {"axis-parallel: in a face plane", &cube},
            {"-0 and +0 components: in a face plane", &cube}, {"starting on a face", &cube},
            {"zero-thickness box: crossing it", &flat},       {"zero-thickness box: in its plane", &flat}};
        for (int k = 0; k < 6; ++k) {
            int naive_miss = 0, ours_miss = 0;
            for (int i = 0; i < rays; ++i) {
                glm::vec3 o, d;
                switch (k) {
                    case 0:
                        o = {u(rng), u(rng), -5.0f};
                        d = {0.0f, 0.0f, 1.0f};
                        break;
                    case 1:
                        o = {pick(1.0f), u(rng), -5.0f};
                        d = {0.0f, 0.0f, 1.0f};
                        break;
                    case 2:
                        o = {pick(1.0f), pick(1.0f), pick(5.0f)};
                        d = {pick(0.0f), pick(0.0f), o.z > 0 ? -1.0f : 1.0f};
                        break;
                    case 3: {
                        o = {pick(1.0f), u(rng), u(rng)};
                        d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
                        break;
                    }
                    case 4: {
                        const glm::vec3 at(u(rng), 0.0f, u(rng));
                        o = glm::vec3(u(rng) * 4.0f, pick(3.0f), u(rng) * 4.0f);
                        d = glm::normalize(at - o);
                        break;
                    }
                    default: {
                        o = {u(rng) * 3.0f, 0.0f, -3.0f};
                        const glm::vec3 at(u(rng), 0.0f, u(rng));
                        d = glm::normalize(at - o);
                        d.y = 0.0f;
                        break;
                    }
                }
                // The same situation about each axis in turn (the plain test's
                // min/max order treats a NaN slab differently on each).
                const int shift = i % 3;
                auto turn = [shift](glm::vec3 v) {
                    return glm::vec3(v[shift], v[(shift + 1) % 3], v[(shift + 2) % 3]);
                };
                const Aabb box{turn(cases[k].box->lo), turn(cases[k].box->hi)};
                o = turn(o);
                d = turn(d);
                const glm::vec3 inv = 1.0f / d;
                if (intersect_aabb(box, o, inv, INFINITY) == INFINITY) ++naive_miss;
                if (intersect_aabb(box.padded(), o, inv, INFINITY, box_widen) == INFINITY) ++ours_miss;
            }
            std::printf("box_case,%d,%s,plain slab test,,,%.4g\n", k, cases[k].name, double(naive_miss) / rays);
            std::printf("box_case,%d,%s,ours,,,%.4g\n", k, cases[k].name, double(ours_miss) / rays);
        }
    }

    // Rays leaving a surface: acne and leaks against the scene's scale.
    for (float far : {0.0f, 1e3f}) {
        for (int e = -8; e <= 12; ++e) {
            const float s = std::pow(10.0f, float(e) / 2.0f);  // 1e-4 to 1e6
            const glm::vec3 c(far * s, 0.5f * s, 0.0f);        // the centre `far` radii from the origin
            const float shell = s * 1.001f;                    // a thin gap of 1e-3 s outside the surface
            int acne[3] = {0, 0, 0}, leak[3] = {0, 0, 0}, n = 0;
            double thinnest[3] = {0, 0,
                                  0};  // the largest step off the surface, in ulps of the point's largest coordinate
            for (int i = 0; i < rays; ++i) {
                const glm::vec3 nrm = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
                // A hit as the renderer makes it: a ray from outside toward c + s n, and its surface point.
                const glm::vec3 eye = c + 3.0f * s * nrm + s * glm::vec3(u(rng), u(rng), u(rng));
                const Ray cam{eye, glm::normalize(c + s * nrm - eye)};
                Hit h;
                float th;
                if (!intersect_sphere(c, s, cam, INFINITY, th)) continue;
                h.t = th;
                const SurfacePoint sp = sphere_surface(c, s, cam, h, 0);
                // A direction leaving outward (cosine-like), as a shadow or reflection ray.
                const glm::vec3 out = glm::normalize(sp.n + 0.9f * glm::vec3(u(rng), u(rng), u(rng)));
                if (glm::dot(out, sp.n) <= 0.05f) continue;
                ++n;
                const glm::vec3 origins[3] = {sp.p + 1e-4f * sp.n, ulp_step_origin(sp.p, sp.n),
                                              offset_origin(sp.p, sp.n, sp.err)};
                const float m_abs = std::fmax(std::fabs(sp.p.x), std::fmax(std::fabs(sp.p.y), std::fabs(sp.p.z)));
                const double ulp = double(std::nextafter(m_abs, INFINITY) - m_abs);
                for (int m = 0; m < 3; ++m) {
                    const Ray ray{origins[m], out};
                    float t;
                    // Acne: the ray hits the sphere it leaves (the exact test, as the renderer's).
                    if (intersect_sphere_exact(c, s, ray, INFINITY, t)) ++acne[m];
                    // Leak: the origin already lies beyond the shell, so the ray misses the gap's far wall.
                    const double dist = glm::length(glm::dvec3(origins[m]) - glm::dvec3(c));
                    if (dist >= double(shell)) ++leak[m];
                    thinnest[m] = std::max(thinnest[m], (dist - double(s)) / ulp);
                }
            }
            if (n == 0) continue;
            for (int m = 0; m < 3; ++m) {
                const char* method = m == 0 ? "fixed epsilon 1e-4" : m == 1 ? "ulp step (before)" : "ours";
                std::printf("acne,%g,%g,%s,,,%.4g\n", double(s), double(far * s), method, double(acne[m]) / n);
                std::printf("leak,%g,%g,%s,,,%.4g\n", double(s), double(far * s), method, double(leak[m]) / n);
                std::printf("gap_ulps,%g,%g,%s,%.4g,,\n", double(s), double(far * s), method, thinnest[m]);
            }
        }
    }
    return 0;
}
