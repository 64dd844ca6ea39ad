#include "mesh.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "check.h"
#include "offset.h"
#include "triangle.h"

namespace rt {

namespace {

// A search bound that also admits a tie with t (the next float up), as the
// scene's: equal distances go to the lower triangle number, so every builder
// picks the same triangle on a shared edge.
inline float with_ties(float t) { return t < INFINITY ? next_float_up(t) : t; }

glm::dvec3 dvec(const glm::vec3& v) { return glm::dvec3(v); }

}  // namespace

void TriangleMesh::compute_normals() {
    normals.assign(positions.size(), glm::vec3(0.0f));
    std::vector<glm::dvec3> sum(positions.size(), glm::dvec3(0.0));
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const std::uint32_t i[3] = {indices[t], indices[t + 1], indices[t + 2]};
        const glm::dvec3 p[3] = {dvec(positions[i[0]]), dvec(positions[i[1]]), dvec(positions[i[2]])};
        const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        const double len = glm::length(n);
        if (!(len > 0.0)) continue;
        for (int k = 0; k < 3; ++k) {
            // The face's angle at this corner weighs its normal.
            const glm::dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
            const double la = glm::length(a), lb = glm::length(b);
            if (!(la > 0.0 && lb > 0.0)) continue;
            const double angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0));
            sum[i[k]] += angle * (n / len);
        }
    }
    for (std::size_t v = 0; v < positions.size(); ++v) {
        const double len = glm::length(sum[v]);
        normals[v] = len > 0.0 ? glm::vec3(sum[v] / len) : glm::vec3(0.0f, 0.0f, 1.0f);
    }
}

void TriangleMesh::build(const BvhConfig& config) {
    if (built_ && config_.builder == config.builder && config_.max_leaf == config.max_leaf && config_.bins == config.bins &&
        config_.traversal_cost == config.traversal_cost && config_.median_below == config.median_below)
        return;
    const std::size_t n = triangle_count();
    std::vector<Aabb> boxes(n);
    for (std::size_t t = 0; t < n; ++t) {
        Aabb b;
        for (int k = 0; k < 3; ++k) b.expand(positions[indices[3 * t + std::size_t(k)]]);
        boxes[t] = b.padded();
    }
    bvh = Bvh(boxes, config);
    RT_CHECK(config.max_leaf <= 4 || n == 0);  // the leaf test reads four triangles at most
    stride = n + 3;
    soa.assign(9 * stride, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t t = bvh.prims()[i];
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) soa[std::size_t(3 * k + a) * stride + i] = positions[indices[3 * t + std::size_t(k)]][a];
    }
    built_ = true;
    config_ = config;
}

Aabb TriangleMesh::bounds() const {
    Aabb b;
    for (std::uint32_t i : indices) b.expand(positions[i]);
    return b;
}

std::size_t TriangleMesh::memory_bytes() const {
    return positions.capacity() * sizeof(glm::vec3) + normals.capacity() * sizeof(glm::vec3) +
           indices.capacity() * sizeof(std::uint32_t) + soa.capacity() * sizeof(float) + bvh.memory_bytes();
}

glm::dmat3 Placement::linear() const {
    const double k = std::numbers::pi / 180.0;
    const double cx = std::cos(rotate.x * k), sx = std::sin(rotate.x * k);
    const double cy = std::cos(rotate.y * k), sy = std::sin(rotate.y * k);
    const double cz = std::cos(rotate.z * k), sz = std::sin(rotate.z * k);
    // glm is column-major: m[c][r].
    const glm::dmat3 rx(1, 0, 0, 0, cx, sx, 0, -sx, cx);
    const glm::dmat3 ry(cy, 0, -sy, 0, 1, 0, sy, 0, cy);
    const glm::dmat3 rz(cz, sz, 0, -sz, cz, 0, 0, 0, 1);
    const glm::dmat3 s(scale.x, 0, 0, 0, scale.y, 0, 0, 0, scale.z);
    return rz * ry * rx * s;
}

