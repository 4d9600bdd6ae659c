// Example input for `umbra evaluate`: the built-in letter T (0.5 m tall at 0.5 m, as in recon_test) as a
// ground-truth mesh, and its noiseless confocal captures at N x N over a 0.8 m wall, 256 bins of 32 ps.
//   evaluate_example OUT_DIR [N ...]     writes OUT_DIR/T.ply and OUT_DIR/T_<N>.h5 (default N: 32 64)
// then, per N and method:
//   umbra reconstruct --method lct --in OUT_DIR/T_32.h5 --out OUT_DIR/lct_32
//   umbra evaluate --recon OUT_DIR/lct_32 --truth OUT_DIR/T.ply --out OUT_DIR/lct_32.json
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/capture_io.h"
#include "core/mesh_io.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

int main(int argc, char** argv) {
  using namespace umbra;
  if (argc < 2) {
    std::fprintf(stderr, "usage: evaluate_example OUT_DIR [N ...]\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::vector<int> sizes;
  for (int i = 2; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {32, 64};
  std::filesystem::create_directories(dir);
  sim::SceneOptions so;
  so.depth_m = 0.5;
  so.size_m = 0.5;
  auto mesh = sim::MakeScene("builtin:T", so);
  if (!mesh.ok()) return std::fprintf(stderr, "%s\n", mesh.status().ToString().c_str()), 1;
  if (Status st = WritePly(*mesh, dir + "/T.ply"); !st.ok())
    return std::fprintf(stderr, "%s\n", st.ToString().c_str()), 1;
  std::printf("%s/T.ply: %d vertices, %d faces\n", dir.c_str(), mesh->num_vertices(), mesh->num_faces());
  for (int n : sizes) {
    if (n < 2) return std::fprintf(stderr, "grid size %d: expected >= 2\n", n), 2;
    Capture c;
    c.geometry = ScanGeometry::ConfocalGrid({n, n}, 0.8);
    c.time = TimeAxis{256, PicosecondsToSeconds(32), 0.0, false};
    const std::string path = dir + "/T_" + std::to_string(n) + ".h5";
    Status st = sim::RenderTransients(*mesh, sim::RenderOptions{}, &c);
    if (st.ok()) st = WriteCapture(c, path);
    if (!st.ok()) return std::fprintf(stderr, "%s\n", st.ToString().c_str()), 1;
    std::printf("%s: %d x %d confocal, 256 bins of 32 ps\n", path.c_str(), n, n);
  }
  return 0;
}
