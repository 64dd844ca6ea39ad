// The film loop knows only the Integrator interface: a third integrator,
// written here in the test, renders through it as Whitted and the path
// tracer do. This one shows each camera ray's shading normal (|n| as a
// colour, the "normals" view of many renderers).
#include <cmath>

#include <gtest/gtest.h>
#include <glm/common.hpp>

#include "helpers.h"
#include "integrators/integrator.h"
#include "io/scene_loader.h"
#include "render/render.h"

using namespace rt;

namespace {

class Normals final : public Integrator {
public:
    explicit Normals(const Scene& scene) : scene_(scene) {}
    void radiance(const Ray* rays, const PathKey*, int count, glm::vec3* out, RayStats& stats) const override {
        for (int k = 0; k < count; ++k) {
            Hit hit;
            out[k] =
                scene_.intersect(rays[k], hit, stats) ? glm::abs(scene_.surface(rays[k], hit).ns) : glm::vec3(0.0f);
        }
    }

private:
    const Scene& scene_;
};

}  // namespace

TEST(Integrator, AThirdOneNeedsOnlyTheInterface) {
    test::Loaded s = test::scene_from(R"(
[render]
width = 15
height = 15
spp = 4
[camera]
position = [0, 0, -5]
look_at = [0, 0, 0]
fov = 40
[materials]
m = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "m"
)");
    Image sums(s.render.width, s.render.height), image(s.render.width, s.render.height);
    const RenderResult r = render_samples(Normals(s), s, s.render, 0, s.render.spp, sums, &image);
    ASSERT_FALSE(r.cancelled);
    const glm::vec3 centre = image.at(7, 7), corner = image.at(0, 0);
    EXPECT_GT(centre.z, 0.98f) << "the sphere faces the camera along z at the centre";
    EXPECT_LT(centre.x + centre.y, 0.2f);  // the pixel spans a few degrees of the sphere
    EXPECT_EQ(corner, glm::vec3(0.0f)) << "a corner ray misses the sphere";
}
