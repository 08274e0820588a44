#include "geometry/primitives.h"

#include <catch2/catch.hpp>

using namespace solidray;

TEST_CASE("sphere: ray through the centre enters and leaves at radius", "[geometry]") {
  const Sphere s{{0, 0, 5}, 1};
  const auto span = intersect_span(Ray{{0, 0, 0}, {0, 0, 1}}, s);
  REQUIRE(span);
  CHECK(span->enter.t == Approx(4.0));
  CHECK(span->exit.t == Approx(6.0));
  CHECK(span->enter.normal.z < 0);
}
