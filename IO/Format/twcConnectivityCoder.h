// SPDX-License-Identifier: BSD-3-Clause
// Lossless coding of the shared cells. This general coder takes any VTK cell
// types: cell types, cell sizes and point ids as delta-coded varint streams,
// compressed with zstd. (The Touma-Gotsman valence coder for triangle meshes
// will take the place of this coder where it applies.)
#ifndef twcConnectivityCoder_h
#define twcConnectivityCoder_h

#include "twcSequence.h"

#include <cstdint>
#include <vector>

namespace twc
{

/// Appends the CONN payload for `cells` to `out`.
void encodeConnectivity(const CellArray& cells, std::vector<std::uint8_t>& out);

/// The inverse; checks every size against the data and every point id
/// against numPoints, throwing twc::Error in words if the data is corrupt.
CellArray decodeConnectivity(const std::uint8_t* data, std::size_t size, std::size_t numPoints);

} // namespace twc

#endif
