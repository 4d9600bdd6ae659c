// core/figure.h: a picture of known content lands where its axes say, ticks sit at their values, the
// colour bar runs from lo to hi, NaN pixels are marked, a log plot spaces decades evenly.
#include "core/figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/figure_axes.h"
#include "core/wall_pictures.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

bool Dark(Rgb8 c) { return c[0] < 100 && c[1] < 100 && c[2] < 100; }

// A 4 x 3 picture, 0 everywhere but one bright pixel and one NaN, x from 1 m (left) to -1 m (right).
ImageFigure KnownPicture() {
  ImagePanel p;
  p.image = Image::Zeros(4, 3);
  p.image.at(1, 2) = 1.0f;
  p.image.at(3, 0) = NAN;
  p.colour = {Colormap::kViridis, 0.0, 1.0, "value (a.u.)"};
  p.x = {"x (m)", 1.0, -1.0};
  p.y = {"y (m)", -0.75, 0.75};
  return {"known", {p}};
}

TEST(Figure, ImagePixelsLandWhereTheAxesSay) {
  auto r = RenderImageFigure(KnownPicture());
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->plots.size(), 1u);
  const PixelBox b = r->plots[0];
  EXPECT_EQ(b.width % 4, 0);  // enlarged by an integer factor: every data pixel the same size
  EXPECT_EQ(b.height % 3, 0);
  EXPECT_GE(b.width, 480);
  // The bright pixel's block: find its bounds in the raster.
  const Rgb8 bright = ColormapRgb(Colormap::kViridis, 1.0);
  int x0 = r->width, x1 = -1, y0 = r->height, y1 = -1;
  for (int y = b.top; y < b.top + b.height; ++y)
    for (int x = b.left; x < b.left + b.width; ++x)
      if (r->at(x, y) == bright)
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  const int fx = b.width / 4, fy = b.height / 3;
  EXPECT_EQ(x0, b.left + fx);
  EXPECT_EQ(x1, b.left + 2 * fx - 1);
  EXPECT_EQ(y0, b.top + 2 * fy);
  EXPECT_EQ(y1, b.top + 3 * fy - 1);
  // Its centre maps back to the data coordinate of column 1 (x = 0.25 m) and row 2 (y = -0.5 m).
  const double cx = 0.5 * (x0 + x1 + 1), cy = 0.5 * (y0 + y1 + 1);
  EXPECT_NEAR(1.0 + (cx - b.left) / b.width * (-2.0), 0.25, 1e-9);
  EXPECT_NEAR(0.75 - (cy - b.top) / b.height * 1.5, -0.5, 1e-9);
  // The NaN pixel (top right) is drawn in the NaN colour, the zeros in the map's bottom colour.
  EXPECT_EQ(r->at(b.left + b.width - 2, b.top + 1), NanRgb());
  EXPECT_EQ(r->at(b.left + 1, b.top + 1), ColormapRgb(Colormap::kViridis, 0.0));
}

TEST(Figure, TicksSitAtTheirValues) {
  auto r = RenderImageFigure(KnownPicture());
  ASSERT_TRUE(r.ok());
  const PixelBox b = r->plots[0];
  const int below = b.top + b.height + 3;  // on the tick marks under the plotted area
  for (double t : LinearTicks(1.0, -1.0)) {
    const int px = static_cast<int>(std::lround(b.left + (t - 1.0) / -2.0 * (b.width - 1)));
    EXPECT_TRUE(Dark(r->at(px, below))) << "no tick at x = " << t;
  }
  // Between two ticks there is no mark.
  EXPECT_FALSE(Dark(r->at(b.left + b.width / 10, below)));
  const int left = b.left - 3;
  for (double t : LinearTicks(-0.75, 0.75)) {
    const int py = static_cast<int>(std::lround(b.top + b.height - 1 - (t + 0.75) / 1.5 * (b.height - 1)));
    EXPECT_TRUE(Dark(r->at(left, py))) << "no tick at y = " << t;
  }
  // Text was drawn: the title row and the label row below the ticks hold dark pixels.
  int title = 0, labels = 0;
  for (int x = 0; x < r->width; ++x) {
    for (int y = 0; y < 30; ++y) title += Dark(r->at(x, y));
    for (int y = b.top + b.height + 8; y < b.top + b.height + 22; ++y) labels += Dark(r->at(x, y));
  }
  EXPECT_GT(title, 10);
  EXPECT_GT(labels, 50);
}

TEST(Figure, ColourBarRunsFromLoAtTheBottomToHiAtTheTop) {
  auto r = RenderImageFigure(KnownPicture());
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->colour_bars.size(), 1u);
  const PixelBox c = r->colour_bars[0];
  EXPECT_EQ(r->at(c.left + c.width / 2, c.top), ColormapRgb(Colormap::kViridis, 1.0));
  EXPECT_EQ(r->at(c.left + c.width / 2, c.top + c.height - 1), ColormapRgb(Colormap::kViridis, 0.0));
  EXPECT_TRUE(Dark(r->at(c.left + c.width + 3, c.top)));  // the tick at hi = 1
}

