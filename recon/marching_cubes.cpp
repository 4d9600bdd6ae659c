#include "recon/marching_cubes.h"

#include "recon/internal/marching_cubes_walk.h"

namespace umbra::recon {
namespace {

constexpr int kNoEdge = -1;

int EdgeOf(int a, int b) {
  for (int e = 0; e < 12; ++e) {
    const auto [p, q] = EdgeCorners(e);
    if ((p == a && q == b) || (p == b && q == a)) return e;
  }
  return kNoEdge;
}

// The corners of face (axis, side) counter-clockwise seen from outside the cube (outward normal
// (2 side - 1) e_axis): with u = e_(axis+1), v = e_(axis+2), u x v = e_axis, the order (0,0) (1,0) (1,1)
// (0,1) turns about +e_axis; reversed for the face on the low side.
std::array<int, 4> FaceCorners(int axis, int side) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const int base = side << axis;
  std::array<int, 4> q = {base, base | (1 << u), base | (1 << u) | (1 << v), base | (1 << v)};
  if (side == 0) std::swap(q[1], q[3]);
  return q;
}

std::vector<std::array<int, 3>> TriangulateCase(int mask) {
  auto inside = [mask](int c) { return (mask >> c) & 1; };
  // next[e]: the crossing point that follows e along the loop (the surface boundary on one face runs from
  // where the counter-clockwise walk around the face enters the high corners to where it leaves them).
  std::array<int, 12> next;
  next.fill(kNoEdge);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const auto q = FaceCorners(axis, side);
      int entry[2], exit[2], entries = 0, exits = 0, first_entry_at = -1;
      for (int j = 0; j < 4; ++j) {
        const int a = q[j], b = q[(j + 1) % 4];
        if (!inside(a) && inside(b)) {
          if (first_entry_at < 0) first_entry_at = j;
          entry[entries++] = EdgeOf(a, b);
        }
      }
      // Exits in walk order starting after the first entry, so entry[i] pairs with the exit that follows.
      for (int s = 1; s <= 4 && first_entry_at >= 0; ++s) {
        const int j = (first_entry_at + s) % 4;
        const int a = q[j], b = q[(j + 1) % 4];
        if (inside(a) && !inside(b)) exit[exits++] = EdgeOf(a, b);
      }
      for (int i = 0; i < entries; ++i) next[entry[i]] = exit[i];
    }
  std::vector<std::array<int, 3>> triangles;
  std::array<bool, 12> used{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] == kNoEdge || used[start]) continue;
    std::vector<int> loop;
    for (int e = start; !used[e]; e = next[e]) {
      used[e] = true;
      loop.push_back(e);
    }
    for (size_t i = 1; i + 1 < loop.size(); ++i) triangles.push_back({loop[0], loop[i], loop[i + 1]});
  }
  return triangles;
}

}  // namespace

const std::array<std::vector<std::array<int, 3>>, 256>& MarchingCubesTable() {
  static const auto table = [] {
    std::array<std::vector<std::array<int, 3>>, 256> t;
    for (int mask = 0; mask < 256; ++mask) t[mask] = TriangulateCase(mask);
    return t;
  }();
  return table;
}

Mesh MarchingCubes(const Volume& v, float iso) {
  Mesh mesh;
  auto above = [&](int ix, int iy, int iz) { return v.at(ix, iy, iz) > iso; };
  auto make_vertex = [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b, int) {
    const float fa = v.at(a.x(), a.y(), a.z()), fb = v.at(b.x(), b.y(), b.z());
    const double t = (iso - fa) / static_cast<double>(fb - fa);
    mesh.vertices.emplace_back(v.x[a.x()] + t * (v.x[b.x()] - v.x[a.x()]),
                               v.y[a.y()] + t * (v.y[b.y()] - v.y[a.y()]),
                               v.z[a.z()] + t * (v.z[b.z()] - v.z[a.z()]));
    return mesh.num_vertices() - 1;
  };
  MarchCells(v.nx, v.ny, v.nz, above, make_vertex, &mesh.faces);
  return mesh;
}

Status IsosurfaceOptions::Validate() const {
  if (!(level > 0 && level < 1)) return InvalidArgumentError("iso level: expected a fraction in (0, 1)");
  return Status::Ok();
}

Mesh ExtractIsosurface(const Volume& volume, const IsosurfaceOptions& options) {
  const float peak = volume.max_value();
  if (!(peak > 0)) return Mesh{};
  return MarchingCubes(volume, static_cast<float>(options.level * peak));
}

}  // namespace umbra::recon
