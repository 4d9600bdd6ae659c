// The final rim pruning of the synthesis fit (recon/synthesis/rim_pruning.h): trials decided from the
// faces a removal changes must decide as a full render of every candidate does.
#include "recon/synthesis/rim_pruning.h"

#include <gtest/gtest.h>

#include "sim/scenes.h"
#include "sim/sensor_response.h"
#include "sim/transient_renderer.h"

namespace umbra::recon::synthesis {
namespace {

// A 12 x 12 confocal capture (0.5 m wide, 32 ps bins, Poisson counts) of a plate 0.28 m wide at 0.5 m,
// tilted 15 degrees, and a lattice of 9 x 9 blobs (4 cm apart, 0.32 m wide) in front of it: the blobs past
// the plate's edges spill beyond it, the rim pruning's case.
struct RimCase {
  Capture capture;
  BlobField field;
  double spacing = 0.04;
};

RimCase PlateWithSpill(bool per_blob_albedo) {
  RimCase r;
  sim::SceneOptions so;
  so.depth_m = 0.5;
  so.size_m = 0.28;
  so.tilt_deg = 15;
  auto plate = sim::MakeScene("builtin:plate", so);
  EXPECT_TRUE(plate.ok()) << plate.status().ToString();
  Capture& c = r.capture;
  c.geometry = ScanGeometry::ConfocalGrid({12, 12}, 0.5);
  c.time = TimeAxis{160, PicosecondsToSeconds(32.0), MetresToSeconds(0.7), false};
  EXPECT_TRUE(sim::RenderTransients(*plate, sim::RenderOptions{}, &c).ok());
  double total = 0;
  for (float v : c.histograms) total += v;
  for (float& v : c.histograms) v = static_cast<float>(v * 1e6 / total);
  SensorModel sm;
  sm.irf.sigma_ps = 25.5;
  sm.dark_count_rate_hz = 0;
  sm.background_counts_per_bin = 0.01;
  sim::SensorSimulationOptions sso;
  sso.seed = 5;
  EXPECT_TRUE(sim::SimulateSensor(sm, sso, &c).ok());

  // Blobs whose level set alone is a sphere of half the spacing, fronts on the plate's plane (z grows by
  // tan 15 deg along the tilt axis), albedos varied when the albedo is per blob.
  std::vector<Blob> blobs;
  const double sigma0 = r.spacing, sigma = 0.6 * sigma0;
  const double weight = std::exp(0.125 * r.spacing * r.spacing / (sigma * sigma));
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j) {
      const double x = i * r.spacing, y = j * r.spacing;
      const double z = 0.5 + std::tan(15.0 * M_PI / 180.0) * x + 0.5 * r.spacing;
      blobs.push_back(
          {Eigen::Vector3d(x, y, z), sigma, weight, per_blob_albedo ? 1.0 + 0.05 * (i - j) : 1.0});
    }
  r.field = BlobField(blobs, sigma0);
  return r;
}

void ExpectSameDecisions(bool per_blob_albedo) {
  const RimCase r = PlateWithSpill(per_blob_albedo);
  SynthesisObjectiveOptions oo;
  oo.eta = 1e-3;
  oo.mesh_spacing = 0.35 * r.spacing;
  oo.per_blob_albedo = per_blob_albedo;
  auto objective = SynthesisObjective::Make(r.capture, oo);
  ASSERT_TRUE(objective.ok()) << objective.status().ToString();
  RimPruningOptions options;
  options.spacing = r.spacing;
  options.max_trials = 1000;
  BlobField full = r.field, fast = r.field;
  options.partial_renders = false;
  auto reference = PruneUnsupportedRim(objective->get(), options, &full);
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  options.partial_renders = true;
  auto quick = PruneUnsupportedRim(objective->get(), options, &fast);
  ASSERT_TRUE(quick.ok()) << quick.status().ToString();

  // The case tests something: blobs removed and blobs kept on the rim (32 rim blobs of 81, two passes).
  EXPECT_GT(reference->removed, 0);
  EXPECT_LT(reference->removed, 32);
  EXPECT_EQ(reference->full_renders, reference->trials);
  // The same decisions, the same field, bit for bit.
  EXPECT_EQ(quick->removed, reference->removed);
  EXPECT_EQ(quick->trials, reference->trials);
  ASSERT_EQ(fast.num_blobs(), full.num_blobs());
  for (int i = 0; i < fast.num_blobs(); ++i) EXPECT_EQ(fast.blobs()[i].centre, full.blobs()[i].centre) << i;
  double v_full = 0, v_fast = 0;
  ASSERT_TRUE((*objective)->Evaluate(full, &v_full, nullptr).ok());
  ASSERT_TRUE((*objective)->Evaluate(fast, &v_fast, nullptr).ok());
  EXPECT_EQ(v_fast, v_full);
  // And cheaper: the rejected trials rendered only the faces they change.
  EXPECT_GT(quick->partial_renders, 0);
  EXPECT_LT(quick->full_renders, reference->full_renders);
  EXPECT_LT(quick->rendered_faces, 0.6 * reference->rendered_faces);
  std::printf(
      "rim pruning: %d trials, %d removed; full path %.0f faces rendered, fast path %.0f (%d full "
      "renders, %d partial)\n",
      reference->trials, reference->removed, reference->rendered_faces, quick->rendered_faces,
      quick->full_renders, quick->partial_renders);
}

TEST(RimPruning, ChangedFacesDecideAsFullRenders) { ExpectSameDecisions(false); }

TEST(RimPruning, ChangedFacesDecideAsFullRendersPerBlobAlbedo) { ExpectSameDecisions(true); }

}  // namespace
}  // namespace umbra::recon::synthesis
