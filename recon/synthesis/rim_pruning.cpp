#include "recon/synthesis/rim_pruning.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace umbra::recon::synthesis {
namespace {

// A face by its vertex positions (and albedos), rounded to 1e-11 m (1e-11 of the albedo): the same face
// of two meshes of nearly the same field. Away from a removed blob the vertices agree to rounding (the
// field's sums are taken in another order when the blob set changes), far below what a render resolves.
using FaceKey = std::array<std::int64_t, 12>;

struct FaceKeyHash {
  size_t operator()(const FaceKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::int64_t v : k) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

FaceKey KeyOf(const Mesh& mesh, int f) {
  FaceKey key{};
  for (int k = 0; k < 3; ++k) {
    const int v = mesh.faces[f][k];
    for (int a = 0; a < 3; ++a) key[3 * k + a] = std::llround(mesh.vertices[v][a] * 1e11);
    if (!mesh.vertex_albedo.empty()) key[9 + k] = std::llround(mesh.vertex_albedo[v] * 1e11);
  }
  return key;
}

// The faces of `mesh` listed in `faces`, with their vertices (and albedos, material).
Mesh FacesOf(const Mesh& mesh, const std::vector<int>& faces) {
  Mesh part;
  part.material = mesh.material;
  part.albedo = mesh.albedo;
  std::vector<int> index(mesh.vertices.size(), -1);
  for (int f : faces) {
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      int& v = index[mesh.faces[f][k]];
      if (v < 0) {
        v = part.num_vertices();
        part.vertices.push_back(mesh.vertices[mesh.faces[f][k]]);
        if (!mesh.vertex_albedo.empty()) part.vertex_albedo.push_back(mesh.vertex_albedo[mesh.faces[f][k]]);
      }
      t[k] = v;
    }
    part.faces.push_back(t);
  }
  return part;
}

// The faces of `from` that `to` does not have (as a multiset of keys).
std::vector<int> FacesNotIn(const Mesh& from, const Mesh& to) {
  std::unordered_map<FaceKey, int, FaceKeyHash> count;
  for (int f = 0; f < to.num_faces(); ++f) ++count[KeyOf(to, f)];
  std::vector<int> missing;
  for (int f = 0; f < from.num_faces(); ++f) {
    auto it = count.find(KeyOf(from, f));
    if (it == count.end() || it->second == 0)
      missing.push_back(f);
    else
      --it->second;
  }
  return missing;
}

// Relative rounding error allowed per bin on each transport term: the float kernel's element sums and the
// float histograms (2^-24 each) with a wide margin.
constexpr double kTransportRounding = 1e-6;

}  // namespace

