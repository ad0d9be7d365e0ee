// SPDX-License-Identifier: BSD-3-Clause
// A displacement array that is the motion of the points (format 3.0, DISP):
// solvers write the deformed points and the displacement that made them
// (Exodus readers apply DISPL to the coordinates; CalculiX output converted
// with points = X + U). Stored twice, the motion costs twice: instead the
// file keeps the reference coordinates X once and the array, and the
// decoder rebuilds every frame's points as X + U. The geometry's bands then
// code nothing.
#ifndef twcDisplacement_h
#define twcDisplacement_h

#include "twcSequence.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace twc
{

/// A time-varying 3-component float point array D of `seq` with
/// points(t) - D(t) the same for every frame t, up to the rounding of the
/// points' precision: its index in seq.arrays. The first such array.
std::optional<std::size_t> findDisplacement(const Sequence& seq);

/// The reference coordinates points(0) - D(0), as a static point array of
/// the points' precision (named "reference").
DataArray referenceOf(const Sequence& seq, const DataArray& displacement);

/// points(t) += reference + D(t) for every frame of `seq` (D's frames are
/// seq's), each sum computed in float64 and stored in the points'
/// precision: what the decoder does, and the encoder to check it.
void addDisplacement(Sequence& seq, const DataArray& reference, const DataArray& displacement);

/// The DISP payload: the index of the displacement array among the file's
/// arrays (in the order they are written) and the reference as an ARRY
/// payload; and its inverse, every size checked.
void writeDisplacement(std::size_t arrayIndex, const DataArray& reference, std::size_t numPoints,
  std::vector<std::uint8_t>& out);
struct DisplacementSection
{
  std::size_t arrayIndex = 0;
  DataArray reference;
};
DisplacementSection readDisplacement(const std::uint8_t* data, std::size_t size, std::size_t numPoints,
  std::size_t numCells, ScalarKind scalar, std::uint64_t memoryLimit);

} // namespace twc

#endif
