#pragma once
// Point sets as PLY files (http://paulbourke.net/dataformats/ply/): the cache format between
// extraction and illustration, readable by CGAL, MeshLab, CloudCompare and Blender.
//
// Written: binary_little_endian 1.0, one `vertex` element with float32 x y z nx ny nz;
// the spacing as "comment fabrica spacing <mm>", provenance as "comment fabrica <line>", and
// PointSet::closed as "comment fabrica closed surface".
// A comment's text is read and written with control characters as spaces and runs of spaces
// as one, so a set read and written again reads back the same.
// Read: ascii or binary (either endianness) PLY whose vertex element has x, y, z and
// optionally nx, ny, nz, in any numeric type; other elements and properties are skipped.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

// Writes atomically (temporary name, then rename). Throws Error.
void write_ply(const PointSet& points, const std::filesystem::path& path);
// The exact bytes write_ply would write; with `colour`, every vertex has it too (uchar red,
// green, blue after the normal, as MeshLab, CloudCompare and Blender read them).
std::string ply_bytes(const PointSet& points, const std::array<std::uint8_t, 3>* colour = nullptr);

// Throws Error naming the file and the header line or vertex that is wrong. Normals that
// are missing are left empty; spacing without a fabrica comment is 0.
PointSet read_ply(const std::filesystem::path& path);

// Reads every element of any PLY file (a mesh's faces too) and checks it against its header:
// each ascii value a number, each list's count in range, binary data as long as it claims.
// Throws Error as read_ply() does; takes nothing from the file.
void check_ply(const std::filesystem::path& path);

}  // namespace fabrica
