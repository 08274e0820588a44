#include "geometry/texture_weights.h"

#include "tests/geometry/scene_builder.h"

#include <catch2/catch.hpp>

using namespace solidray;
using namespace solidray::test;

TEST_CASE("texture weights: a corner's weight is its barycentric coordinate, POV-Ray's fallbacks aside", "[geometry]") {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 1);
  CHECK(1.0 - corner_weight(a, a, b, c) == Approx(1.0));
  CHECK(1.0 - corner_weight(b, a, b, c) == Approx(0.0).margin(1e-12));
  const Vec3 centroid = (a + b + c) / 3.0;
  CHECK(1.0 - corner_weight(centroid, a, b, c) == Approx(1.0 / 3.0));
  CHECK(1.0 - corner_weight(centroid, b, c, a) == Approx(1.0 / 3.0));
  const Vec3 p = 0.5 * a + 0.3 * b + 0.2 * c;
  CHECK(1.0 - corner_weight(p, a, b, c) == Approx(0.5));
  CHECK(1.0 - corner_weight(p, b, c, a) == Approx(0.3));
  CHECK(1.0 - corner_weight(p, c, a, b) == Approx(0.2));
  // A triangle so small that every 2-D determinant is below POV-Ray's EPSILON: weight 1.
  const double s = 1e-4;
  CHECK(1.0 - corner_weight(s * centroid, s * a, s * b, s * c) == 1.0);
}

TEST_CASE("texture weights: a blob's pieces by their share of |field|, negative ones included", "[geometry]") {
  Blob blob;
  blob.threshold = 0.5;
  BlobComponent pos, neg, far;
  pos.center = Vec3(-0.5, 0, 0), pos.radius = 1.5, pos.strength = 1.0;
  neg.center = Vec3(0.5, 0, 0), neg.radius = 1.5, neg.strength = -0.3;
  far.center = Vec3(10, 0, 0), far.radius = 1.0, far.strength = 1.0;
  blob.components = {pos, neg, far};
  ShapeSet set;
  const SceneGeometry geo = build_root(set, add(set, blob));
  const auto hit = intersect(geo, Ray{{-0.5, 5, 0}, {0, -1, 0}}, kMinIsectDepth, kInfinity);
  REQUIRE(hit);
  std::vector<TextureWeight> weights{{7, 0.25}};  // what is there already stays
  texture_weights(geo, *hit, weights);
  REQUIRE(weights.size() == 3);
  CHECK(weights[0].part == 7);
  CHECK(weights[1].part == 0);
  CHECK(weights[2].part == 1);
  CHECK(weights[1].weight + weights[2].weight == Approx(1.0));
  auto field = [&](const BlobComponent& c) {
    const double d2 = glm::dot(hit->point - c.center, hit->point - c.center) / (c.radius * c.radius);
    return std::abs(c.strength * (1 - d2) * (1 - d2));
  };
  CHECK(weights[1].weight == Approx(field(pos) / (field(pos) + field(neg))));
}