MeshInstance::MeshInstance(std::shared_ptr<TriangleMesh> mesh, const Placement& placement, bool smooth, bool flip_normals)
    : mesh_(std::move(mesh)), smooth_(smooth), flip_(flip_normals) {
    linear_ = placement.linear();
    translate_ = placement.translate;
    inverse_ = glm::inverse(linear_);
    normal_ = glm::transpose(inverse_);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) abs_linear_[c][r] = std::fabs(linear_[c][r]);
    // World bounds: the object box's corners through M, rounded outward.
    const Aabb ob = mesh_->bounds();
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3 c(k & 1 ? ob.hi.x : ob.lo.x, k & 2 ? ob.hi.y : ob.lo.y, k & 4 ? ob.hi.z : ob.lo.z);
        const glm::dvec3 w = linear_ * c + translate_;
        lo = glm::min(lo, w);
        hi = glm::max(hi, w);
    }
    for (int a = 0; a < 3; ++a) {
        bounds_.lo[a] = next_float_down(float(lo[a]));
        bounds_.hi[a] = next_float_up(float(hi[a]));
    }
}

Ray MeshInstance::to_object(const Ray& ray) const {
    // The direction is not normalised: a distance t along it is the same t
    // along the world ray, so hits compare across instances and objects.
    return {glm::vec3(inverse_ * (dvec(ray.origin) - translate_)), glm::vec3(inverse_ * dvec(ray.dir))};
}

