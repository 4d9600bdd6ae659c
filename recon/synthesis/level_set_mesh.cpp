#include "recon/synthesis/level_set_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "recon/internal/marching_cubes_walk.h"

namespace umbra::recon::synthesis {
namespace {

// The point of the edge from `a` (length h along `axis`) where f = level, bracketed by fa - level and
// fb - level of opposite signs: Newton steps, bisection when a step leaves the bracket.
Eigen::Vector3d EdgeRoot(const BlobField& field, const Eigen::Vector3d& a, int axis, double h, double fa,
                         double fb, int iterations, Eigen::Vector3d* grad) {
  const double level = field.level();
  double lo = 0, hi = 1;
  const bool rising = fb > fa;  // phi(t) increasing over the bracket
  double t = std::clamp((level - fa) / (fb - fa), 0.0, 1.0);
  Eigen::Vector3d x = a;
  for (int it = 0; it <= iterations; ++it) {
    x = a;
    x[axis] += t * h;
    const double phi = field.ValueAndGradient(x, grad) - level;
    if (it == iterations || std::abs(phi) < 1e-13 * level) break;
    if ((phi < 0) == rising)
      lo = t;
    else
      hi = t;
    const double slope = h * (*grad)[axis];
    double next = slope != 0 ? t - phi / slope : -1;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    t = next;
  }
  return x;
}

// f at the nodes lo + h (ix, iy, iz) of an n.x() x n.y() x n.z() grid (Volume::index order), blob by blob:
// each blob adds w exp(-r^2 / 2 sigma^2) to the nodes within its cut-off (the terms BlobField::Value sums),
// the Gaussian factored per axis, instead of searching the blobs near every node. Threads own planes of x
// and every node sums its blobs in blob order, so the values do not depend on the thread count.
std::vector<double> SampleField(const BlobField& field, const Eigen::Vector3d& lo, double h,
                                const Eigen::Vector3i& n) {
  // Per blob and axis: the first node within the cut-off, and the offsets^2 and Gaussian factors from there.
  struct Axis {
    int first = 0, count = 0;
    std::vector<double> d2, g;
  };
  const std::vector<Blob>& blobs = field.blobs();
  std::vector<std::array<Axis, 3>> axes(blobs.size());
  for (size_t b = 0; b < blobs.size(); ++b) {
    const double reach = BlobField::kCutoffSigmas * blobs[b].sigma;
    for (int a = 0; a < 3; ++a) {
      const double c = blobs[b].centre[a];
      Axis& ax = axes[b][a];
      ax.first = std::max(0, static_cast<int>(std::floor((c - reach - lo[a]) / h)));
      const int last = std::min(n[a] - 1, static_cast<int>(std::ceil((c + reach - lo[a]) / h)));
      ax.count = std::max(0, last - ax.first + 1);
      for (int i = 0; i < ax.count; ++i) {
        const double d = lo[a] + h * (ax.first + i) - c;
        ax.d2.push_back(d * d);
        ax.g.push_back(std::exp(-0.5 * d * d / (blobs[b].sigma * blobs[b].sigma)));
      }
    }
  }
  std::vector<double> values(static_cast<size_t>(n.x()) * n.y() * n.z(), 0.0);
#pragma omp parallel for schedule(static)
  for (int ix = 0; ix < n.x(); ++ix)
    for (size_t b = 0; b < blobs.size(); ++b) {
      const Axis &X = axes[b][0], &Y = axes[b][1], &Z = axes[b][2];
      const int i = ix - X.first;
      if (i < 0 || i >= X.count) continue;
      const double r2max =
          BlobField::kCutoffSigmas * BlobField::kCutoffSigmas * blobs[b].sigma * blobs[b].sigma;
      const double wx = blobs[b].weight * X.g[i];
      for (int j = 0; j < Y.count; ++j) {
        const double dxy = X.d2[i] + Y.d2[j], wxy = wx * Y.g[j];
        double* row = values.data() + (static_cast<size_t>(ix) * n.y() + Y.first + j) * n.z() + Z.first;
#pragma omp simd
        for (int k = 0; k < Z.count; ++k) row[k] += dxy + Z.d2[k] <= r2max ? wxy * Z.g[k] : 0.0;
      }
    }
  return values;
}

}  // namespace

Status LevelSetMeshOptions::Validate() const {
  if (!(spacing > 0)) return InvalidArgumentError("level-set mesh: spacing must be > 0");
  if (root_iterations < 0) return InvalidArgumentError("level-set mesh: root_iterations must be >= 0");
  return Status::Ok();
}

LevelSetMesh MeshLevelSet(const BlobField& field, const LevelSetMeshOptions& options) {
  LevelSetMesh out;
  if (field.num_blobs() == 0) return out;
  const double h = options.spacing;
  Bounds b = field.SupportBounds();
  // Grid nodes on the fixed lattice h Z^3 (so that moving a blob moves no node and the mesh is a smooth
  // function of the parameters), with a spacing of margin (f < level there).
  const Eigen::Vector3d lo(h * (std::floor(b.xmin / h) - 1), h * (std::floor(b.ymin / h) - 1),
                           h * (std::floor(b.zmin / h) - 1));
  const int nx = static_cast<int>(std::ceil((b.xmax - lo.x()) / h)) + 2;
  const int ny = static_cast<int>(std::ceil((b.ymax - lo.y()) / h)) + 2;
  const int nz = static_cast<int>(std::ceil((b.zmax - lo.z()) / h)) + 2;
  Volume& v = out.samples;
  v = Volume::Zeros(Bounds{lo.x() - 0.5 * h, lo.x() + (nx - 0.5) * h, lo.y() - 0.5 * h,
                           lo.y() + (ny - 0.5) * h, lo.z() - 0.5 * h, lo.z() + (nz - 0.5) * h},
                    nx, ny, nz);
  const std::vector<double> values = SampleField(field, lo, h, Eigen::Vector3i(nx, ny, nz));
  for (size_t i = 0; i < values.size(); ++i) v.values[i] = static_cast<float>(values[i]);

  const double level = field.level();
  Mesh all;
  std::vector<std::int8_t> axis_of;
  std::vector<Eigen::Vector3d> grad_of;
  auto above = [&](int ix, int iy, int iz) { return values[v.index(ix, iy, iz)] > level; };
  auto make_vertex = [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b, int axis) {
    Eigen::Vector3d g;
    const Eigen::Vector3d x =
        EdgeRoot(field, lo + h * a.cast<double>(), axis, h, values[v.index(a.x(), a.y(), a.z())],
                 values[v.index(b.x(), b.y(), b.z())], options.root_iterations, &g);
    all.vertices.push_back(x);
    axis_of.push_back(static_cast<std::int8_t>(axis));
    grad_of.push_back(g);
    return all.num_vertices() - 1;
  };
  MarchCells(nx, ny, nz, above, make_vertex, &all.faces);
  out.faces_before_culling = all.num_faces();

  // Cull faces that face away from every wall point: the plane test n.(p - x) over the corners of the wall
  // points' bounding box (a superset of the points, so conservative) and the face's three vertices.
  std::vector<Eigen::Vector3d> corners;
  if (!options.facing_points.empty()) {
    Eigen::Vector3d plo = options.facing_points[0], phi = plo;
    for (const auto& p : options.facing_points) plo = plo.cwiseMin(p), phi = phi.cwiseMax(p);
    for (int c = 0; c < 8; ++c)
      corners.emplace_back(c & 1 ? phi.x() : plo.x(), c & 2 ? phi.y() : plo.y(), c & 4 ? phi.z() : plo.z());
  }
  std::vector<int> remap(all.num_vertices(), -1);
  for (const Eigen::Vector3i& f : all.faces) {
    if (!corners.empty()) {
      const Eigen::Vector3d n =
          (all.vertices[f[1]] - all.vertices[f[0]]).cross(all.vertices[f[2]] - all.vertices[f[0]]);
      bool seen = false;
      for (const auto& p : corners)
        for (int k = 0; k < 3 && !seen; ++k) seen = n.dot(p - all.vertices[f[k]]) > 0;
      if (!seen) continue;
    }
    Eigen::Vector3i g;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[f[k]];
      if (r < 0) {
        r = out.mesh.num_vertices();
        out.mesh.vertices.push_back(all.vertices[f[k]]);
        out.vertex_axis.push_back(axis_of[f[k]]);
        out.vertex_grad.push_back(grad_of[f[k]]);
      }
      g[k] = r;
    }
    out.mesh.faces.push_back(g);
  }
  return out;
}

