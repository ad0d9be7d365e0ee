// SPDX-License-Identifier: BSD-3-Clause
// Checks of a sequence's coordinates before coding, beyond Sequence::validate:
// magnitudes the transform cannot carry (refused) and outliers that would
// ruin the precision of every other point (reported, so that the caller warns).
#ifndef twcInputCheck_h
#define twcInputCheck_h

#include "twcLifting.h"
#include "twcSequence.h"

#include <cstddef>
#include <string>
#include <vector>

namespace twc
{

/// Throws twc::Error, naming the point and the time step, if a coordinate is
/// so large that `levels` levels of `scheme` could carry it past what the
/// sequence's precision holds (float32: about 3.4e38 / transformGrowth,
/// with a margin for quantization and the inverse transform).
void checkTransformRange(const Sequence& seq, WaveletScheme scheme, int levels);

/// A coordinate far outside the rest of the mesh.
struct Outlier
{
  std::size_t frame = 0, point = 0;
  int coordinate = 0; ///< 0 x, 1 y, 2 z
  double value = 0;
  /// Its distance beyond the bulk of the points, in units of the bulk's extent.
  double extents = 0;
};

struct OutlierReport
{
  std::vector<Outlier> outliers; ///< the farthest first, at most maxReported
  std::size_t count = 0;         ///< coordinates beyond the limit, in all
  double extent = 0;             ///< the bulk's extent (largest 1-99 % range)
  bool empty() const { return count == 0; }
  /// One warning in words: the farthest outlier, why it matters, the count.
  std::string describe() const;
};

/// Coordinates more than `factor` times the bulk's extent beyond it. The bulk
/// of each coordinate is its 1st to 99th percentile over (a sample of) all
/// points and frames; its extent, the largest of the three ranges. One point
/// at 1e30 among points within 1 sets the range of the quantizers and the
/// scale of the KG error, and every other point then loses its precision.
OutlierReport findOutliers(const Sequence& seq, double factor = 100, std::size_t maxReported = 5);

} // namespace twc

#endif