namespace {

// The hits among triangles [first, first + count) of leaf order (count <= 4)
// at distances in (0, tmax): a bit per lane, with t, u, v. Four at once in
// SSE, each lane the same operations in the same order as
// intersect_triangle() (so the same bits); a lane whose sign or t float
// cannot vouch for, or with an edge function of exactly 0, is handed to
// intersect_triangle() itself (which retests in double).
unsigned leaf_hits(const TriangleMesh& m, const TriangleRay& r, std::uint32_t first, std::uint32_t count, float tmax, float* t,
                   float* u, float* v) {
    const unsigned lanes = (1u << count) - 1u;
    unsigned hits = 0, retest = 0;
#if RT_SSE
    const float* base = m.soa.data() + first;
    const std::size_t S = m.stride;
    const __m128 sign = _mm_set1_ps(-0.0f);
    auto abs = [&](__m128 x) { return _mm_andnot_ps(sign, x); };
    auto max3 = [](__m128 a, __m128 b, __m128 c) { return _mm_max_ps(_mm_max_ps(a, b), c); };
    const __m128 okx = _mm_set1_ps(r.origin[r.kx]), oky = _mm_set1_ps(r.origin[r.ky]), okz = _mm_set1_ps(r.origin[r.kz]);
    const __m128 sx = _mm_set1_ps(r.sx), sy = _mm_set1_ps(r.sy), sz = _mm_set1_ps(r.sz);
    __m128 X[3], Y[3], Z[3];  // sheared x, y; z as it entered the shear
    for (int k = 0; k < 3; ++k) {
        const __m128 ax = _mm_sub_ps(_mm_loadu_ps(base + std::size_t(3 * k + r.kx) * S), okx);
        const __m128 ay = _mm_sub_ps(_mm_loadu_ps(base + std::size_t(3 * k + r.ky) * S), oky);
        Z[k] = _mm_sub_ps(_mm_loadu_ps(base + std::size_t(3 * k + r.kz) * S), okz);
        X[k] = _mm_sub_ps(ax, _mm_mul_ps(sx, Z[k]));
        Y[k] = _mm_sub_ps(ay, _mm_mul_ps(sy, Z[k]));
    }
    const __m128 e0 = _mm_sub_ps(_mm_mul_ps(X[2], Y[1]), _mm_mul_ps(Y[2], X[1]));
    const __m128 e1 = _mm_sub_ps(_mm_mul_ps(X[0], Y[2]), _mm_mul_ps(Y[0], X[2]));
    const __m128 e2 = _mm_sub_ps(_mm_mul_ps(X[1], Y[0]), _mm_mul_ps(Y[1], X[0]));
    const __m128 zero = _mm_setzero_ps();
    const unsigned exact_zero = unsigned(_mm_movemask_ps(
        _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(e0, zero), _mm_cmpeq_ps(e1, zero)), _mm_cmpeq_ps(e2, zero))));
    const __m128 neg = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(e0, zero), _mm_cmplt_ps(e1, zero)), _mm_cmplt_ps(e2, zero));
    const __m128 pos = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(e0, zero), _mm_cmpgt_ps(e1, zero)), _mm_cmpgt_ps(e2, zero));
    const __m128 max_zu = max3(abs(Z[0]), abs(Z[1]), abs(Z[2]));
    const __m128 max_x = max3(abs(X[0]), abs(X[1]), abs(X[2])), max_y = max3(abs(Y[0]), abs(Y[1]), abs(Y[2]));
    const __m128 g5 = _mm_set1_ps(float_gamma(5));
    const __m128 dx = _mm_mul_ps(g5, _mm_add_ps(max_x, max_zu)), dy = _mm_mul_ps(g5, _mm_add_ps(max_y, max_zu));
    const __m128 de = _mm_mul_ps(_mm_set1_ps(2.0f),
                                 _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_mul_ps(_mm_set1_ps(float_gamma(2)), max_x), max_y), _mm_mul_ps(dy, max_x)),
                                            _mm_mul_ps(dx, max_y)));
    const __m128 mixed = _mm_and_ps(neg, pos);
    const __m128 min_neg = max3(_mm_xor_ps(abs(e0), sign), _mm_xor_ps(abs(e1), sign), _mm_xor_ps(abs(e2), sign));
    const __m128 certain = _mm_cmplt_ps(min_neg, _mm_xor_ps(de, sign));
    retest |= unsigned(_mm_movemask_ps(_mm_andnot_ps(certain, mixed)));
    const __m128 det = _mm_add_ps(_mm_add_ps(e0, e1), e2);
    __m128 live = _mm_andnot_ps(_mm_or_ps(mixed, _mm_cmpeq_ps(det, zero)), _mm_castsi128_ps(_mm_set1_epi32(-1)));
    const __m128 az = _mm_mul_ps(sz, Z[0]), bz = _mm_mul_ps(sz, Z[1]), cz = _mm_mul_ps(sz, Z[2]);
    const __m128 scaled = _mm_add_ps(_mm_add_ps(_mm_mul_ps(e0, az), _mm_mul_ps(e1, bz)), _mm_mul_ps(e2, cz));
    const __m128 bound = _mm_mul_ps(_mm_set1_ps(tmax), det);
    const __m128 negdet = _mm_cmplt_ps(det, zero);
    const __m128 reject_neg = _mm_or_ps(_mm_cmpge_ps(scaled, zero), _mm_cmplt_ps(scaled, bound));
    const __m128 reject_pos = _mm_or_ps(_mm_cmple_ps(scaled, zero), _mm_cmpgt_ps(scaled, bound));
    live = _mm_andnot_ps(_mm_or_ps(_mm_and_ps(negdet, reject_neg), _mm_andnot_ps(negdet, reject_pos)), live);
    const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), det);
    const __m128 tt = _mm_mul_ps(scaled, inv);
    const __m128 max_z = max3(abs(az), abs(bz), abs(cz)), max_e = max3(abs(e0), abs(e1), abs(e2));
    const __m128 g3 = _mm_set1_ps(float_gamma(3));
    const __m128 dz = _mm_mul_ps(g3, max_z);
    const __m128 dt = _mm_mul_ps(
        _mm_mul_ps(_mm_set1_ps(3.0f), _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_mul_ps(g3, max_e), max_z), _mm_mul_ps(de, max_z)),
                                                 _mm_mul_ps(dz, max_e))),
        abs(inv));
    live = _mm_and_ps(live, _mm_cmplt_ps(tt, _mm_set1_ps(tmax)));
    const __m128 trusted = _mm_cmpgt_ps(tt, dt);
    retest |= unsigned(_mm_movemask_ps(_mm_andnot_ps(trusted, live)));
    hits = unsigned(_mm_movemask_ps(_mm_and_ps(live, trusted)));
    retest = (retest | exact_zero) & lanes;
    hits &= lanes & ~retest;
    _mm_storeu_ps(t, tt);
    _mm_storeu_ps(u, _mm_mul_ps(e1, inv));
    _mm_storeu_ps(v, _mm_mul_ps(e2, inv));
#else
    retest = lanes;
#endif
    for (unsigned k = retest; k; k &= k - 1) {
        const int i = std::countr_zero(k);
        if (intersect_triangle(r, m.leaf_vertex(first + std::uint32_t(i), 0), m.leaf_vertex(first + std::uint32_t(i), 1),
                               m.leaf_vertex(first + std::uint32_t(i), 2), tmax, t[i], u[i], v[i]))
            hits |= 1u << i;
    }
    return hits;
}

}  // namespace

