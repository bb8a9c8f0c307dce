#pragma once
// The order objects are drawn in, and which lies inside which (the 2006 paper, Sec. 2.3 and
// Fig. 3): opaque objects first, then translucent ones in to out.

#include <cstddef>
#include <vector>

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

// The order in which to draw objects (the 2006 paper's, Fig. 3): opaque objects first, in the
// given order; then translucent ones, an object nested in another before it (in to out: its
// bounds lie within the other's), and otherwise the more opaque first. `opacity` and `bounds`
// hold one entry per object; the result lists their indices.
std::vector<std::size_t> composition_order(const std::vector<double>& opacity,
                                           const std::vector<Bounds>& bounds);

// Which object lies inside which: nested[a][b] when object a is inside object b.
using Nesting = std::vector<std::vector<bool>>;

// Whether `outer`'s surface encloses `inner`, from the geometry (the 2006 paper left this to
// the user): inner's bounds lie within outer's, and at least 75% of inner's points (up to 256,
// evenly strided) lie behind outer's nearest point, against its outward normal (outer's points
// thinned evenly over its surface to at most 20000 for the search, thinned()).
bool encloses(const PointSet& outer, const PointSet& inner);
Nesting nesting(const std::vector<PointSet>& points);

// composition_order() with the nesting given: translucent objects nested deeper first.
std::vector<std::size_t> composition_order(const std::vector<double>& opacity,
                                           const Nesting& nested);

}  // namespace fabrica
