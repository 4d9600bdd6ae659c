// The Umbra version, from CMake's project(VERSION) only (core/CMakeLists.txt passes it to version.cpp).
#pragma once

namespace umbra {

// x.y.z of project(Umbra VERSION x.y.z): the CLI's --version, PTU CreatorSW_Version, provenance.
const char* UmbraVersion();

}  // namespace umbra