Result<RimPruningReport> PruneUnsupportedRim(SynthesisObjective* objective, const RimPruningOptions& options,
                                             BlobField* field) {
  RimPruningReport report;
  // The current surface: its mesh and its transport, known either exactly (a full render) or as an estimate
  // with a bound on every bin's error (`error`, after removals kept on their estimate); its objective and a
  // bound on that one's error (0 when exact).
  struct Surface {
    LevelSetMesh lsm;
    std::vector<double> a, error;
    double value = 0, bound = 0;
  };
  auto render_whole = [&](Surface* s) -> Status {
    UMBRA_RETURN_IF_ERROR(objective->Transport(s->lsm.mesh, &s->a));
    ++report.full_renders;
    report.rendered_faces += s->lsm.mesh.num_faces();
    s->error.assign(s->a.size(), 0.0);
    s->value = objective->ValueOf(s->a, s->lsm.mesh, false).value;
    s->bound = 0;
    return Status::Ok();
  };
  Surface current;
  UMBRA_ASSIGN_OR_RETURN(current.lsm, objective->MeshOf(*field));
  UMBRA_RETURN_IF_ERROR(render_whole(&current));
  report.trials = 1;
  const double spacing = options.spacing;
  std::vector<double> a_lost, a_gained;
  for (int pass = 0; pass < options.max_passes; ++pass) {
    std::vector<Blob> blobs = field->blobs();
    std::vector<int> rim, neighbours(blobs.size(), 0);
    for (size_t i = 0; i < blobs.size(); ++i) {
      for (size_t j = 0; j < blobs.size(); ++j)
        neighbours[i] += j != i && (blobs[i].centre - blobs[j].centre).norm() < 1.5 * spacing;
      if (neighbours[i] < 6) rim.push_back(static_cast<int>(i));
    }
    std::stable_sort(rim.begin(), rim.end(), [&](int a, int b) { return neighbours[a] < neighbours[b]; });
    std::vector<bool> removed(blobs.size(), false);
    int removed_count = 0;
    for (int i : rim) {
      if (static_cast<int>(blobs.size()) - removed_count <= 1 || report.trials >= options.max_trials) break;
      std::vector<Blob> trial;
      for (size_t j = 0; j < blobs.size(); ++j)
        if (!removed[j] && static_cast<int>(j) != i) trial.push_back(blobs[j]);
      Surface candidate;
      UMBRA_ASSIGN_OR_RETURN(candidate.lsm, objective->MeshOf(BlobField(trial, field->sigma0())));
      ++report.trials;
      bool decided = false, keep = false;
      if (options.partial_renders) {
        const Mesh& from = current.lsm.mesh;
        const Mesh& to = candidate.lsm.mesh;
        const std::vector<int> lost = FacesNotIn(from, to), gained = FacesNotIn(to, from);
        if (lost.size() + gained.size() < to.faces.size()) {
          a_lost.assign(current.a.size(), 0.0);
          a_gained.assign(current.a.size(), 0.0);
          if (!lost.empty()) UMBRA_RETURN_IF_ERROR(objective->Transport(FacesOf(from, lost), &a_lost));
          if (!gained.empty()) UMBRA_RETURN_IF_ERROR(objective->Transport(FacesOf(to, gained), &a_gained));
          report.partial_renders += !lost.empty() + !gained.empty();
          report.rendered_faces += static_cast<double>(lost.size() + gained.size());
          const size_t n = current.a.size();
          candidate.a.resize(n);
          candidate.error.resize(n);
          for (size_t k = 0; k < n; ++k) {
            candidate.a[k] = current.a[k] - a_lost[k] + a_gained[k];
            candidate.error[k] =
                current.error[k] + kTransportRounding * (current.a[k] + a_lost[k] + a_gained[k]);
          }
          const SynthesisObjective::TransportValue estimate = objective->ValueOf(candidate.a, to, true);
          // |J(estimate) - J(full render)| <= sum |dJ/da| |error of a| (the scale is optimal: no first-order
          // term from it), doubled for the linearisation.
          double bound = 0;
          for (size_t k = 0; k < n; ++k) bound += std::abs(estimate.dD_da[k]) * candidate.error[k];
          candidate.value = estimate.value;
          candidate.bound = 2.0 * bound / objective->no_surface_deviance();
          // Decided when the two values' ranges do not overlap: as a full render of both would decide.
          if (candidate.value - candidate.bound > current.value + current.bound) decided = true, keep = false;
          if (candidate.value + candidate.bound <= current.value - current.bound) decided = true, keep = true;
        }
      }
      if (!decided) {
        // Too close to call (or not estimated): both surfaces rendered whole, compared exactly.
        if (current.bound > 0) UMBRA_RETURN_IF_ERROR(render_whole(&current));
        UMBRA_RETURN_IF_ERROR(render_whole(&candidate));
        keep = candidate.value <= current.value;
      }
      if (keep) {
        removed[i] = true, ++removed_count;
        current = std::move(candidate);
      }
    }
    report.removed += removed_count;
    if (removed_count == 0) break;
    std::vector<Blob> kept;
    for (size_t j = 0; j < blobs.size(); ++j)
      if (!removed[j]) kept.push_back(blobs[j]);
    *field = BlobField(kept, field->sigma0());
  }
  return report;
}

}  // namespace umbra::recon::synthesis
