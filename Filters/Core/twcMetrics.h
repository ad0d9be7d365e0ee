// SPDX-License-Identifier: BSD-3-Clause
// Quality and rate measures: the KG error of Karni & Gotsman as the paper uses
// it (§7, eq. 12-13), plus the plain error measures simulation users ask for.
#ifndef twcMetrics_h
#define twcMetrics_h

#include "twcSequence.h"

#include <cstddef>
#include <vector>

namespace twc
{

struct ErrorStats
{
  std::size_t frames = 0;  ///< frames compared
  std::size_t points = 0;
  double kgError = 0;      ///< 100 ||G - G'|| / ||G - E(G)||, in percent
  double rmse = 0;         ///< sqrt(mean over points and frames of |p - p'|^2)
  double maxError = 0;     ///< largest error of any single coordinate
  double diagonal = 0;     ///< bounding-box diagonal of the original, all frames
  double maxErrorRelative() const { return diagonal > 0 ? maxError / diagonal : 0; }
};

/// Compares `decoded` with `original`. decoded frame m is matched with
/// original frame originalFrame[m] (all frames in order when empty), so that
/// a sequence decoded at a reduced frame rate is compared with the frames it
/// stands for. E(G) is the per-frame mean of each coordinate over the points.
ErrorStats compareSequences(const Sequence& original, const Sequence& decoded,
  const std::vector<std::size_t>& originalFrame = {});

/// compareSequences over a sequence that comes in parts (the segments of a
/// long file): the sums behind the KG error, the RMSE, the maximum error and
/// the bounding box add up part by part, giving what one comparison of the
/// whole would.
class ErrorAccumulator
{
public:
  ErrorAccumulator();
  void add(const Sequence& original, const Sequence& decoded,
    const std::vector<std::size_t>& originalFrame = {});
  ErrorStats result() const;

private:
  double ErrSq = 0, DevSq = 0, Max = 0;
  double Lo[3], Hi[3];
  std::size_t Frames = 0, Points = 0;
};

/// compareSequences over a dataset whose points are split over the ranks of
/// a parallel run: what each rank adds up of its points (`added`: summed
/// over the ranks; `largest`: their maximum), from which every rank then
/// gets the whole dataset's errors. The frame means the KG error needs come
/// from the sums of x and x^2, so that no rank needs another's points.
struct ErrorSums
{
  /// points, squared error, then per frame: sum x, y, z, sum x^2, y^2, z^2
  /// and the frame's squared error.
  std::vector<double> added;
  /// largest coordinate error, the bounding box as (max x, y, z, -min x,
  /// y, z), then per frame the largest error magnitude.
  std::vector<double> largest;
  /// Zeros for `frames` frames (a rank without points adds these).
  explicit ErrorSums(std::size_t frames);
  /// Adds `original` and `decoded` (the same frames, in order).
  void add(const Sequence& original, const Sequence& decoded);
  std::size_t frames() const { return (added.size() - 2) / 7; }
  ErrorStats stats() const;
  double frameRMSE(std::size_t t) const;
  double frameMaxError(std::size_t t) const { return largest[7 + t]; }
};

/// For each decoded time value, the original frame with the nearest time.
std::vector<std::size_t> matchFramesByTime(
  const std::vector<double>& originalTimes, const std::vector<double>& decodedTimes);

/// Bits per vertex per frame of a file of `bytes` bytes: 8 bytes / (V T).
inline double bitsPerVertexPerFrame(std::size_t bytes, std::size_t numPoints, std::size_t numFrames)
{
  return 8.0 * static_cast<double>(bytes) / (static_cast<double>(numPoints) * numFrames);
}

} // namespace twc

#endif
