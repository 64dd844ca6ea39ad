// The scene apart from its structure: prepare() rebuilds the aggregate and
// nothing else, and the aggregate learns what it packs through Object.
#include <cstring>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "geometry/plane.h"
#include "geometry/sphere.h"
#include "geometry/sphere_set.h"
#include "helpers.h"

using namespace rt;

// The window's B key prepares the scene again under another structure: the
// generated spheres are the scene's, made once, not made again (they were,
// on every prepare, until the aggregate became its own class).
TEST(Scene, PrepareAgainRebuildsOnlyTheAggregate) {
    test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
    s.random_spheres[0].count = 300;
    SceneSettings rs = test::sized(s.render, 48, 48, 1);
    s.prepare(rs);
    ASSERT_EQ(s.generated_count(), 300u);
    const std::size_t objects = s.objects().size();
    const Object* generated = s.objects().back().get();
    const RenderResult mix = render(s, rs);
    s.random_spheres[0].count = 7;  // seen by no later prepare(): the generators have expanded
    for (Structure mode : {Structure::Bvh, Structure::None, Structure::Mix}) {
        rs.structure = mode;
        s.prepare(rs);
        EXPECT_EQ(s.objects().size(), objects) << "structure " << int(mode);
        EXPECT_EQ(s.objects().back().get(), generated) << "the generated spheres were made again";
        EXPECT_EQ(s.generated_count(), 300u);
    }
    const RenderResult again = render(s, rs);
    EXPECT_EQ(
        std::memcmp(mix.image.pixels.data(), again.image.pixels.data(), mix.image.pixels.size() * sizeof(glm::vec3)),
        0);
}

// Spheres, sets of spheres and other objects reach the aggregate through
// Object::spheres(): a sphere is packed (tested without a virtual call),
// a set's every sphere too, a plane is tested through Object.
TEST(Scene, TheAggregatePacksWhatObjectsSayTheyAre) {
    Sphere one({0, 0, -5}, 1.0f);
    EXPECT_EQ(one.spheres().count, 1u);
    EXPECT_EQ(one.spheres().centers, &one.center);
    SphereSet set(0.5f);
    set.centers = {{3, 0, -5}, {-3, 0, -5}};
    EXPECT_EQ(set.spheres().count, 2u);
    EXPECT_EQ(set.spheres().radius, 0.5f);
    const Plane plane({0, -1, 0}, {0, 1, 0});
    EXPECT_FALSE(plane.spheres().spheres);
    EXPECT_TRUE(SphereSet(1.0f).spheres().spheres);  // an empty set is spheres too: the aggregate places none
    EXPECT_EQ(plane.placed_mesh(), nullptr);

    test::Loaded s;
    s.materials.push_back({});
    s.add(std::make_unique<Sphere>(one));
    s.add(std::make_unique<SphereSet>(set));
    s.add(std::make_unique<Plane>(plane));
    s.add(std::make_unique<SphereSet>(2.0f));  // no spheres: nothing to test
    StructureSettings none;
    none.structure = Structure::None;
    s.prepare(none);
    EXPECT_EQ(s.aggregate().primitive_count(), 4u);  // 1 + 2 spheres + the plane
    EXPECT_EQ(s.aggregate().direct_count(), 4u);
    RayStats st;
    Hit hit;
    EXPECT_TRUE(s.intersect(Ray{{-3, 0, 0}, {0, 0, -1}}, hit, st));
    EXPECT_EQ(hit.object, 1u);
    EXPECT_EQ(hit.prim, 1u);  // the set's second sphere
    EXPECT_FLOAT_EQ(hit.t, 4.5f);
}

// A generated centre takes three draws of std::mt19937, z, then y, then x,
// each (rng() >> 8) 2^-24, so every compiler makes the same spheres. They
// were drawn as the arguments of one constructor, whose order C++ leaves
// unspecified: GCC drew them right to left, Clang left to right, and a Clang
// build placed default.toml's 36 spheres elsewhere (found beside Mitsuba 3,
// whose translation, bench/mitsuba_compare.py, draws them in this order).
TEST(Scene, RandomSpheresDrawZThenYThenXOnEveryCompiler) {
    Scene s;
    s.materials.push_back(Material{});
    RandomSpheres g;
    g.count = 2;
    g.seed = 2024;
    g.lo = glm::vec3(-4.0f, 0.0f, 10.0f);
    g.hi = glm::vec3(4.0f, 2.0f, 14.0f);
    s.random_spheres.push_back(g);
    s.expand_generators();
    std::mt19937 rng(2024);
    auto unit = [&rng] { return float(rng() >> 8) * 0x1p-24f; };
    const auto* set = dynamic_cast<const SphereSet*>(s.objects().back().get());
    ASSERT_NE(set, nullptr);
    ASSERT_EQ(set->centers.size(), 2u);
    for (const glm::vec3& c : set->centers) {
        const float uz = unit();
        const float uy = unit();
        const float ux = unit();
        EXPECT_EQ(c.x, g.lo.x + ux * (g.hi.x - g.lo.x));
        EXPECT_EQ(c.y, g.lo.y + uy * (g.hi.y - g.lo.y));
        EXPECT_EQ(c.z, g.lo.z + uz * (g.hi.z - g.lo.z));
    }
    // The first centre's draws, from the standard's sequence (the generator
    // itself is fixed by the standard): written out, so a change of order
    // fails here even where the loop above would follow it.
    EXPECT_EQ(set->centers[0], glm::vec3(-4.0f + 0.69910872f * 8.0f, 0.757153332f * 2.0f, 10.0f + 0.588014483f * 4.0f));
}
