// SPDX-License-Identifier: BSD-3-Clause
// A displacement array that is the motion of the points (format 3.0, DISP):
// solvers write the deformed points and the displacement that made them
// (Exodus readers apply DISPL to the coordinates; CalculiX output converted
// with points = X + U). Stored twice, the motion costs twice: instead the
// geometry's bands code the reference coordinates X (the same in every
// frame: about one frame's bytes) and the decoder adds the array, U, to
// them. The points are then as accurate as X and U together.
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

/// The reference coordinates points(0) - D(0) in every frame of a sequence
/// like `seq` (its kind, precision, points and times; no cells or arrays):
/// what the bands code.
Sequence referenceSequence(const Sequence& seq, const DataArray& displacement);

/// points(t) += D(t) for every frame of `seq` (D's frames are seq's), each
/// sum computed in float64 and stored in the points' precision: what the
/// decoder does to the reference the bands give, and the encoder to check it.
void addDisplacement(Sequence& seq, const DataArray& displacement);

/// ||G - E(G)||, the KG error's denominator: the points' spread about each
/// frame's mean.
double spread(const Sequence& seq);

/// The DISP payload: the index of the displacement array among the file's
/// arrays (in the order they are written); and its inverse.
void writeDisplacement(std::size_t arrayIndex, std::vector<std::uint8_t>& out);
std::size_t readDisplacement(const std::uint8_t* data, std::size_t size);

} // namespace twc

#endif
