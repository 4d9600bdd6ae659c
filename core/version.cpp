#include "core/version.h"

#ifndef UMBRA_VERSION
#error "UMBRA_VERSION is defined by core/CMakeLists.txt from project(VERSION)"
#endif

namespace umbra {

const char* UmbraVersion() { return UMBRA_VERSION; }

}  // namespace umbra