void ChainVertexGradient(const BlobField& field, const LevelSetMesh& mesh,
                         const std::vector<Eigen::Vector3d>& dL_dvertices, double* grad) {
  for (int i = 0; i < mesh.mesh.num_vertices(); ++i) {
    const int axis = mesh.vertex_axis[i];
    const double gf = mesh.vertex_grad[i][axis];
    if (gf == 0) continue;
    // dL/dtheta += dL/dx . dx/dtheta = -(dL/dx)_axis / (grad f)_axis * df/dtheta.
    field.AccumulateParameterGradient(mesh.mesh.vertices[i], -dL_dvertices[i][axis] / gf, grad);
  }
}

double MeshArea(const Mesh& mesh, std::vector<Eigen::Vector3d>* dA, const Eigen::Vector3d* projection) {
  if (dA) dA->assign(mesh.vertices.size(), Eigen::Vector3d::Zero());
  double area = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    // The area gradient at a vertex is half the unit normal crossed with the opposite edge; the projected
    // area |n . d| / 2 has d sign(n . d) in place of the unit normal (n . d = a . (b x d) + ...).
    const double len = projection ? std::abs(n.dot(*projection)) : n.norm();
    area += 0.5 * len;
    if (!dA || len == 0) continue;
    const Eigen::Vector3d u = projection ? Eigen::Vector3d(*projection * (n.dot(*projection) > 0 ? 1 : -1))
                                         : Eigen::Vector3d(n / len);
    (*dA)[f[0]] += 0.5 * u.cross(c - b);
    (*dA)[f[1]] += 0.5 * u.cross(a - c);
    (*dA)[f[2]] += 0.5 * u.cross(b - a);
  }
  return area;
}

}  // namespace umbra::recon::synthesis
