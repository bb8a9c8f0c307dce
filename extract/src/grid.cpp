#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "fabrica/extract/volume.h"

namespace fabrica {

glm::dvec3 Grid::world(const glm::dvec3& ijk) const { return origin + direction * (ijk * spacing); }

glm::dvec3 Grid::world_direction_of_gradient(const glm::dvec3& g_index) const {
  // world = origin + D S ijk, so a gradient (covector) maps by (D S)^-T.
  glm::dmat3 m = direction;
  for (int a = 0; a < 3; ++a) m[a] *= spacing[a];
  glm::dvec3 g = glm::transpose(glm::inverse(m)) * g_index;
  double len = glm::length(g);
  return len > 0 ? g / len : glm::dvec3(0);
}

std::string Grid::orientation() const {
  std::string code;
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3& d = direction[a];
    int best = 0;
    for (int r = 1; r < 3; ++r)
      if (std::abs(d[r]) > std::abs(d[best])) best = r;
    static const char pos[] = {'R', 'A', 'S'}, neg[] = {'L', 'P', 'I'};
    code += d[best] >= 0 ? pos[best] : neg[best];
  }
  return code;
}

std::ostream& operator<<(std::ostream& os, const Grid& g) {
  return os << "Grid{" << g.size[0] << "x" << g.size[1] << "x" << g.size[2] << ", spacing "
            << g.spacing.x << " " << g.spacing.y << " " << g.spacing.z << " mm, origin "
            << g.origin.x << " " << g.origin.y << " " << g.origin.z << ", " << g.orientation()
            << "}";
}

}  // namespace fabrica
