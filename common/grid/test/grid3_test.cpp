#include "auvmap/common/grid3.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

using ::testing::HasSubstr;

TEST(Grid3, CellCenterAndCellOfAreInverse) {
  const Grid3 g({4, 5, 3}, Vector3(2.0, 1.0, 0.5), Vector3(-4.0, 10.0, 1.0));
  for (std::size_t n = 0; n < g.size(); ++n) {
    const CellIndex c = g.Unlinear(n);
    EXPECT_EQ(g.Linear(c), n);
    const auto back = g.CellOf(g.CellCenter(c));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, c);
  }
  EXPECT_EQ(g.size(), 60u);
  EXPECT_TRUE(g.CellCenter(CellIndex{0, 0, 0}).isApprox(Vector3(-3.0, 10.5, 1.25)));
}

TEST(Grid3, PointsOnTheFarFaceBelongToTheLastCell) {
  const Grid3 g({4, 5, 3}, Vector3(1, 1, 1), Vector3::Zero());
  const auto c = g.CellOf(Vector3(4.0, 5.0, 3.0));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(*c, (CellIndex{3, 4, 2}));
  EXPECT_FALSE(g.CellOf(Vector3(4.0001, 1, 1)).has_value());
  EXPECT_FALSE(g.CellOf(Vector3(-0.0001, 1, 1)).has_value());
  EXPECT_FALSE(g.CellOf(Vector3(std::nan(""), 1, 1)).has_value());
}

TEST(Grid3, NeighbourhoodIsClippedToTheGrid) {
  const Grid3 g({4, 4, 2}, Vector3(1, 1, 1), Vector3::Zero());
  int count = 0;
  g.ForEachNeighbour(CellIndex{0, 0, 0}, 1, [&](const CellIndex& c) {
    EXPECT_TRUE(g.InBounds(c));
    ++count;
  });
  EXPECT_EQ(count, 2 * 2 * 2);
  count = 0;
  g.ForEachNeighbour(CellIndex{1, 1, 0}, 1, [&](const CellIndex&) { ++count; });
  EXPECT_EQ(count, 3 * 3 * 2);
  count = 0;
  g.ForEachFaceNeighbour(CellIndex{0, 2, 1}, [&](const CellIndex&) { ++count; });
  EXPECT_EQ(count, 4);
}

TEST(Grid3, RejectsBadDimensionsWithFieldValueAndRule) {
  try {
    Grid3({4, 0, 2}, Vector3(1, 1, 1), Vector3::Zero());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("grid.cells[1] (east) = 0: must be >= 1"));
  }
  try {
    Grid3({4, 4, 2}, Vector3(1, -1, 1), Vector3::Zero());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("grid.spacing_m[1] (east) = -1: must be finite and > 0"));
  }
}

}  // namespace
}  // namespace auvmap
