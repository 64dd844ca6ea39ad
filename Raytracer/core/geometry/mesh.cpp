#include "geometry/mesh.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "base/parallel.h"
#include "geometry/triangle.h"
#include "math/offset.h"

namespace rt {

namespace {

glm::dvec3 dvec(const glm::vec3& v) { return glm::dvec3(v); }

// f(begin, end) over [0, n) in contiguous parts, one per worker of the
// threads setting (base/parallel.h); small n on this thread alone.
template <class F>
void in_parts(std::size_t n, int threads, F&& f) {
    parallel_parts(n, n < (std::size_t(1) << 14) ? 1 : worker_count(threads), f);
}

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

void TriangleMesh::build(const BvhSettings& config, const ProgressFn& progress) {
    if (built_ && config_.builder == config.builder && config_.max_leaf == config.max_leaf &&
        config_.bins == config.bins && config_.traversal_cost == config.traversal_cost &&
        config_.median_below == config.median_below)
        return;
    const std::size_t n = triangle_count();
    if (progress) progress("building a mesh's BVH", 0.0);  // a signal raised while the mesh loaded stops here
    std::vector<Aabb> boxes(n);
    in_parts(n, config.threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t t = begin; t < end; ++t) {
            Aabb b;
            for (int k = 0; k < 3; ++k) b.expand(positions[indices[3 * t + std::size_t(k)]]);
            boxes[t] = b.padded();
        }
    });
    bvh = Bvh(boxes, config, progress);
    boxes = {};
    packed.resize(n);
    in_parts(n, config.threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t t = bvh.prims()[i];
            packed[i] = {positions[indices[3 * t]], positions[indices[3 * t + 1]], positions[indices[3 * t + 2]], t};
        }
    });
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
           indices.capacity() * sizeof(std::uint32_t) + packed.capacity() * sizeof(Packed) + bvh.memory_bytes();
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

MeshInstance::MeshInstance(std::shared_ptr<TriangleMesh> mesh, const Placement& placement, bool smooth,
                           bool flip_normals)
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

bool MeshInstance::intersect(const Ray& ray, Hit& hit) const {
    const Ray local = to_object(ray);
    const TriangleRay tr(local);
    const TriangleMesh& m = *mesh_;
    RayStats ignored;
    float best = hit.t, bu = 0.0f, bv = 0.0f;
    std::uint32_t prim = UINT32_MAX;
    m.bvh.closest(
        local, hit.t,
        [&](std::uint32_t i, float) {
            const TriangleMesh::Packed& p = m.packed[i];
            float t, u, v;
            // Strictly closer than the caller's bound; among this mesh's hits, ties by triangle number.
            if (intersect_triangle(tr, p.p0, p.p1, p.p2, prim == UINT32_MAX ? best : tie_bound(best), t, u, v) &&
                (t < best || p.index < prim)) {
                best = t;
                bu = u;
                bv = v;
                prim = p.index;
            }
            return best;
        },
        ignored);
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
    return m.bvh.any(
        local, tmax,
        [&](std::uint32_t i) {
            const TriangleMesh::Packed& p = m.packed[i];
            float t, u, v;
            return intersect_triangle(tr, p.p0, p.p1, p.p2, tmax, t, u, v);
        },
        ignored);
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
    const glm::dvec3 obj_round =
        dvec(point_error(glm::vec3(local), 16.0 * DBL_EPSILON * max_abs(glm::abs(p0) + glm::abs(p1) + glm::abs(p2))));
    const glm::dvec3 carried = abs_linear_ * obj_round;
    const glm::vec3 err =
        point_error(p, 16.0 * DBL_EPSILON * (max_abs(world) + max_abs(translate_))) + glm::vec3(carried);
    // Outward: the object-space face normal by the inverse transpose (a mirroring
    // placement reverses the world winding, not the outside).
    glm::dvec3 n = normal_ * glm::cross(p1 - p0, p2 - p0);
    const double len = glm::length(n);
    n = len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
    if (flip_) n = -n;
    SurfacePoint s = oriented_surface(p, err, glm::vec3(n), ray.dir, material);
    if (smooth_ && !m.normals.empty()) {
        const glm::dvec3 sn =
            normal_ * (b0 * dvec(m.normals[v[0]]) + b1 * dvec(m.normals[v[1]]) + b2 * dvec(m.normals[v[2]]));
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
