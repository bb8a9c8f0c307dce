#pragma once
// Resource bounds: work whose memory is known before it starts (a volume from its header, an
// image from its size, a point count from a mesh's area) is refused up front, with the size it
// would need, when this machine cannot hold it.

#include <cstdint>
#include <string>

#include "fabrica/illustrate/errors.h"

namespace fabrica {

// This machine's physical memory in bytes (8 GiB where the system does not say).
std::uint64_t physical_memory();

// The most one piece of work may take: half of physical_memory(), so that the rest of the
// process and the system keep room.
std::uint64_t memory_budget();

// "17.2 GB": bytes in decimal units, three significant figures.
std::string format_bytes(double bytes);

// Throws Error at `loc`: "<what> needs 34.4 GB of memory, more than the 12.6 GB (half of this
// machine's 25.2 GB) Fabrica gives one task" when `bytes` exceeds memory_budget().
void check_memory(const FileLoc& loc, const std::string& what, double bytes);

}  // namespace fabrica
