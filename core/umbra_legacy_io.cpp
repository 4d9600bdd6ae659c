// Format 1 of the native file: Umbra's data in a /umbra group (tal's reader refuses the file). Still read;
// no longer written (umbra_metadata.cpp writes format 2).
#include <fmt/format.h>

#include "core/internal/umbra_metadata.h"

namespace umbra::internal {

Result<UmbraMetadata> ReadLegacyUmbraGroup(const h5::File& f, const std::vector<hsize_t>& h_shape) {
  UmbraMetadata m;
  if (f.Has("umbra/geometry/layout")) {
    UMBRA_ASSIGN_OR_RETURN(std::string name, f.ReadString("umbra/geometry/layout"));
    UMBRA_ASSIGN_OR_RETURN(m.layout, LayoutFromName(f, "umbra/geometry/layout", name));
  }
  for (const char* name : {"umbra/geometry/laser_grid", "umbra/geometry/sensor_grid"}) {
    if (!f.Has(name)) continue;
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int32_t> v, f.Read<std::int32_t>(name));
    if (v.size() != 2) return f.Error(name, "expected [nx, ny]");
    (std::string(name).find("laser") != std::string::npos ? m.laser_grid : m.sensor_grid) =
        GridSize{v[0], v[1]};
  }
  if (f.Has("umbra/time/bin_width_s")) {
    UMBRA_ASSIGN_OR_RETURN(m.bin_width_s, f.ReadScalar("umbra/time/bin_width_s"));
    UMBRA_ASSIGN_OR_RETURN(m.start_s, f.ReadScalar("umbra/time/start_s"));
  }
  if (f.Has("umbra/raw_counts")) {
    UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo info, f.Info("umbra/raw_counts"));
    if (info.type_class != H5T_INTEGER)
      return f.Error("umbra/raw_counts", "expected unsigned integer counts");
    if (info.shape != h_shape) return f.Error("umbra/raw_counts", "shape differs from 'H'");
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::int64_t> wide, f.Read<std::int64_t>("umbra/raw_counts"));
    UMBRA_ASSIGN_OR_RETURN(m.raw_counts,
                           CountsFromIntegers(f, f.path() + ": dataset 'umbra/raw_counts'", wide));
  }
  if (f.Has("umbra/sensor_model")) {
    UMBRA_ASSIGN_OR_RETURN(std::string text, f.ReadString("umbra/sensor_model"));
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) return f.Error("umbra/sensor_model", "is not valid JSON");
    UMBRA_ASSIGN_OR_RETURN(m.sensor_model, SensorModelFromJson(j, f.path() + ": umbra/sensor_model"));
  }
  if (f.Has("umbra/provenance")) {
    UMBRA_ASSIGN_OR_RETURN(std::string text, f.ReadString("umbra/provenance"));
    m.provenance = nlohmann::json::parse(text, nullptr, false);
    if (m.provenance.is_discarded()) return f.Error("umbra/provenance", "is not valid JSON");
  }
  if (f.Has("umbra/acquisition_order")) {
    UMBRA_ASSIGN_OR_RETURN(m.acquisition_order, f.Read<std::int32_t>("umbra/acquisition_order"));
  }
  if (f.IsGroup("umbra/auxiliary")) {
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::string> names, f.List("umbra/auxiliary"));
    for (const std::string& name : names) {
      AuxiliaryArray a;
      std::vector<hsize_t> s;
      UMBRA_ASSIGN_OR_RETURN(a.values, f.Read<double>("umbra/auxiliary/" + name, &s));
      a.shape.assign(s.begin(), s.end());
      m.auxiliary[name] = std::move(a);
    }
  }
  return m;
}

}  // namespace umbra::internal
