// The scene apart from its structure: prepare() rebuilds the aggregate and
// nothing else, and the aggregate learns what it packs through Object.
#include <cstring>
#include <memory>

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
