// SPDX-License-Identifier: BSD-3-Clause
// Spatial pieces of one dataset (`twc encode --pieces P`), each coded on its
// own later. The split is ParaView's own load balancer,
// vtkRedistributeDataSetFilter (a DIY kd-tree over the cell centres), not one
// of ours: its pieces are those ParaView users see from the Redistribute
// DataSet filter.
#ifndef twcVTKPartition_h
#define twcVTKPartition_h

#include "twcSequence.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace twc
{

/// For each cell of `seq.cells`, the piece in [0, pieces) it goes to, from the
/// geometry of frame 0 (later frames move the cells, not their pieces). Every
/// cell is in exactly one piece (a cell on a cut goes to the piece holding its
/// centre) and every piece gets at least one cell; the same input always gives
/// the same answer. Pieces hold about the same number of cells (within a few
/// per cent on smooth meshes). The kd-tree cuts x, y, z in turn whatever the
/// mesh's shape, so a long thin volume mesh cut into 8 or more pieces gets
/// cuts across its thin sides too: 32 % of the points of the 40 x 6 x 6
/// hexahedra beam example (Data/) are on the cuts of 8 pieces, against 17 %
/// for a cube of 16^3 hexahedra.
///
/// vtkRedistributeDataSetFilter of VTK 9.2 splits into a power of two only:
/// for any other number of pieces it is asked for eight times as many
/// leaves (a power of two), grouped in its order into runs of about equal
/// cell counts (largest piece 1.03-1.05 times the mean on the tests' meshes,
/// about twice the points on cuts of the next power of two). pieces == 1 gives all
/// zeros without running VTK. The split is serial, on this process alone,
/// but VTK's DIY utilities initialize MPI on the first call in a process
/// that has not (about 0.3 s once on a 2-core machine).
///
/// Throws twc::Error with a sentence for: pieces == 0, more than the cells (or
/// too few cells for the leaves of a number that is not a power of two); a sequence without frames, with too few coordinates,
/// invalid cells, polyhedra or cell types VTK does not know; and a split the
/// filter cannot make, e.g. fewer non-empty pieces than asked for when the
/// cell centres of frame 0 are too few distinct places.
std::vector<std::uint32_t> partitionCells(const Sequence& seq, std::size_t pieces);

} // namespace twc

#endif
