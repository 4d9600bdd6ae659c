#include "core/wall_pictures.h"

#include <algorithm>

namespace umbra {

FigureAxis CellAxis(const std::string& label, const std::vector<double>& c) {
  if (c.empty()) return {label, 0, 1};
  const double half = c.size() > 1 ? 0.5 * (c.back() - c.front()) / (c.size() - 1) : 0.5;
  return {label, c.front() - half, c.back() + half};
}

Image MirrorColumns(const Image& image) {
  Image out = image;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) out.at(x, y) = image.at(image.width - 1 - x, y);
  return out;
}

ImagePanel WallMapPanel(const Image& wall_image, const std::vector<double>& x, const std::vector<double>& y,
                        PictureView view, const ColourScale& colour) {
  ImagePanel p;
  p.colour = colour;
  p.x = CellAxis("x on the wall (m)", x);
  p.y = CellAxis("y on the wall (m)", y);
  if (view == PictureView::kWall) {
    p.image = wall_image;
    std::swap(p.x.first, p.x.last);  // largest x at the left
  } else {
    p.image = MirrorColumns(wall_image);
  }
  return p;
}

ImagePanel StreakPanel(const Image& by_point, const std::vector<double>& x, const TimeAxis& time,
                       int first_bin, PictureView view, const ColourScale& colour) {
  ImagePanel p;
  p.colour = colour;
  p.x = CellAxis("x on the wall (m)", x);
  const double ns = 1e9, top = (time.start_s + first_bin * time.bin_width_s) * ns;
  p.y = {"time (ns)", top + by_point.height * time.bin_width_s * ns, top};  // time runs down
  if (view == PictureView::kWall) {
    p.image = MirrorColumns(by_point);
    std::swap(p.x.first, p.x.last);
  } else {
    p.image = by_point;
  }
  return p;
}

}  // namespace umbra
