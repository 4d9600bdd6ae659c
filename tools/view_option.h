// The --view option of the commands that draw pictures of the hidden scene (core/figure_axes.h).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "core/figure_axes.h"

namespace umbra::tools {

inline CLI::Option* AddViewOption(CLI::App& sub, PictureView* view) {
  const std::map<std::string, PictureView> views = {
      {PictureViewName(PictureView::kWall), PictureView::kWall},
      {PictureViewName(PictureView::kBehind), PictureView::kBehind}};
  return sub
      .add_option("--view", *view,
                  "pictures seen from the wall (wall: +x to the left, the default) or from behind the scene "
                  "(behind: +x to the right)")
      ->transform(CLI::CheckedTransformer(views, CLI::ignore_case));
}

}  // namespace umbra::tools
