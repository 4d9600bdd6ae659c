// The pictures' view (docs/formats.md, core/figure_axes.h): seen from the wall, a built-in letter reads
// correctly. builtin:L simulated, reconstructed and its depth map read back: the upright on the reader's
// left, the foot pointing right; --view behind changes the pictures only.
#include <gtest/gtest.h>

#include "core/exr_io.h"
#include "core/json_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

struct Centroid {
  double column = 0, row = 0;
  int pixels = 0;
};
// The centroid of the surface pixels (finite depth) in rows [row0, row1).
Centroid SurfaceCentroid(const Image& depth, int row0, int row1) {
  Centroid c;
  for (int y = row0; y < row1; ++y)
    for (int x = 0; x < depth.width; ++x)
      if (std::isfinite(depth.at(x, y))) c.column += x, c.row += y, ++c.pixels;
  if (c.pixels) c.column /= c.pixels, c.row /= c.pixels;
  return c;
}

TEST(ViewConventionCli, BuiltinLReadsCorrectlySeenFromTheWall) {
  testing::TempDir dir;
  const auto sim = testing::RunUmbra({"simulate", "--scene", "builtin:L", "--grid", "24x24", "--wall-size",
                                      "1", "--bins", "512", "--noiseless", "--out", dir.file("l.h5")});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  for (const char* view : {"wall", "behind"}) {
    const auto r = testing::RunUmbra({"reconstruct", "--method", "lct", "--in", dir.file("l.h5"), "--out",
                                      dir.file(view), "--view", view});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto report = ReadJsonFile(dir.file(std::string(view) + "/report.json"));
    ASSERT_TRUE(report.ok());
    EXPECT_EQ((*report)["pictures"]["view"], view);
    EXPECT_EQ((*report)["pictures"]["title"], "l, lct");
  }
  auto depth = ReadExr(dir.file("wall/depth.exr"));
  ASSERT_TRUE(depth.ok()) << depth.status().message();
  const int w = depth->width, h = depth->height;
  // The letter is 0.5 m tall in a 1 m wall: rows h/4 .. 3h/4. Its upper part is the upright alone.
  const Centroid upright = SurfaceCentroid(*depth, h / 4, h / 2);
  ASSERT_GT(upright.pixels, 10);
  EXPECT_LT(upright.column, w / 2.0 - 2) << "the upright is not on the reader's left: the letter is mirrored";
  // The foot (the lowest rows of the letter) reaches further right than the upright.
  const Centroid all = SurfaceCentroid(*depth, 0, h);
  int bottom = 0;
  for (int y = 0; y < h; ++y)
    if (SurfaceCentroid(*depth, y, y + 1).pixels > 0) bottom = y;
  const Centroid foot = SurfaceCentroid(*depth, bottom - 1, bottom + 1);
  EXPECT_GT(foot.column, upright.column + 2);
  EXPECT_GT(all.row, h / 2.0);  // more of the letter below its middle (the foot) than above
  // The view is a matter of pictures: the depth data are the same.
  auto behind = ReadExr(dir.file("behind/depth.exr"));
  ASSERT_TRUE(behind.ok());
  EXPECT_EQ(SurfaceCentroid(*behind, h / 4, h / 2).column, upright.column);
}

TEST(ViewConventionCli, UnknownViewIsABadUsage) {
  testing::TempDir dir;
  const auto r = testing::RunUmbra({"simulate", "--scene", "builtin:L", "--grid", "4x4", "--bins", "64",
                                    "--out", dir.file("c.h5"), "--view", "sideways"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--view"), std::string::npos) << r.err;
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
  // diagnose draws its residual figures in the same views.
  const auto d = testing::RunUmbra({"diagnose", "--in", dir.file("c.h5"), "--scene", dir.file("m.ply"),
                                    "--out", dir.file("d"), "--view", "sideways"});
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.err.find("--view"), std::string::npos) << d.err;
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
}

}  // namespace
}  // namespace umbra
