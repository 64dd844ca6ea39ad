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
//                 it (a thin gap skipped). Fixed epsilon 1e-4 along the normal
//                 against our offsets (offset.h).
//   fresnel       the reflectance's error against the exact Fresnel equations
//                 in long double, against the angle of incidence (0 to 90
//                 degrees), into glass (eta 1 / 1.5) and out of it (1.5, total
//                 internal reflection from 41.8 degrees): Schlick's
//                 approximation with the incident cosine (as Ray Tracing in
//                 One Weekend writes it, total internal reflection checked
//                 apart) against ours (the exact equations in float).
//   box_far       false misses of the slab test: rays from distance D (1 to
//                 1e8) that hit a unit sphere at the origin (exact test) but
//                 whose box test, bounded by that hit's distance, rejects
//                 the box: the plain slab test on the exact bounds
//                 against ours (padded boxes, far distances widened, bvh.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>

#include "aabb.h"
#include "bvh.h"
#include "dielectric.h"
#include "offset.h"
#include "ray.h"
#include "sphere.h"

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

bool ours_sphere(const glm::vec3& c, float r, const Ray& ray, float& t) { return intersect_sphere(c, r, ray, INFINITY, t); }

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
                const float r0 = ((1.0f - 1.0f / eta) / (1.0f + 1.0f / eta)) * ((1.0f - 1.0f / eta) / (1.0f + 1.0f / eta));
                schlick = r0 + (1.0f - r0) * std::pow(1.0f - cos_i, 5.0f);
            }
            std::printf("fresnel,%g,%g,Schlick (incident cosine),%.4g,,\n", deg10 / 10.0, double(eta),
                        double(std::fabs((long double)schlick - exact)));
            std::printf("fresnel,%g,%g,ours,%.4g,,\n", deg10 / 10.0, double(eta), double(std::fabs((long double)ours - exact)));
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
                const glm::vec3 from = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f)) * (dist + 2.0f);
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

    // Rays leaving a surface: acne and leaks against the scene's scale.
    for (float far : {0.0f, 1e3f}) {
        for (int e = -8; e <= 12; ++e) {
            const float s = std::pow(10.0f, float(e) / 2.0f);  // 1e-4 to 1e6
            const glm::vec3 c(far * s, 0.5f * s, 0.0f);          // the centre `far` radii from the origin
            const float shell = s * 1.001f;                      // a thin gap of 1e-3 s outside the surface
            int acne[2] = {0, 0}, leak[2] = {0, 0}, n = 0;
            for (int i = 0; i < rays; ++i) {
                glm::vec3 dir = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
                // A point on the sphere: the float rounding of c + s n, as a hit would give.
                const glm::vec3 nrm = dir;
                const glm::vec3 p = c + s * nrm;
                // A direction leaving outward (cosine-like), as a shadow or reflection ray.
                glm::vec3 out = glm::normalize(nrm + 0.9f * glm::vec3(u(rng), u(rng), u(rng)));
                if (glm::dot(out, nrm) <= 0.05f) continue;
                ++n;
                const glm::vec3 origins[2] = {p + 1e-4f * nrm, offset_origin(p, nrm)};
                for (int m = 0; m < 2; ++m) {
                    const Ray ray{origins[m], out};
                    float t;
                    // Acne: the ray hits the sphere it leaves (float exact test, as the renderer's).
                    if (intersect_sphere_exact(c, s, ray, INFINITY, t)) ++acne[m];
                    // Leak: the origin already lies beyond the shell, so the ray misses the gap's far wall.
                    const double dist = glm::length(glm::dvec3(origins[m]) - glm::dvec3(c));
                    if (dist >= double(shell)) ++leak[m];
                }
            }
            if (n == 0) continue;
            for (int m = 0; m < 2; ++m) {
                const char* method = m == 0 ? "fixed epsilon 1e-4" : "ours";
                std::printf("acne,%g,%g,%s,,,%.4g\n", double(s), double(far * s), method, double(acne[m]) / n);
                std::printf("leak,%g,%g,%s,,,%.4g\n", double(s), double(far * s), method, double(leak[m]) / n);
            }
        }
    }
    return 0;
}
