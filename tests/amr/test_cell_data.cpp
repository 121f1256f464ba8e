// CellData layout: x fastest, one component after another, ghosts around the valid box; bad sizes
// are errors, not crashes.
#include <gtest/gtest.h>

#include "amr/CellData.h"

using namespace valveflow::amr;

TEST(CellData, StorageIsXFastestThenComponents) {
  CellData<3> d(Box<3>({2, 3, 4}, {5, 7, 9}), 2, 1);
  EXPECT_EQ(d.ghost_box(), Box<3>({1, 2, 3}, {6, 8, 10}));
  EXPECT_EQ(d.stride(0), 1);
  EXPECT_EQ(d.stride(1), 6);
  EXPECT_EQ(d.stride(2), 6 * 7);
  EXPECT_EQ(d.comp_stride(), 6 * 7 * 8);
  EXPECT_EQ(d.size(), static_cast<std::size_t>(2 * 6 * 7 * 8));
  d(IntVect<3>(2, 3, 4), 1) = 5.0;
  EXPECT_EQ(d.data()[d.offset(IntVect<3>(2, 3, 4), 1)], 5.0);
  EXPECT_EQ(&d(IntVect<3>(3, 3, 4)) - &d(IntVect<3>(2, 3, 4)), 1);
  auto v = d.view();
  EXPECT_EQ(v(IntVect<3>(2, 3, 4), 1), 5.0);
}

TEST(CellData, LoopVisitsEveryCellOnceInStorageOrder) {
  CellData<2> d(Box<2>({-3, 1}, {4, 6}), 1, 2);
  std::ptrdiff_t last = -1;
  int n = 0;
  for_each_cell(d.ghost_box(), [&](const IntVect<2>& i) {
    const auto o = d.offset(i);
    EXPECT_EQ(o, last + 1);
    last = o;
    ++n;
  });
  EXPECT_EQ(n, d.ghost_box().num_cells());
}

TEST(CellData, BadInputIsAnError) {
  EXPECT_THROW(CellData<2>(Box<2>({0, 0}, {3, 3}), 1, -1), valveflow::InputError);
  EXPECT_THROW(CellData<2>(Box<2>({0, 0}, {3, 3}), 0, 1), valveflow::InputError);
}

TEST(FaceData, FaceBoxesHaveOneMoreFaceAlongTheirAxis) {
  FaceData<3> f(Box<3>({0, 0, 0}, {3, 4, 5}), 1, 0);
  EXPECT_EQ(f[0].box(), Box<3>({0, 0, 0}, {4, 4, 5}));
  EXPECT_EQ(f[1].box(), Box<3>({0, 0, 0}, {3, 5, 5}));
  EXPECT_EQ(f[2].box(), Box<3>({0, 0, 0}, {3, 4, 6}));
}

TEST(CellData, OutOfRangeAccessIsAnErrorInTheBoundsCheckedBuild) {
#ifdef VALVEFLOW_BOUNDS_CHECK
  CellData<2> p(Box<2>({0, 0}, {3, 3}), 2, 1);
  EXPECT_NO_THROW(p(IntVect<2>{-1, 4}, 1));  // a ghost cell, the last component
  try {
    p(IntVect<2>{5, 0}, 0) = 1.0;
    ADD_FAILURE() << "an access beyond the ghost cells went unchecked";
  } catch (const valveflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cell (5, 0)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(p(IntVect<2>{0, 0}, 2), valveflow::Error);
  EXPECT_THROW(p(IntVect<2>{0, -2}, -1), valveflow::Error);
#else
  GTEST_SKIP() << "built without VALVEFLOW_BOUNDS_CHECKS (the sanitizer build has them)";
#endif
}
