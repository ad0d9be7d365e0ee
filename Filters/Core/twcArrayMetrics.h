// SPDX-License-Identifier: BSD-3-Clause
// The errors of the data arrays of a decoded sequence against the original:
// what `twc compare` and the Temporal Error filter report beside the
// geometry's KG error, per array and component (the largest error, what a
// bound promises, and the RMS error).
#ifndef twcArrayMetrics_h
#define twcArrayMetrics_h

#include "twcSequence.h"

#include <string>
#include <vector>

namespace twc
{

struct ArrayError
{
  std::string name;
  DataArray::Association association = DataArray::Association::Point;
  int components = 1;
  std::vector<double> maxError; ///< per component, over every tuple and frame compared
  std::vector<double> rmsError; ///< per component
  std::size_t values = 0;       ///< values compared
};

/// For each array of `decoded` that `original` also has (same name,
/// association and number of components, any numeric type), its errors:
/// decoded frame m against original frame originalFrame[m] (all frames in
/// order when empty) for time-varying arrays, the one block for static ones.
/// Values that are not finite count as equal when both are the same kind of
/// value (NaN for NaN, +inf for +inf), else as an infinite error.
std::vector<ArrayError> compareArrays(const Sequence& original, const Sequence& decoded,
  const std::vector<std::size_t>& originalFrame = {});

/// Value i of an array of any numeric type, as a double.
double numericValue(const DataArray& a, std::size_t i);

} // namespace twc

#endif
