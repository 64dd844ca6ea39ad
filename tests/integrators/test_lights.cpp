// Area lights against closed forms: Lambert's polygon formula for rectangles
// (clipped to the horizon, and minus an occluder's projection for an exact
// penumbra), pi L sin^2(alpha) cos(theta) for spheres, a quadrature where a
// sphere is partly below the horizon; both sampling strategies; the error's
// slope against the sample count; the point-light limit; visibility.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "helpers.h"
#include "integrators/integrator.h"
#include "integrators/testing.h"
#include "integrators/whitted.h"
#include "io/names.h"
#include "sampling/sampler.h"

using namespace rt;

namespace {

using test::pi;

using Polygon = std::vector<glm::dvec3>;

// Lambert's formula: the irradiance at x (normal n) from a convex polygon of
// uniform radiance L, E = L / 2 sum_i angle(v_i, v_i+1) (n . unit(v_i x v_i+1)),
// v_i the unit directions to the vertices. The whole polygon must be above
// the horizon (clip it first).
double lambert(const Polygon& poly, const glm::dvec3& x, const glm::dvec3& n, double L) {
    double sum = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec3 a = glm::normalize(poly[i] - x), b = glm::normalize(poly[(i + 1) % poly.size()] - x);
        const glm::dvec3 c = glm::cross(a, b);
        const double len = glm::length(c);
        if (len == 0.0) continue;
        sum += std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * glm::dot(n, c / len);
    }
    return L / 2.0 * std::abs(sum);
}