TEST(Figure, LogPlotSpacesDecadesEvenly) {
  LineFigure f;
  f.title = "log";
  f.x_label = "x";
  LinePanel p;
  p.log_y = true;
  p.series.push_back({"data", {0, 1, 2, 3}, {1, 10, 100, 1000}, true, {255, 0, 0}});
  f.panels = {p};
  auto r = RenderLineFigure(f);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const PixelBox b = r->plots[0];
  // The red dots' centres, each pixel given to the nearest of the four x positions (below the legend).
  std::vector<double> cx(4, 0), cy(4, 0), n(4, 0);
  for (int y = b.top + 40; y < b.top + b.height; ++y)
    for (int x = b.left; x < b.left + b.width; ++x) {
      const Rgb8 c = r->at(x, y);
      if (c[0] > 200 && c[1] < 60 && c[2] < 60) {
        const int k = static_cast<int>(std::lround(3.0 * (x - b.left) / (b.width - 1)));
        cx[k] += x, cy[k] += y, n[k] += 1;
      }
    }
  for (int k = 0; k < 4; ++k) {
    ASSERT_GT(n[k], 0) << "dot " << k << " missing";
    cx[k] /= n[k], cy[k] /= n[k];
  }
  EXPECT_NEAR(cx[0], b.left, 2.0);
  EXPECT_NEAR(cx[3], b.left + b.width - 1, 2.0);
  // Equal steps in log y: 1 -> 10 -> 100 -> 1000 climb by the same number of pixels.
  for (int k = 1; k < 3; ++k) EXPECT_NEAR(cy[k] - cy[k - 1], cy[k + 1] - cy[k], 1.0);
  EXPECT_LT(cy[3], cy[0] - 100);
}

TEST(Figure, WallMapsFollowTheView) {
  // A 3 x 1 map over x = -1, 0, 1 in the wall view: column 0 holds the largest x (the reader's left).
  Image wall = Image::Zeros(3, 1);
  wall.at(0, 0) = 1.0f;  // x = +1
  const ColourScale c{Colormap::kGray, 0, 1, "a.u."};
  const ImagePanel seen_from_wall = WallMapPanel(wall, {-1, 0, 1}, {0}, PictureView::kWall, c);
  EXPECT_EQ(seen_from_wall.image.at(0, 0), 1.0f);
  EXPECT_DOUBLE_EQ(seen_from_wall.x.first, 1.5);  // left edge: the largest x
  EXPECT_DOUBLE_EQ(seen_from_wall.x.last, -1.5);
  const ImagePanel behind = WallMapPanel(wall, {-1, 0, 1}, {0}, PictureView::kBehind, c);
  EXPECT_EQ(behind.image.at(2, 0), 1.0f);  // x = +1 now on the right
  EXPECT_DOUBLE_EQ(behind.x.first, -1.5);
  EXPECT_DOUBLE_EQ(behind.x.last, 1.5);
  // Streaks: column k of the input is the point at x[k] (ascending); seen from the wall it is mirrored, time
  // runs down from the first shown bin.
  Image streak = Image::Zeros(3, 4);
  streak.at(2, 1) = 1.0f;  // x = +1, second bin
  const TimeAxis t{4, 1e-9, 2e-9, false};
  const ImagePanel s = StreakPanel(streak, {-1, 0, 1}, t, 1, PictureView::kWall, c);
  EXPECT_EQ(s.image.at(0, 1), 1.0f);
  EXPECT_DOUBLE_EQ(s.y.last, 3.0);   // top edge: bin 1 starts at 2 + 1 ns
  EXPECT_DOUBLE_EQ(s.y.first, 7.0);  // bottom edge: four bins later
  EXPECT_TRUE(RenderImageFigure({"streak", {s}}).ok());
}

TEST(Figure, BadFiguresAreRefusedAndWriteNothing) {
  testing::TempDir dir;
  ImageFigure f = KnownPicture();
  f.panels[0].x.last = f.panels[0].x.first;
  const Status s = WriteImageFigure(dir.file("a.png"), f);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("a.png"), std::string::npos);
  EXPECT_NE(s.message().find("x (m)"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.png")));
  LineFigure l;
  l.panels.resize(1);
  l.panels[0].series.push_back({"", {1, 2}, {1}, false, {}});
  EXPECT_FALSE(WriteLineFigure(dir.file("b.png"), l).ok());
  ASSERT_TRUE(WriteImageFigure(dir.file("c.png"), KnownPicture()).ok());
  EXPECT_TRUE(std::filesystem::exists(dir.file("c.png")));
}

}  // namespace
}  // namespace umbra
