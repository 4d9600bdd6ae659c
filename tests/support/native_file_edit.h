// Editing Umbra's part of a native capture file in place (its root attributes, docs/formats.md), for the
// tests that damage one thing and check the readers refuse it.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace umbra::testing {

// Rewrites the root attribute `umbra` (JSON text) of an open file with `edit` applied; `raw` (when not
// empty) replaces the text itself.
inline void EditUmbraJson(hid_t file, const std::function<void(nlohmann::json&)>& edit,
                          const std::string& raw = "") {
  hid_t a = H5Aopen_by_name(file, "/", "umbra", H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0);
  hid_t type = H5Aget_type(a);
  std::string text(H5Tget_size(type), '\0');
  ASSERT_GE(H5Aread(a, type, text.data()), 0);
  H5Tclose(type);
  H5Aclose(a);
  nlohmann::json j = nlohmann::json::parse(text);
  if (edit) edit(j);
  const std::string out = raw.empty() ? j.dump() : raw;
  H5Adelete(file, "umbra");
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, out.size());
  hid_t space = H5Screate(H5S_SCALAR);
  a = H5Acreate_by_name(file, "/", "umbra", t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0);
  ASSERT_GE(H5Awrite(a, t, out.data()), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(t);
}

// Replaces (or adds) the root attribute `name` by one of `shape` holding `values` of HDF5 type `type`.
template <typename T>
void ReplaceRootAttribute(hid_t file, const std::string& name, const std::vector<hsize_t>& shape,
                          const std::vector<T>& values, hid_t type) {
  if (H5Aexists_by_name(file, "/", name.c_str(), H5P_DEFAULT) > 0) H5Adelete(file, name.c_str());
  hid_t space = H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
  hid_t a = H5Acreate_by_name(file, "/", name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0) << name;
  ASSERT_GE(H5Awrite(a, type, values.data()), 0) << name;
  H5Aclose(a);
  H5Sclose(space);
}

// The same on a file path.
inline void EditUmbraJson(const std::string& path, const std::function<void(nlohmann::json&)>& edit) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << path;
  EditUmbraJson(f, edit);
  H5Fclose(f);
}
template <typename T>
void ReplaceRootAttribute(const std::string& path, const std::string& name, const std::vector<hsize_t>& shape,
                          const std::vector<T>& values, hid_t type) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << path;
  ReplaceRootAttribute(f, name, shape, values, type);
  H5Fclose(f);
}

}  // namespace umbra::testing