bool MeshInstance::intersect(const Ray& ray, Hit& hit) const {
    const Ray local = to_object(ray);
    const TriangleRay tr(local);
    const TriangleMesh& m = *mesh_;
    float best = hit.t, bu = 0.0f, bv = 0.0f;
    std::uint32_t prim = UINT32_MAX;
    RayStats ignored;
    float bound = hit.t;
    m.bvh.traverse_leaves<false>(local, bound, [&](std::uint32_t first, std::uint32_t count, float& tmax) {
        alignas(16) float t[4], u[4], v[4];
        // Strictly closer than the caller's bound; among this mesh's hits, ties by triangle number.
        const unsigned found = leaf_hits(m, tr, first, count, prim == UINT32_MAX ? best : with_ties(best), t, u, v);
        bool closer = false;
        for (unsigned k = found; k; k &= k - 1) {
            const int i = std::countr_zero(k);
            const std::uint32_t index = m.bvh.prims()[first + std::uint32_t(i)];
            if (t[i] < best || (t[i] == best && index < prim)) {
                best = t[i];
                bu = u[i];
                bv = v[i];
                prim = index;
                closer = true;
            }
        }
        tmax = best;
        return closer;
    }, ignored);
    if (prim == UINT32_MAX) return false;
    hit.t = best;
    hit.prim = prim;
    hit.u = bu;
    hit.v = bv;
    return true;
}

bool MeshInstance::occluded(const Ray& ray, float tmax) const {
    const Ray local = to_object(ray);
    const TriangleRay tr(local);
    const TriangleMesh& m = *mesh_;
    RayStats ignored;
    float bound = tmax;
    return m.bvh.traverse_leaves<true>(local, bound, [&](std::uint32_t first, std::uint32_t count, float&) {
        alignas(16) float t[4], u[4], v[4];
        return leaf_hits(m, tr, first, count, tmax, t, u, v) != 0;
    }, ignored);
}

SurfacePoint MeshInstance::surface(const Ray& ray, const Hit& hit) const {
    const TriangleMesh& m = *mesh_;
    const std::uint32_t* v = &m.indices[3 * std::size_t(hit.prim)];
    const glm::dvec3 p0 = dvec(m.positions[v[0]]), p1 = dvec(m.positions[v[1]]), p2 = dvec(m.positions[v[2]]);
    const double b1 = hit.u, b2 = hit.v, b0 = 1.0 - b1 - b2;
    // The point in double on the triangle's plane (the barycentrics' rounding
    // moves it within the plane only), then into the world and rounded.
    const glm::dvec3 local = b0 * p0 + b1 * p1 + b2 * p2;
    const glm::dvec3 world = linear_ * local + translate_;
    const glm::vec3 p(world);
    // Error bound: the world point's rounding, the double steps', and the
    // rounding of a ray origin moved back into the mesh's space (an ulp of
    // the object-space point, carried out by |M|), which a secondary ray
    // meets when its origin is transformed back.
    const glm::dvec3 obj_round = dvec(point_error(glm::vec3(local), 16.0 * DBL_EPSILON * max_abs(glm::abs(p0) + glm::abs(p1) + glm::abs(p2))));
    const glm::dvec3 carried = abs_linear_ * obj_round;
    const glm::vec3 err = point_error(p, 16.0 * DBL_EPSILON * (max_abs(world) + max_abs(translate_))) + glm::vec3(carried);
    // Outward: the object-space face normal by the inverse transpose (a mirroring
    // placement reverses the world winding, not the outside).
    glm::dvec3 n = normal_ * glm::cross(p1 - p0, p2 - p0);
    const double len = glm::length(n);
    n = len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
    if (flip_) n = -n;
    SurfacePoint s = oriented_surface(p, err, glm::vec3(n), ray.dir, material);
    if (smooth_ && !m.normals.empty()) {
        const glm::dvec3 sn = normal_ * (b0 * dvec(m.normals[v[0]]) + b1 * dvec(m.normals[v[1]]) + b2 * dvec(m.normals[v[2]]));
        const double sl = glm::length(sn);
        if (sl > 0.0) {
            glm::vec3 ns(sn / sl);
            if (flip_) ns = -ns;
            // On the side the geometric normal faces (the ray's side).
            s.ns = s.front ? ns : -ns;
        }
    }
    return s;
}

}  // namespace rt
