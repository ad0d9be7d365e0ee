// SPDX-License-Identifier: BSD-3-Clause
// Writing one .twc file from the ranks of a parallel ParaView (pvbatch,
// pvserver): each rank codes the piece of the dataset it holds, the target
// is agreed for the whole dataset by reductions through the
// vtkMultiProcessController, and rank 0 writes the ranks' pieces in rank
// order into one file of pieces (format 4.0, docs/FORMAT.md "Pieces").
#ifndef twcVTKParallel_h
#define twcVTKParallel_h

#include "twcCodec.h"

#include <functional>
#include <optional>
#include <string>

class vtkMultiProcessController;

namespace twc
{

/// The global controller when this process runs with others, else null.
vtkMultiProcessController* parallelPeers();

/// A rank's piece: its sequence and, where the dataset carries them, the
/// global ids of its points and cells (VTK's GlobalIds attributes: an
/// Exodus file's node and element ids, those of Generate Global Ids), by
/// which a reader merges the pieces back into one dataset.
struct LocalPiece
{
  Sequence sequence;
  std::vector<std::uint64_t> pointIds, cellIds; ///< empty: none
};

struct ParallelWriteResult
{
  std::uint64_t fileBytes = 0;
  std::size_t pieces = 0;     ///< ranks that held points
  double points = 0;          ///< every rank's points added up (the rate's V)
  double rate = 0;            ///< bits per vertex per frame, every byte counted
  int levels = 0;
  int segments = 0; ///< time segments of each piece
  double kgError = -1, maxError = -1; ///< over every rank, when measured
  /// The file has a piece map (the ranks' global point ids cover 0..V-1):
  /// decoding gives the dataset in its global numbering; else why not.
  bool merged = false;
  std::string unmerged;
};

/// Collective: every rank of `peers` calls it. `local` makes this rank's
/// piece (nullopt for a rank without points); `frames` is the number of
/// time steps, the same on every rank. Throws twc::Error on every rank when
/// any rank fails (its own message where it failed), so that none waits
/// for the others; nothing is left at `path` then.
ParallelWriteResult writeParallel(vtkMultiProcessController* peers,
  const std::function<std::optional<LocalPiece>()>& local, std::size_t frames,
  const EncoderOptions& opt, const std::string& path, bool measureErrors);

} // namespace twc

#endif
