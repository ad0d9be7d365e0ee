// SPDX-License-Identifier: BSD-3-Clause
// A partitioned series as a solver or a parallel ParaView leaves it (a .pvd
// of .pvtu or .pvtp files, one a time step, each of P pieces) read piece by
// piece, as the ranks of a P-rank run would read it, so that `twc encode`
// keeps its pieces (a format 4.0 file) instead of appending them.
#ifndef twcVTKPieces_h
#define twcVTKPieces_h

#include "twcPieces.h"

#include <string>
#include <vector>

class vtkDataArray;

namespace twc
{

/// The ids in `a` (VTK's GlobalIds of `n` points or cells), or none when it is
/// missing, of another length or holds a negative id.
std::vector<std::uint64_t> globalIdsOf(vtkDataArray* a, long long n);

/// The number of pieces of `input` when it is a .pvd whose time steps are
/// .pvtu or .pvtp files of more than one piece (the first step's count), else 1.
std::size_t partitionedPieces(const std::string& input);

/// The pieces of such an input, each with every time step and, where its
/// points and cells carry VTK's GlobalIds, those ids (of the first step).
/// Throws twc::Error in words, as readSequence does.
std::vector<GivenPiece> readPartitioned(const std::string& input, std::size_t pieces);

} // namespace twc

#endif
