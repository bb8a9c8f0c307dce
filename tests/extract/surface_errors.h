#pragma once
// How far sampled surfaces are from a phantom's analytic one, and which voxel centres a closed
// mesh puts on the wrong side.

#include <cstdint>
#include <vector>

#include "fabrica/illustrate/mesh.h"
#include "phantoms.h"

namespace fabrica::test {

struct SurfaceErrors {
  double normal_deg = 0;   // mean angle between the normals and the analytic ones
  double distance_mm = 0;  // mean distance of the positions to the analytic surface
};
SurfaceErrors errors_of(const std::vector<glm::vec3>& positions,
                        const std::vector<glm::vec3>& normals, const Phantom& phantom);

// Voxel centres whose side of `mesh` (by the parity of crossings along their row of the grid,
// whose direction must be the identity) is not the mask's.
std::int64_t wrong_side_voxels(const Mesh& mesh, const std::vector<std::uint8_t>& mask,
                               const Grid& grid);

// The signed volume a closed mesh wound outward encloses, mm^3.
double enclosed_volume(const Mesh& mesh);

}  // namespace fabrica::test
