// SPDX-License-Identifier: BSD-3-Clause
// The whole codec: Sequence -> .twc bytes -> Sequence. The command-line tool,
// the VTK writer and reader call these and nothing below them.
#ifndef twcCodec_h
#define twcCodec_h

#include "twcContainer.h"
#include "twcFieldCoder.h"
#include "twcHeader.h"
#include "twcLifting.h"
#include "twcOutput.h" // writeFileAtomically
#include "twcSegment.h"
#include "twcSequence.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace twc
{

class Collective;

/// How the encoder chooses its quantization steps.
enum class RateControl
{
  Step, ///< one given step: every band is quantized as finely as a uniform
        ///< grid of that step on the coordinates would be (step / sqrt(gain))
  Rate,     ///< meet a bits-per-vertex-per-frame target, every byte of the file counted
  KGError,  ///< meet a KG error target (percent)
  MaxError, ///< keep every decoded coordinate within an absolute bound (guaranteed)
};

/// How the steps are spread over the subbands.
enum class Allocation
{
  Model,   ///< the paper's: generalized Gaussian models, Lagrangian, bisection on lambda
  Uniform, ///< one global step scaled by each band's synthesis gain (high-rate optimum)
  Operational, ///< each band coded at many steps and the best measured mix taken (slower)
};

/// The segment length `twc encode`, the VTK writer and the Python API use
/// unless told otherwise: at equal KG error, segments of 128 frames cost 0-3.1 %
/// more bytes than one segment on the shared sequences, 64 frames up to 10.4 %
/// (docs/BENCHMARKS.md, "Time segments"). EncoderOptions keeps one segment
/// by default, so that a program that asks for nothing gets a 1.0 file.
constexpr std::size_t DefaultSegmentFrames = 128;

/// One rate or KG error target for the pieces of a file, each coded by its
/// own encoder at the same time and all meeting through `collective`
/// (twcCollective.h): the rate control searches one lambda for them all,
/// each probe measuring the whole file, so that the bits go where they buy
/// the most error over the whole dataset, not in equal shares per piece.
struct SharedTarget
{
  Collective* collective = nullptr; ///< null: the target is this encoder's own
  double bytes = 0;        ///< Rate: what the pieces' files may take together
  double kgError = 0;      ///< KGError: the target of the whole dataset, percent
  double deviation = 0;    ///< KGError: the dataset's squared deviation from its frame means, over the counted points
  double coefficients = 0; ///< 3 T times the points of every piece added up
  /// KGError, this piece's own: 1 for each of its points whose error counts
  /// in the dataset's (0 where the merged file takes the point from another
  /// piece); empty: every point counts.
  std::vector<std::uint8_t> counted;
};

/// The codec settings, apart from the data (twc::Sequence).
/// The entropy coder of the geometry's bands (EncoderOptions::bandCoder).
enum class BandCoder
{
  Grouped, ///< format 5.0: groups of 16, multi-symbol models (twcGroupCoder.h)
  Binary,  ///< formats 1.0-3.0: binarized, context-modelled (twcBandCoder.h)
};

struct EncoderOptions
{
  WaveletScheme scheme = WaveletScheme::W42;
  int levels = -1;         ///< -1: defaultLevels(T)
  bool autoLevels = false; ///< let the model pick the levels (overrides `levels`)
  Allocation allocation = Allocation::Model;
  /// Weigh the subbands with the paper's Table 1 (w0 = wlf^N, wi = whf wlf^(N-i))
  /// instead of the exact synthesis gains of this T, to reproduce the paper.
  bool paperWeights = false;
  /// Code the bands as the paper does (points in their own order, the
  /// approximation as differences along it) instead of with the mesh:
  /// predictions and contexts from each point's mesh neighbours.
  bool paperCoding = false;
  /// The coder of the geometry's mesh-coded bands: Grouped (format 5.0,
  /// the default) codes the residuals in groups of 16 with multi-symbol
  /// models, faster to decode and encode than the Binary context coder of
  /// the 1.0-3.0 formats, which older readers read (`--band-coder binary`).
  BandCoder bandCoder = BandCoder::Grouped;
  /// Whether the geometry's bands are grouped-coded (a 5.x file): the
  /// grouped coder codes in mesh order, so not with the paper's coding.
  bool groupedBands() const { return !paperCoding && bandCoder == BandCoder::Grouped; }
  /// Keep the mesh and its motion but not the point ids (nor, when there
  /// are no cell arrays, the cell order): the decoder numbers the points in
  /// the valence coder's traversal order. Saves the permutation's bits
  /// (EncodeResult::pointOrder says how the points were renumbered).
  bool renumberPoints = false;
  /// Frames per time segment: the sequence is coded in runs of this many
  /// frames, each decodable on its own (random access, bounded memory); the
  /// last run takes what is left. 0, or a length of at least T, keeps one
  /// segment: a format 1.0 file, exactly as before segments, with the
  /// binary band coder (a 5.0 file of one segment with the grouped one).
  std::size_t segmentFrames = 0;
  /// The bound of each data array named here (`--field NAME=...`; a point
  /// and a cell array of one name both), and of every other one
  /// (`--fields`). Lossless unless asked; static arrays and integer ones
  /// stay exact whatever is asked. A lossy array makes a format 3.0 file.
  std::vector<std::pair<std::string, FieldBound>> fieldBounds;
  FieldBound otherFields;
  /// Let a displacement array that is the points' motion carry them (the
  /// reference coordinates stored once, the points rebuilt as reference +
  /// array) when that meets the geometry's target (not a rate target).
  bool rebuildFromDisplacement = true;
  /// What is asked for `a`, before the exceptions above.
  const FieldBound& boundOf(const DataArray& a) const
  {
    for (const auto& [name, bound] : fieldBounds)
      if (name == a.name)
        return bound;
    return otherFields;
  }
  RateControl control = RateControl::Rate;
  double step = 0;  ///< for RateControl::Step, in coordinate units
  double rate = 2;  ///< for RateControl::Rate, bits per vertex per frame, all bytes counted
  double kgError = 1; ///< for RateControl::KGError, percent
  double maxError = 0; ///< for RateControl::MaxError, in coordinate units
  double rateTolerance = 0.005; ///< stop the search within this relative distance of a rate target
  /// With a collective: the Rate or KGError target is not this encoder's
  /// but the pieces' together, as `shared` gives it; Step and MaxError
  /// targets are each piece's own anyway.
  SharedTarget shared;
  bool sharesTarget() const
  {
    return shared.collective && (control == RateControl::Rate || control == RateControl::KGError);
  }
  double rounding = 0.5;        ///< quantizer rounding (1/2 = uniform, less = dead zone)
  /// Called with the fraction of work done, never smaller than the one
  /// before; may be empty.
  std::function<void(double)> progress;
  /// Called when a phase of the work starts ("forward transform", "rate
  /// control, pass 3", ...), for a log line where there is no progress bar;
  /// may be empty.
  std::function<void(const std::string&)> phase;

  void reportProgress(double fraction) const
  {
    // The rate control does not know how many passes it will make, and two
    // searches (a bridge after the first) restart their own counts: only
    // what moves forward is reported.
    fraction = fraction < 1 ? fraction : 1.0;
    if (progress && fraction > LastProgress)
    {
      LastProgress = fraction;
      progress(fraction);
    }
  }
  /// The share of the work done after `passes` coding passes of the rate
  /// control: 10 % for the transform and the models, then an asymptotic
  /// share of 85 % (most searches take 4 to 8 passes), the rest for writing.
  void reportPasses(int passes) const
  {
    reportProgress(0.1 + 0.85 * (1.0 - std::exp(-static_cast<double>(passes) / 5.0)));
  }
  void reportPhase(const std::string& what) const
  {
    if (phase)
      phase(what);
  }

private:
  mutable double LastProgress = 0;
public:
};

/// How one data array went into the file.
struct ArrayReport
{
  std::string name;
  DataArray::Association association = DataArray::Association::Point;
  int components = 1;
  bool timeVarying = false;
  bool lossy = false;
  bool dropped = false;
  std::vector<double> bound, maxError; ///< per component, for a lossy array
  std::size_t bytes = 0;               ///< its ARRY payloads, every segment
  std::size_t values = 0;              ///< tuples x components x frames stored
};

struct EncodeResult
{
  std::vector<std::uint8_t> bytes;
  std::vector<ArrayReport> arrays; ///< in the sequence's order
  std::string pointsFrom;          ///< the displacement array the points are rebuilt from, if any
  Header header; ///< as written, but with a single segment's steps in `quantizers` whatever the format
  double step = 0;    ///< the search parameter finally used: global step, or lambda
  int iterations = 0; ///< coding (or reconstruction) passes the rate control made
  /// With renumberPoints: decoded point i is original point pointOrder[i]
  /// (empty when the points kept their ids).
  std::vector<std::int64_t> pointOrder;
  double transformSeconds = 0;  ///< of the encoding time: the forward transform
  double allocationSeconds = 0; ///< the model-based allocation (without coding passes)
  double bitsPerVertexPerFrame() const;
};

EncodeResult encode(const Sequence& seq, const EncoderOptions& options);

/// `seq` with its points renumbered: new point i is old point order[i], and
/// `cells` are the cells in the new numbering (EncoderOptions::renumberPoints).
Sequence renumberedSequence(const Sequence& seq, const std::vector<std::int64_t>& order, CellArray cells);

struct DecoderOptions
{
  /// Decode the approximation and this many detail levels (coarse first);
  /// -1 for all. Fewer levels give the sequence at 1/2^(N-k) of the frame rate.
  int detailLevels = -1;
  /// The most memory the decoder may allocate, in bytes; 0 for
  /// defaultMemoryLimit() (TWC_MAX_MEMORY, else half of the memory available
  /// now). A file that needs more is refused in words before anything is
  /// allocated.
  std::uint64_t maxMemory = 0;
};

struct DecodeResult
{
  Sequence sequence;
  /// For each decoded frame, the original frame it stands for.
  std::vector<std::size_t> originalFrames;
  /// The file was encoded with renumberPoints: the points are numbered in
  /// traversal order, not as in the original.
  bool renumbered = false;
};

DecodeResult decode(const std::uint8_t* data, std::size_t size, const DecoderOptions& options = {});

/// What `twc info` shows: the header, the sections and their sizes.
struct FileInfo
{
  int versionMajor = 0, versionMinor = 0;
  Header header;
  std::size_t fileBytes = 0;
  std::size_t numCells = 0;
  std::vector<Section> sections;
  std::vector<DataArray> arrays; ///< described, without their values
  bool renumbered = false;       ///< the points were renumbered (renumberPoints)
  std::string mesh;              ///< the cells as the valence coder sees them, in words
  std::vector<double> times;
  std::vector<SegmentSpan> segments; ///< one for a 1.x file
  std::string pointsFrom;            ///< the array the points are rebuilt from (3.x), if any
  std::vector<Block> blocks;         ///< a composite input's leaves (3.x), if any
  /// 4.x: each piece's points and cells, and whether a piece map merges
  /// them into one dataset; one entry for a file of one piece.
  std::vector<std::pair<std::size_t, std::size_t>> pieces;
  bool pieceMap = false;
};
/// `maxMemory` as in DecoderOptions: the cells are decoded to describe them.
FileInfo inspect(const std::uint8_t* data, std::size_t size, std::uint64_t maxMemory = 0);

/// The size of a regular file; a folder, a device or a pipe is refused in
/// words (twc::Error).
std::uint64_t regularFileSize(const std::string& path);

/// Reads a whole regular file into memory (a folder or a device is refused,
/// and the size checked against `maxMemory` as in DecoderOptions); throws
/// twc::Error in words.
std::vector<std::uint8_t> readFileBytes(const std::string& path, std::uint64_t maxMemory = 0);

} // namespace twc

#endif
