// SPDX-License-Identifier: BSD-3-Clause
// Spatial pieces (format 4.0): a file may hold several pieces of one dataset,
// each a complete one-piece .twc file of its own (its own points, cells,
// bands and arrays; points on a boundary stored in every piece that uses
// them, as ParaView's partitioned data has them), so that each rank of a
// parallel run codes and decodes only its own, and the format, the decoder
// and its checks of a piece are those of every other file.
//
// A file split by TWC from one dataset (`twc encode --pieces P`) also keeps
// where each piece's points and cells came from (the piece map), so that the
// pieces merge back into the dataset that was given, with its point and cell
// numbering; the decoder does that merge (twcDecoder.h).
#ifndef twcPieces_h
#define twcPieces_h

#include "twcCodec.h"
#include "twcPieceBlocks.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace twc
{

/// Where the pieces' points and cells lie in the dataset they were split
/// from: piece p's point i is point points[p][i] there (increasing with i),
/// its cell j cell cells[p][j]. A point may lie in several pieces, a cell in
/// exactly one. Empty (no pieces) for a file whose pieces came as pieces.
struct PieceMap
{
  std::uint64_t numPoints = 0, numCells = 0; ///< of the whole dataset
  std::vector<std::vector<std::uint64_t>> points, cells;
  bool empty() const { return points.empty(); }
};

/// One dataset split into pieces: piece p holds the cells with
/// cellPiece[c] == p (in their order), the points they use (in their order;
/// points no cell uses go to piece 0, so that none is lost), and the data
/// arrays restricted to them.
struct PieceSplit
{
  std::vector<Sequence> pieces;
  PieceMap map;
};
PieceSplit splitPieces(const Sequence& seq, const std::vector<std::uint32_t>& cellPiece, std::size_t numPieces);
/// `seq` restricted to the points `points` and the cells `cells` (indices
/// into seq's, in the order given; every cell's points among them).
Sequence subsetSequence(const Sequence& seq, const std::vector<std::uint64_t>& points,
  const std::vector<std::uint64_t>& cells);
/// `seq` with its points in increasing order of `pointIds` (one per point,
/// distinct) and its cells of `cellIds` (or in their order when empty): a
/// piece whose points carry global ids, numbered as the piece map needs.
/// The ids are sorted the same way.
Sequence orderedByIds(const Sequence& seq, std::vector<std::uint64_t>& pointIds, std::vector<std::uint64_t>& cellIds);

/// The inverse: decoded pieces merged into one dataset. With a map, the
/// points and cells of the pieces given (all of a file's, or a rank's share)
/// are numbered as in the dataset they came from, without the points the
/// pieces share repeated (the first piece's value of such a point is taken);
/// without one, the pieces follow each other. Built from the pieces' cells
/// once, then applied to each decode.
class PieceMerger
{
public:
  /// `map` is the file's (or empty); `pieces` the indices in it of the pieces
  /// merged, with their point counts, cells and, for pieces of a composite
  /// dataset, block tables (none: empty, or one empty table each). Without a
  /// map, composite pieces merge leaf by leaf (twcPieceBlocks.h), so that each
  /// leaf of the merge is one run of points and cells again.
  PieceMerger(const PieceMap& map, const std::vector<std::size_t>& pieces,
    const std::vector<std::size_t>& numPoints, const std::vector<const CellArray*>& cells,
    const std::vector<const std::vector<Block>*>& blocks = {});
  std::size_t numPoints() const { return PointSource.size(); }
  const CellArray& cells() const { return Cells; }
  /// The merge's block table (empty unless the pieces are composite).
  const std::vector<Block>& blocks() const { return Blocks; }
  /// The merged points' indices in the whole dataset (a map's), or empty.
  const std::vector<std::uint64_t>& globalPointIds() const { return GlobalPoints; }
  const std::vector<std::uint64_t>& globalCellIds() const { return GlobalCells; }
  /// The pieces' frames (the same frames of each) merged into one sequence;
  /// every piece must hold the same data arrays.
  Sequence merge(const std::vector<Sequence>& parts) const;
  /// Static data arrays of the pieces, merged the same way.
  std::vector<DataArray> mergeArrays(const std::vector<std::vector<DataArray>>& parts) const;

private:
  using Source = MergeSource;
  DataArray mergeArray(const std::vector<const DataArray*>& parts, std::size_t frames) const;
  std::vector<Source> PointSource, CellSource;
  std::vector<std::uint64_t> GlobalPoints, GlobalCells;
  std::vector<std::pair<std::size_t, std::size_t>> PieceTuples; ///< each piece's points and cells
  CellArray Cells;
  std::vector<Block> Blocks;
};

/// The PMAP payload (docs/FORMAT.md, "Pieces").
void writePieceMap(const PieceMap& map, std::vector<std::uint8_t>& out);
/// The inverse; every count is checked against the bytes and `memoryLimit`
/// before allocating, every id against the dataset's counts, and every cell
/// must lie in exactly one piece and every point in one at least.
PieceMap readPieceMap(const std::uint8_t* data, std::size_t size, std::uint64_t memoryLimit);

/// Where each piece's file lies in a 4.x file: the PIEC section's payload.
struct PieceEntry
{
  std::uint64_t offset = 0, size = 0;
};
struct PieceTable
{
  std::vector<PieceEntry> pieces;
  PieceMap map;
};
/// A 4.0 file from complete one-piece files (each as twc::encode wrote it).
std::vector<std::uint8_t> assemblePieces(
  const std::vector<std::vector<std::uint8_t>>& pieces, const PieceMap& map);
/// Reads the table of a 4.x file of `fileSize` bytes through `read` (n bytes
/// at an offset, into the buffer or pointing into memory): the end marker,
/// PTAB and PMAP, each checked; no piece is read.
using ReadAt = std::function<const std::uint8_t*(
  std::uint64_t offset, std::uint64_t n, std::vector<std::uint8_t>& buffer)>;
PieceTable readPieceTable(std::uint64_t fileSize, const ReadAt& read, std::uint64_t memoryLimit);

/// What the target of a file of pieces needs to know of all the pieces (in
/// one process, their sums; in a parallel run, the ranks' sums by reduction).
struct PieceTotals
{
  std::size_t pieces = 0;
  std::size_t frames = 0;
  double datasetPoints = 0; ///< V, what the rate is counted over
  double piecePoints = 0;   ///< the pieces' points added up (shared points each time)
  double outsideBytes = 0;  ///< what the file spends outside the pieces
  double deviation = 0;     ///< the dataset's squared deviation from its frame means (each point once)
};
/// The options each piece is encoded with so that `opt`'s target holds for
/// the whole file (see encodePieces): its shared target (SharedTarget, for a
/// collective the caller gives), the rate of a lone piece. Relative field
/// bounds must have been made absolute on the whole arrays' ranges before.
/// Throws for what pieces cannot share (renumbered points, levels chosen
/// per piece).
EncoderOptions pieceOptions(const EncoderOptions& opt, const PieceTotals& totals);
/// Throws in words when the pieces' file of `fileBytes` misses `opt`'s rate
/// target by more than 5 % (the coarsest quantization could not meet it).
void checkPiecesRate(double fileBytes, const EncoderOptions& opt, const PieceTotals& totals);
/// What the file of `numPieces` pieces spends outside them (preamble, PIEC
/// headers, PTAB, the end marker), plus `mapBytes` of PMAP if not 0.
double outsideBytes(std::size_t numPieces, std::size_t mapBytes);
/// Per frame, the sum of each coordinate over the points (3 T values); only
/// over the points where `counted` is 1, if given.
std::vector<double> coordinateSums(const Sequence& seq, const std::vector<std::uint8_t>& counted = {});
/// The squared deviation of the coordinates from `means` (3 T values: the
/// frame means), or from the sequence's own frame means when empty; only
/// over the points where `counted` is 1, if given.
double deviationSquared(const Sequence& seq, const std::vector<double>& means = {},
  const std::vector<std::uint8_t>& counted = {});
/// For pieces numbered by global ids, each piece's points that count once
/// in the merged dataset: 1 where no piece before holds the point (the
/// merge takes a shared point from its first piece), else 0.
std::vector<std::vector<std::uint8_t>> countedPoints(const std::vector<std::vector<std::uint64_t>>& pointIds);
/// `opt` with every relative field bound made absolute from `ranges`
/// (per array of `seq`, as componentRanges gives them: of the whole dataset).
EncoderOptions absoluteFieldBounds(const Sequence& seq, const EncoderOptions& opt,
  const std::vector<std::vector<double>>& ranges);

/// A piece as it comes (a rank's, a partitioned file's): its sequence and,
/// where the dataset carries them, the global ids of its points and cells
/// (VTK's GlobalIds attributes), by which a reader merges the pieces back.
struct GivenPiece
{
  Sequence sequence;
  std::vector<std::uint64_t> pointIds, cellIds; ///< empty: none
};
/// The piece map of pieces whose points carry global ids (each piece's
/// increasing, as orderedByIds leaves them); cells without ids are numbered
/// piece after piece (`cellCounts`). Empty, with the reason in `why`, unless
/// every piece has point ids and they number the dataset (every id from 0 to
/// the largest used, each cell in one piece).
PieceMap mapFromIds(std::vector<std::vector<std::uint64_t>> pointIds,
  std::vector<std::vector<std::uint64_t>> cellIds, const std::vector<std::size_t>& cellCounts,
  std::string& why);
/// The pieces merged into one dataset as a reader of the file
/// encodeGivenPieces writes would give it: numbered by their global ids where
/// they carry ones that number the dataset, else one after the other.
Sequence mergeGivenPieces(std::vector<GivenPiece> pieces);
/// Encodes pieces as they come under one target for the whole file, each
/// numbered by its global ids first (the file then has a piece map and
/// decodes into the dataset they number), as encodePieces does.
/// `why` receives why the file has no piece map, if it has none.
EncodeResult encodeGivenPieces(std::vector<GivenPiece> pieces, const EncoderOptions& opt, std::string& why);

/// Encodes `seq` as `numPieces` pieces (cellPiece as for splitPieces), each
/// coded on its own, under one target for the whole file: a step or a
/// maximum error holds in every piece, so for the file; a rate target is
/// shared out as one rate over the pieces' points (every byte of the file,
/// the shared points and the piece map counted); a KG error target is given
/// to each piece scaled by its share of the dataset's deviation, so that the
/// squared errors add up to the target's. The split's pieces are coded as
/// encodeGivenPieces codes pieces, with their places in `seq` as their ids.
EncodeResult encodePieces(const Sequence& seq, const std::vector<std::uint32_t>& cellPiece,
  std::size_t numPieces, const EncoderOptions& opt);

} // namespace twc

#endif
