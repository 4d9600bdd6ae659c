// Triangle meshes on disk: PLY (ascii, binary little and big endian) and Wavefront OBJ.
#pragma once

#include <string>

#include "core/mesh.h"
#include "core/status.h"

namespace umbra {

// Reads a PLY or OBJ file (chosen by the magic "ply" or else by the extension). Polygons are fanned into
// triangles. Optional per-vertex albedo: a property `albedo`, or else `red`/`green`/`blue` (mean / 255 for
// uchar colours, mean for float colours).
Result<Mesh> ReadMesh(const std::string& path);

// Writes a PLY (binary little endian by default), with per-vertex `albedo` when the mesh has it and
// per-face `albedo` when it has that; atomic.
Status WritePly(const Mesh& mesh, const std::string& path, bool binary = true);

}  // namespace umbra