// Sutherland-Hodgman: the part of poly where dot(p - o, m) >= 0.
Polygon clip(const Polygon& poly, const glm::dvec3& o, const glm::dvec3& m) {
    Polygon out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec3 a = poly[i], b = poly[(i + 1) % poly.size()];
        const double da = glm::dot(a - o, m), db = glm::dot(b - o, m);
        if (da >= 0.0) out.push_back(a);
        if ((da >= 0.0) != (db >= 0.0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
    return out;
}

Polygon rect_polygon(const glm::vec3& c, const glm::vec3& e1, const glm::vec3& e2) {
    const glm::dvec3 p(c), a(e1), b(e2);
    return {p, p + a, p + a + b, p + b};
}

// The polygon's interior half-planes (in its own plane, normal pn): clips
// another polygon in that plane to the inside of this convex one.
Polygon intersect(const Polygon& poly, const Polygon& convex, const glm::dvec3& pn) {
    Polygon out = poly;
    for (std::size_t i = 0; i < convex.size() && !out.empty(); ++i) {
        const glm::dvec3 a = convex[i], b = convex[(i + 1) % convex.size()];
        glm::dvec3 inward = glm::cross(pn, b - a);
        const glm::dvec3 centre = (convex[0] + convex[2]) * 0.5;
        if (glm::dot(centre - a, inward) < 0.0) inward = -inward;
        out = clip(out, a, inward);
    }
    return out;
}

struct Estimate {
    double mean = 0.0, stderr_ = 0.0, rmse = 0.0;
};

// The renderer's own estimator (direct_light: n stratified samples per
// light) at sp for a white surface, times pi: the irradiance. seeds
// independent keys; rmse against exact when given.
Estimate estimate(const Scene& s, const SurfacePoint& sp, int n, LightStrategy strategy, int seeds,
                  double exact = 0.0) {
    RenderSettings p;
    p.light_samples = n;
    p.light_strategy = strategy;
    std::vector<double> v;
    for (int k = 0; k < seeds; ++k) {
        RayStats st;
        v.push_back(double(direct_light(s, p, sp, PathKey{hash(0x5eed, std::uint64_t(k)), 0}, Media{}, st).x) * pi);
    }
    Estimate e;
    for (double x : v) e.mean += x / double(seeds);
    double var = 0.0;
    for (double x : v) {
        var += (x - e.mean) * (x - e.mean) / double(seeds - 1);
        e.rmse += (x - exact) * (x - exact) / double(seeds);
    }
    e.stderr_ = std::sqrt(var / double(seeds));
    e.rmse = std::sqrt(e.rmse);
    return e;
}

// The same, with n independent uniform samples (no stratification).
double independent_rmse(const Scene& s, const SurfacePoint& sp, int n, int seeds, double exact) {
    RenderSettings p;
    double sum = 0.0;
    for (int k = 0; k < seeds; ++k) {
        RayStats st;
        glm::vec3 e(0.0f);
        for (int j = 0; j < n; ++j) {
            const std::uint64_t h = hash(std::uint64_t(k) * 7919 + 3, std::uint64_t(j));
            const glm::vec2 u(to_unit_float(h), to_unit_float(mix64(h)));
            e +=
                sample_area_light(s, p, s.area_lights[0], sp, sp.p + 1e-4f * sp.n, u, LightStrategy::Area, Media{}, st);
        }
        const double x = double(e.x) / n;
        sum += (x - exact) * (x - exact);
    }
    return std::sqrt(sum / seeds);
}

SurfacePoint point_at(glm::vec3 p, glm::vec3 n) {
    SurfacePoint sp;
    sp.p = p;
    sp.n = glm::normalize(n);
    sp.ns = sp.n;
    return sp;
}

// Least-squares slope of log(rmse) against log(n).
double slope(const std::vector<int>& ns, const std::vector<double>& rmse) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = double(ns.size());
    for (std::size_t i = 0; i < ns.size(); ++i) {
        const double x = std::log(double(ns[i])), y = std::log(rmse[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

constexpr LightStrategy strategies[] = {LightStrategy::Area, LightStrategy::SolidAngle};

// A 2 x 1.5 light at height 3 facing down, radiance 2.
test::Loaded rect_scene() {
    test::Loaded s;
    s.add_light(Rect({-1.0f, 3.0f, -0.75f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.5f}), glm::vec3(2.0f));
    s.prepare(s.render);
    return s;
}

}  // namespace

TEST(AreaLights, RectangleFacesTheSideOfItsEdgesCross) {
    const Rect r({-1.0f, 3.0f, -0.75f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.5f});
    EXPECT_EQ(r.normal, glm::vec3(0, -1, 0));
    EXPECT_FLOAT_EQ(r.area(), 3.0f);
}

// The solid angle of the spherical rectangle (Rect::spherical) against the
// closed form sum of +- atan(x y / (h r)) over the corners, in long double,
// from near to 10^6 sizes away, on and off axis. Ureña et al.'s form, four
// corner angles by acos summed less 2 pi, left 9e-5 of it at 10^6 (its
// digits cancel against 2 pi); the two triangles' Van Oosterom-Strackee
// halves keep them.
TEST(AreaLights, RectangleSolidAngleKeepsItsDigitsFarAway) {
    const Rect r({0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});  // normal +z
    auto exact = [](long double px, long double py, long double h) {
        auto f = [&](long double x, long double y) {
            return std::atan(x * y / (h * std::sqrt(x * x + y * y + h * h)));
        };
        const long double x0 = -px, x1 = 1 - px, y0 = -py, y1 = 1 - py;
        return f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0);
    };
    int cases = 0;
    for (const float h : {0.01f, 0.5f, 3.0f, 100.0f, 1e4f, 1e6f})
        for (const glm::vec2 foot : {glm::vec2(0.5f, 0.5f), glm::vec2(0.1f, 0.9f), glm::vec2(7.0f, -3.0f)})
            for (const float side : {1.0f, -1.0f}) {  // in front and behind: the same solid angle
                const glm::vec3 p(foot.x, foot.y, side * h);
                const double want = double(exact(p.x, p.y, std::fabs(p.z)));
                const double got = r.spherical(p).solid_angle;
                EXPECT_NEAR(got, want, 1e-12 * want) << "at " << p.x << ", " << p.y << ", " << p.z;
                EXPECT_EQ(r.behind(p), side < 0.0f);
                ++cases;
            }
    EXPECT_EQ(cases, 36);
    // In its plane: no solid angle, and not behind (a point there is lit by neither side).
    EXPECT_EQ(r.spherical({0.5f, 0.5f, 0.0f}).solid_angle, 0.0);
    EXPECT_FALSE(r.behind({0.5f, 0.5f, 0.0f}));
    EXPECT_FALSE(r.behind({0.5f, 0.5f, -1e-9f}));  // within rounding of the plane
}

// On axis, off axis, and partly below the horizon (a tilted receiver):
// the mean of 32 seeds within 3 standard errors of Lambert's formula, both strategies.
TEST(AreaLights, RectangleIrradianceMatchesLambertsPolygonFormula) {
    const test::Loaded s = rect_scene();
    const Polygon light = rect_polygon({-1.0f, 3.0f, -0.75f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.5f});
    struct Case {
        glm::vec3 p, n;
        const char* what;
    };
    const Case cases[] = {{{0, 0, 0}, {0, 1, 0}, "on axis"},
                          {{2.5f, 0.5f, 1.0f}, {0, 1, 0}, "off axis"},
                          {{0.3f, 1.5f, 0.2f}, {1, 0.3f, 0}, "partly below the horizon"}};
    for (const Case& c : cases) {
        const SurfacePoint sp = point_at(c.p, c.n);
        const Polygon above = clip(light, glm::dvec3(sp.p), glm::dvec3(sp.n));
        const double exact = lambert(above, glm::dvec3(sp.p), glm::dvec3(sp.n), 2.0);
        ASSERT_GT(exact, 0.01) << c.what;
        for (LightStrategy st : strategies) {
            const Estimate e = estimate(s, sp, 16, st, 32, exact);
            EXPECT_NEAR(e.mean, exact, std::max(3.0 * e.stderr_, 1e-6 * exact)) << c.what << ", " << name(st);
        }
    }
}

TEST(AreaLights, SphereIrradianceMatchesTheConeFormulaAndAQuadrature) {
    test::Loaded s;
    const glm::vec3 centre(0.5f, 4.0f, 0.0f);
    const float radius = 1.2f, L = 3.0f;
    s.add_light(Sphere(centre, radius), glm::vec3(L));
    s.prepare(s.render);
    // Wholly above the horizon: pi L sin^2(alpha) cos(theta).
    for (const glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0.3f, 1, 0.2f)}) {
        const SurfacePoint sp = point_at({0, 0, 0}, n);
        const glm::dvec3 to = glm::dvec3(centre) - glm::dvec3(sp.p);
        const double d = glm::length(to), sin2 = double(radius) * radius / (d * d);
        const double cos_t = glm::dot(glm::dvec3(sp.n), to / d);
        ASSERT_LE(std::acos(cos_t), pi / 2 - std::asin(std::sqrt(sin2)));
        const double exact = pi * L * sin2 * cos_t;
        for (LightStrategy st : strategies) {
            const Estimate e = estimate(s, sp, 16, st, 32, exact);
            EXPECT_NEAR(e.mean, exact, std::max(3.0 * e.stderr_, 1e-5 * exact)) << name(st);
        }
    }
    // Partly below the horizon: a midpoint quadrature over the sphere's
    // surface, L cos_s+ cos_l+ / d^2 dA over the points that face x.
    const SurfacePoint sp = point_at({0, 0, 0}, {1, 0.15f, 0});
    const int steps = 1500;
    double exact = 0.0;
    for (int i = 0; i < steps; ++i)
        for (int j = 0; j < 2 * steps; ++j) {
            const double th = (i + 0.5) * pi / steps, ph = (j + 0.5) * pi / steps;
            const glm::dvec3 nn(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            const glm::dvec3 q = glm::dvec3(centre) + double(radius) * nn;
            const glm::dvec3 w = q - glm::dvec3(sp.p);
            const double d2 = glm::dot(w, w);
            const double cs = glm::dot(glm::dvec3(sp.n), w) / std::sqrt(d2), cl = -glm::dot(nn, w) / std::sqrt(d2);
            if (cs > 0 && cl > 0)
                exact += L * cs * cl / d2 * double(radius) * radius * std::sin(th) * (pi / steps) * (pi / steps);
        }
    for (LightStrategy st : strategies) {
        const Estimate e = estimate(s, sp, 64, st, 32, exact);
        EXPECT_NEAR(e.mean, exact, std::max(3.0 * e.stderr_, 2e-4 * exact)) << name(st);
    }
}

// A sphere light's direct light at every scale: the same cone of light
// (radius s, three radii above the point) gives the same irradiance, pi L / 9,
// for s from 1 to 3e19. Before, it fell to 0 past about 3e18 with area
// sampling (1 / area below float's normal range, then its area overflowing)
// and 1e19 with solid-angle sampling (the squared distance overflowing),
// while bounce rays still saw the light.
TEST(AreaLights, ASphereLightsLightHoldsAtEveryScale) {
    const SurfacePoint sp = point_at({0, 0, 0}, {0, 1, 0});
    for (const LightStrategy strategy : {LightStrategy::Area, LightStrategy::SolidAngle}) {
        double at_one = 0.0;
        for (const double scale : {1.0, 1e10, 1e18, 1e19, 3e19}) {
            char text[256];
            std::snprintf(text, sizeof text,
                          "[[light]]\ntype = \"sphere\"\ncenter = [0, %.17g, 0]\nradius = %.17g\nradiance = 9\n",
                          3.0 * scale, scale);
            const test::Loaded s = test::scene_from(text);
            RenderSettings p;
            RayStats st;
            double e = 0.0;
            const int n = 4096;
            for (int j = 0; j < n; ++j) {
                const std::uint64_t h = hash(std::uint64_t(j) * 7919 + 3, std::uint64_t(j));
                const glm::vec2 u(to_unit_float(h), to_unit_float(mix64(h)));
                e += double(sample_area_light(s, p, s.area_lights[0], sp, sp.p, u, strategy, Media{}, st).x);
            }
            e /= n;
            if (scale == 1.0) at_one = e;
            EXPECT_NEAR(e, at_one, 1e-3 * at_one) << name(strategy) << " at scale " << scale;
            // pi L / 9 = pi: within the estimate's noise (area sampling wastes the far half).
            EXPECT_NEAR(e, std::numbers::pi, 0.1) << name(strategy) << " at scale " << scale;
        }
    }
}

// A square occluder parallel to a square light: the unoccluded part of the
// light is the light minus the occluder's projection from the receiver onto
// the light's plane, E = E(light) - E(light and projection).
TEST(AreaLights, PenumbraUnderAParallelOccluderIsExact) {
    test::Loaded s;
    s.materials.push_back({});
    s.add_light(Rect({-1.0f, 4.0f, -1.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f}), glm::vec3(1.0f));
    auto occ =
        std::make_unique<Rect>(glm::vec3(0.3f, 2.0f, -0.4f), glm::vec3(0.8f, 0.0f, 0.0f), glm::vec3(0.0f, 0.0f, 0.8f));
    s.add(std::move(occ));
    s.prepare(s.render);
    const Polygon light = rect_polygon({-1.0f, 4.0f, -1.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f});
    const glm::dvec3 up(0, 1, 0);
    for (const glm::vec3 x : {glm::vec3(0.2f, 0, 0), glm::vec3(0.9f, 0, 0.1f), glm::vec3(-0.5f, 0, 0.3f)}) {
        const glm::dvec3 xd(x);
        Polygon shadow;  // the occluder's corners projected from x onto the plane y = 4
        for (const glm::dvec3 c : rect_polygon({0.3f, 2.0f, -0.4f}, {0.8f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.8f}))
            shadow.push_back(xd + (c - xd) * ((4.0 - xd.y) / (c.y - xd.y)));
        const Polygon covered = intersect(light, shadow, up);
        const double exact = lambert(light, xd, up, 1.0) - (covered.size() >= 3 ? lambert(covered, xd, up, 1.0) : 0.0);
        for (LightStrategy st : strategies) {
            const Estimate e = estimate(s, point_at(x, up), 64, st, 32, exact);
            EXPECT_NEAR(e.mean, exact, std::max(3.0 * e.stderr_, 1e-5)) << x.x << ", " << name(st);
        }
    }
}

// The error's slope against n over fully stratified counts (n = m^2): -1 for
// an unoccluded light, -0.75 across a shadow edge, -0.5 for independent
// samples, each within 0.1 (measured -0.996 and -0.991, -0.755 and -0.748
// for area and solid angle, -0.525); the renderer's estimator, 128 seeds.
TEST(AreaLights, ErrorFallsWithTheSampleCountAsStratificationPredicts) {
    const std::vector<int> ns{4, 16, 64, 256, 1024};
    const int seeds = 128;
    // Unoccluded.
    {
        const test::Loaded s = rect_scene();
        const SurfacePoint sp = point_at({0.4f, 0, 0.3f}, {0, 1, 0});
        const double exact = lambert(rect_polygon({-1.0f, 3.0f, -0.75f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.5f}),
                                     glm::dvec3(sp.p), glm::dvec3(sp.n), 2.0);
        for (LightStrategy st : strategies) {
            std::vector<double> e;
            for (int n : ns) e.push_back(estimate(s, sp, n, st, seeds, exact).rmse);
            std::printf("slope unoccluded, %s: %.3f\n", name(st), slope(ns, e));
            EXPECT_NEAR(slope(ns, e), -1.0, 0.1) << "unoccluded, " << name(st);
        }
        std::vector<double> e;
        for (int n : ns) e.push_back(independent_rmse(s, sp, n, seeds, exact));
        std::printf("slope independent: %.3f\n", slope(ns, e));
        EXPECT_NEAR(slope(ns, e), -0.5, 0.1) << "independent samples";
    }
    // A shadow edge across the light, at an angle to its sides: the occluder
    // is a large square turned by 30 degrees, covering part of the light.
    {
        test::Loaded s;
        s.materials.push_back({});
        s.add_light(Rect({-1.0f, 4.0f, -1.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f}), glm::vec3(1.0f));
        // Seen from the receiver at the origin its edge crosses the light
        // along the line through (0.2, 4, 0) at 30 degrees to x.
        const float c = std::cos(0.5236f), sn = std::sin(0.5236f);
        const glm::vec3 e1(4 * c, 0, 4 * sn), e2(-4 * sn, 0, 4 * c);
        const glm::vec3 corner(0.5f * (0.2f - 4 * c), 2.0f, 0.5f * (-4 * sn));
        s.add(std::make_unique<Rect>(corner, e1, e2));
        s.prepare(s.render);
        const SurfacePoint sp = point_at({0, 0, 0}, {0, 1, 0});
        const Estimate ref = estimate(s, sp, 4096, LightStrategy::Area, 64);
        const glm::dvec3 xd(0.0), up(0, 1, 0);
        Polygon shadow;
        for (const glm::dvec3 q : rect_polygon(corner, e1, e2)) shadow.push_back(xd + (q - xd) * (4.0 / q.y));
        const Polygon light = rect_polygon({-1.0f, 4.0f, -1.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f});
        const Polygon covered = intersect(light, shadow, up);
        const double exact = lambert(light, xd, up, 1.0) - lambert(covered, xd, up, 1.0);
        ASSERT_GT(exact, 0.1 * lambert(light, xd, up, 1.0));  // a real penumbra: partly lit
        ASSERT_LT(exact, 0.9 * lambert(light, xd, up, 1.0));
        EXPECT_NEAR(ref.mean, exact, std::max(3.0 * ref.stderr_, 1e-5));
        for (LightStrategy st : strategies) {
            std::vector<double> e;
            for (int n : ns) e.push_back(estimate(s, sp, n, st, seeds, exact).rmse);
            std::printf("slope shadow edge, %s: %.3f\n", name(st), slope(ns, e));
            EXPECT_NEAR(slope(ns, e), -0.75, 0.1) << "shadow edge, " << name(st);
        }
    }
}

// Large and near: the solid-angle strategy has the lower error at equal samples.
TEST(AreaLights, SolidAngleSamplingBeatsAreaSamplingForLargeNearLights) {
    test::Loaded s;
    s.add_light(Rect({-3.0f, 0.5f, -3.0f}, {6.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 6.0f}), glm::vec3(1.0f));
    test::Loaded sph;
    sph.add_light(Sphere({0.0f, 1.6f, 0.0f}, 1.5f), glm::vec3(1.0f));
    s.prepare(s.render);
    sph.prepare(sph.render);
    const SurfacePoint sp = point_at({0.3f, 0, 0.2f}, {0, 1, 0});
    for (const Scene* sc : {&s, &sph}) {
        const double exact = estimate(*sc, sp, 4096, LightStrategy::SolidAngle, 16).mean;
        for (int n : {1, 4, 16, 64}) {
            const double area = estimate(*sc, sp, n, LightStrategy::Area, 64, exact).rmse;
            const double solid = estimate(*sc, sp, n, LightStrategy::SolidAngle, 64, exact).rmse;
            EXPECT_LT(solid, 0.5 * area) << (sc == &s ? "rectangle" : "sphere") << ", n = " << n;
        }
    }
}

// A sphere light of radius r and radiance L lights a distant point as a
// point light of intensity L pi r^2 does.
TEST(AreaLights, ASmallSphereLightIsAPointLight) {
    const float r = 0.01f, L = 50.0f;
    test::Loaded a, b;
    a.add_light(Sphere({1.0f, 10.0f, 2.0f}, r), glm::vec3(L));
    b.point_lights.push_back({{1.0f, 10.0f, 2.0f}, L * float(pi) * r * r, glm::vec3(1.0f)});
    a.prepare(a.render);
    b.prepare(b.render);
    const SurfacePoint sp = point_at({0, 0, 0}, {0.2f, 1, 0});
    // The cone formula pi L sin^2(alpha) cos(theta), with sin^2(alpha) =
    // r^2 / d^2, is the point light's exactly: the solid-angle estimate (cos
    // over the tiny cone) agrees to float rounding; the area estimate (half
    // its samples on the far side) within its sampling error.
    RayStats stats;
    const double point = double(direct_light(b, b.render, sp, PathKey{}, Media{}, stats).x) * pi;
    EXPECT_NEAR(estimate(a, sp, 16, LightStrategy::SolidAngle, 8).mean, point, 2e-5 * point);
    const Estimate area = estimate(a, sp, 16, LightStrategy::Area, 64);
    EXPECT_NEAR(area.mean, point, 3.0 * area.stderr_);
}

// Lights are geometry: a camera ray sees the front (black from behind unless
// two-sided), and a light's surface blocks another light's shadow rays.
TEST(AreaLights, LightsAreVisibleFromTheFrontAndBlockOtherLights) {
    test::Loaded s = test::scene_from(R"(
[render]
background = [0.1, 0.1, 0.1]
[[light]]
type = "rect"
corner = [-1, -1, 0]
edge1 = [2, 0, 0]
edge2 = [0, 2, 0]
radiance = 5
color = [1, 0.5, 0.25]
)");
    RayStats st;
    // edge1 x edge2 = +z: the front faces +z.
    EXPECT_EQ(Whitted(s, s.render).trace(Ray{{0, 0, 5}, {0, 0, -1}}, PathKey{}, st), glm::vec3(5.0f, 2.5f, 1.25f));
    EXPECT_EQ(Whitted(s, s.render).trace(Ray{{0, 0, -5}, {0, 0, 1}}, PathKey{}, st), glm::vec3(0.0f));
    EXPECT_EQ(Whitted(s, s.render).trace(Ray{{3, 0, 5}, {0, 0, -1}}, PathKey{}, st), glm::vec3(0.1f));
    s = test::scene_from(R"(
[[light]]
type = "rect"
corner = [-1, -1, 0]
edge1 = [2, 0, 0]
edge2 = [0, 2, 0]
two_sided = true
[[light]]
type = "sphere"
center = [0, 0, -3]
radius = 0.5
radiance = 2
)");
    EXPECT_EQ(Whitted(s, s.render).trace(Ray{{0, 0, -1}, {0, 0, 1}}, PathKey{}, st),
              glm::vec3(1.0f));  // the back of a two-sided light
    EXPECT_EQ(Whitted(s, s.render).trace(Ray{{0, 0, -9}, {0, 0, 1}}, PathKey{}, st),
              glm::vec3(2.0f));  // the sphere light
    // A receiver behind a rectangle light that faces away from it (so that
    // light gives it nothing), the sphere light beyond: the rectangle, an
    // object, blocks every shadow ray toward the sphere; without it, light.
    const char* blocked = R"(
[[light]]
type = "rect"
corner = [-1, -1, 0]
edge1 = [0, 2, 0]
edge2 = [2, 0, 0]
[[light]]
type = "sphere"
center = [0, 0, -3]
radius = 0.5
radiance = 2
)";
    s = test::scene_from(blocked);
    const SurfacePoint sp = point_at({0, 0, 1.5f}, {0, 0, -1});
    EXPECT_EQ(direct_light(s, s.render, sp, PathKey{}, Media{}, st), glm::vec3(0.0f));
    s = test::scene_from(std::string(blocked).substr(std::string(blocked).find("[[light]]\ntype = \"sphere\"")));
    EXPECT_GT(direct_light(s, s.render, sp, PathKey{}, Media{}, st).x, 0.01f);
}

// A textured area light: seen directly, each point shows radiance times its
// texture at the point's (u, v) (Rect: along edge1 and edge2; Sphere: the
// sphere's formula), in both integrators; and its light samples give the
// irradiance of Lambert's formula summed over the checker's cells, each of
// its own radiance, by both strategies.
TEST(AreaLights, ATexturedLightEmitsItsTexture) {
    const char* text = R"(
[render]
background = [0, 0, 0]
[materials]
white = { albedo = [1, 1, 1] }
[[light]]
type = "rect"
corner = [-1, 3, -0.75]
edge1 = [2, 0, 0]
edge2 = [0, 0, 1.5]
radiance = 2
color = { texture = "checker", scale = 2, a = [1, 0.5, 0.25], b = [0.1, 0.2, 0.9] }
[[light]]
type = "sphere"
center = [10, 0, 0]
radius = 1
radiance = 3
color = { texture = "checker", scale = 4, a = [0.9, 0.9, 0.1], b = [0.2, 0.6, 0.3] }
)";
    test::Loaded s = test::scene_from(text);
    ASSERT_EQ(s.area_lights.size(), 2u);
    ASSERT_GE(s.area_lights[0].texture, 0);
    const Texture& rect_tex = s.textures.at(std::size_t(s.area_lights[0].texture));
    const Texture& sphere_tex = s.textures.at(std::size_t(s.area_lights[1].texture));
    // Seen from below, away from the cells' edges: u = (x + 1) / 2, v = (z + 0.75) / 1.5.
    for (const IntegratorKind kind : {IntegratorKind::Whitted, IntegratorKind::Path})
        for (const float x : {-0.7f, -0.2f, 0.3f, 0.8f})
            for (const float z : {-0.5f, 0.1f, 0.6f}) {
                RenderSettings rs = s.render;
                rs.integrator = kind;
                const Ray ray{{x, 0.0f, z}, {0.0f, 1.0f, 0.0f}};
                const PathKey key{7, 0};
                glm::vec3 L;
                RayStats st;
                make_integrator(s, rs)->radiance(&ray, &key, 1, &L, st);
                const glm::vec3 want = 2.0f * rect_tex.eval({(x + 1.0f) / 2.0f, (z + 0.75f) / 1.5f});
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], want[c], 1e-5f) << name(kind) << " " << x << " " << z;
            }
    // The sphere light, toward its centre from several directions.
    for (const glm::vec3 dir : {glm::vec3(1, 0.3f, 0.2f), glm::vec3(-0.4f, 1, 0.7f), glm::vec3(0.2f, -0.8f, -1)}) {
        const glm::vec3 n = glm::normalize(dir), from = glm::vec3(10, 0, 0) + 3.0f * n;
        const Ray ray{from, -n};
        const PathKey key{7, 0};
        glm::vec3 L;
        RayStats st;
        RenderSettings rs = s.render;
        rs.integrator = IntegratorKind::Path;
        make_integrator(s, rs)->radiance(&ray, &key, 1, &L, st);
        const glm::vec3 want = 3.0f * sphere_tex.eval(sphere_uv({10, 0, 0}, 1.0f, glm::vec3(10, 0, 0) + n));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], want[c], 1e-5f) << dir.x;
    }
    // The irradiance: the 2 x 2 cells of the rect light, each by Lambert's formula.
    test::Loaded only =
        test::scene_from(std::string(text).substr(0, std::string(text).find("[[light]]\ntype = \"sphere\"")));
    for (const glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1.3f, 0.4f, -0.9f), glm::vec3(-2, 0.5f, 1)}) {
        const SurfacePoint sp = point_at(p, {0, 1, 0});
        double exact = 0.0;
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                const Polygon cell =
                    rect_polygon({-1.0f + float(i), 3.0f, -0.75f + 0.75f * float(j)}, {1, 0, 0}, {0, 0, 0.75f});
                const float radiance = 2.0f * rect_tex.eval({0.25f + 0.5f * float(i), 0.25f + 0.5f * float(j)}).x;
                exact += lambert(cell, glm::dvec3(sp.p), glm::dvec3(sp.n), double(radiance));
            }
        for (LightStrategy st : strategies) {
            const Estimate e = estimate(only, sp, 16, st, 64, exact);
            EXPECT_NEAR(e.mean, exact, std::max(4.0 * e.stderr_, 1e-6 * exact)) << p.x << ", " << name(st);
        }
    }
}
