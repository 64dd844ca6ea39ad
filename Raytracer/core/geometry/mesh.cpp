#include "geometry/mesh.h"

#include <algorithm>
#include <bit>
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

// The lanes of a leaf's block that hold its triangles: count of them from
// the leaf's start, this block starting at done.
unsigned block_lanes(std::uint32_t count, std::uint32_t done) {
    return count - done >= 4 ? 0xFu : (1u << (count - done)) - 1u;
}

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
    BvhSettings blocked = config;
    blocked.block = 4;  // the leaves are tested 4 triangles at a time
    bvh = Bvh(boxes, blocked, progress);
    boxes = {};
    // Each leaf's blocks, in the leaves' order in the node array.
    struct Leaf {
        std::uint32_t first, count, block;
    };
    std::vector<Leaf> leaves;
    std::uint32_t block_count = 0;
    bvh.renumber_leaves([&](std::uint32_t first, std::uint32_t count) {
        leaves.push_back({first, count, block_count});
        const std::uint32_t at = block_count * 4;
        block_count += (count + 3) / 4;
        return at;
    });
    blocks.assign(block_count, TriangleBlock{});
    in_parts(leaves.size(), config.threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t l = begin; l < end; ++l) {
            const Leaf& leaf = leaves[l];
            for (std::uint32_t j = 0; j < leaf.count; ++j) {
                TriangleBlock& b = blocks[leaf.block + j / 4];
                const std::uint32_t t = bvh.prims()[leaf.first + j], lane = j % 4;
                for (int v = 0; v < 3; ++v)
                    for (int a = 0; a < 3; ++a) b.p[v][a][lane] = positions[indices[3 * t + std::size_t(v)]][a];
                b.index[lane] = t;
            }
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
           indices.capacity() * sizeof(std::uint32_t) + corner_uv.capacity() * sizeof(glm::vec2) +
           triangle_material.capacity() * sizeof(std::uint16_t) + blocks.capacity() * sizeof(TriangleBlock) +
           bvh.memory_bytes();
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
    // Strictly closer than the caller's bound; among this mesh's hits, ties
    // by triangle number. A block's lanes in order, each with the bound the
    // triangle-at-a-time loop would give it: the block's answer where that is
    // the bound it was tested with, intersect_triangle where not (a hit
    // earlier in the leaf lowered it, or the lane was slow). A miss at a
    // bound is a miss at any lower one.
    auto leaf = [&](std::uint32_t first, std::uint32_t count, float& tmax, RayStats&) {
        const float before = best;
        const TriangleMesh::TriangleBlock* b = &m.blocks[first / 4];
        for (std::uint32_t done = 0; done < count; done += 4, ++b) {
            const unsigned valid = block_lanes(count, done);
            const float tested = prim == UINT32_MAX ? best : tie_bound(best);
            TriangleLanes<4> lanes;
            intersect_triangles<4>(tr, b->p, tested, lanes);
            for (unsigned v = valid; v; v &= v - 1) {
                const int k = std::countr_zero(v);
                const float bound = prim == UINT32_MAX ? best : tie_bound(best);
                const bool slow = (lanes.slow >> k) & 1u, hit_k = (lanes.hit >> k) & 1u;
                float t, u, w;
                bool ok;
                if (bound == tested && !slow) {
                    ok = hit_k;
                    t = lanes.t[k], u = lanes.u[k], w = lanes.v[k];
                } else if (bound <= tested && !slow && !hit_k) {
                    ok = false;
                } else {
                    ok = intersect_triangle(tr, b->vertex(0, k), b->vertex(1, k), b->vertex(2, k), bound, t, u, w);
                }
                if (ok && (t < best || b->index[k] < prim)) {
                    best = t;
                    bu = u;
                    bv = w;
                    prim = b->index[k];
                }
            }
        }
        tmax = best;
        return best < before;
    };
    float tmax = hit.t;
    m.bvh.traverse<false>(local, tmax, leaf, ignored);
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
    auto leaf = [&](std::uint32_t first, std::uint32_t count, float&, RayStats&) {
        const TriangleMesh::TriangleBlock* b = &m.blocks[first / 4];
        for (std::uint32_t done = 0; done < count; done += 4, ++b) {
            const unsigned valid = block_lanes(count, done);
            TriangleLanes<4> lanes;
            intersect_triangles<4>(tr, b->p, tmax, lanes);
            if (lanes.hit & valid) return true;
            for (unsigned v = lanes.slow & valid; v; v &= v - 1) {
                const int k = std::countr_zero(v);
                float t, u, w;
                if (intersect_triangle(tr, b->vertex(0, k), b->vertex(1, k), b->vertex(2, k), tmax, t, u, w))
                    return true;
            }
        }
        return false;
    };
    float bound = tmax;
    return m.bvh.traverse<true>(local, bound, leaf, ignored);
}

glm::vec2 MeshInstance::uv(const Hit& hit, const SurfacePoint&) const {
    const TriangleMesh& m = *mesh_;
    if (m.corner_uv.empty()) return {hit.u, hit.v};
    const glm::vec2* c = &m.corner_uv[3 * std::size_t(hit.prim)];
    return (1.0f - hit.u - hit.v) * c[0] + hit.u * c[1] + hit.v * c[2];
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
    const std::uint32_t mat = slots_.empty() ? material : slots_[m.triangle_material[hit.prim]];
    SurfacePoint s = oriented_surface(p, err, glm::vec3(n), ray.dir, mat);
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
