// SPDX-License-Identifier: BSD-3-Clause
// Choosing the quantization steps for a target, with the real coder in the
// loop: the model-based allocation (twcAllocator) or the uniform one gives a
// one-parameter family of step sets; a search over that parameter meets the
// rate, KG error or maximum error the user asked for, measured on the actual
// bytes and the actual reconstruction, so that the promise is kept even where
// the models are off.
#ifndef twcRateControl_h
#define twcRateControl_h

#include "twcCodec.h"
#include "twcCodingOrder.h"
#include "twcSegment.h"

#include "twcAllocator.h"

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace twc
{

/// The coded subbands and how they were obtained. With time segments the
/// bands of segment 0 come first (coarse to fine), then those of segment 1...
struct CodedBands
{
  std::vector<SegmentSpan> segments;
  std::vector<std::array<QuantizerParams, 3>> quantizers;
  std::vector<std::vector<std::uint8_t>> payloads; ///< BAND section payloads
  std::size_t bytes = 0;                           ///< of all payloads
  double parameter = 0;                            ///< the global step, or lambda
  int passes = 0;                                  ///< coding or reconstruction passes
  double transformSeconds = 0;  ///< the forward transform and synthesis gains
  double allocationSeconds = 0; ///< model fitting, rate-distortion curves, lambda choices
};

/// Transforms, allocates, quantizes and codes the bands of `seq` for the
/// target in `opt`, each segment of `segments` on its own but under one
/// lambda; `fixedBytes` is what the rest of the file takes (the rate target
/// counts every byte). With `mesh` the bands get the mesh coding in that
/// order, else the paper's; `counted` (the bands of a 2.x file) starts
/// their models as counts (BitModel::warm).
/// `consume` (the same sequence, writable) lets rate and step targets
/// transform its coordinates in place instead of a copy: they are gone after.
CodedBands codeBands(const Sequence& seq, const EncoderOptions& opt,
  const std::vector<SegmentSpan>& segments, std::size_t fixedBytes, const CodingOrder* mesh,
  bool counted, Sequence* consume = nullptr);

/// For a two-pass encoding of a stream (twcStreamEncoder): one segment's
/// allocation, its models calibrated on the real coder near the target, and
/// what the rest of its bytes and its deviation from the frame means are.
struct SegmentModel
{
  std::unique_ptr<Allocator> allocator;
  double coefficients = 0; ///< 3 V frames
  double deviation = 0;    ///< the KG error's denominator over the segment
  double lambda = 0;       ///< where it was calibrated
  /// What the coder took, and the squared error it left, at `lambda`.
  double anchorBytes = 0, anchorSquaredError = 0;
  /// The band bytes, and the squared error, at another lambda.
  double predictedBytes(double lambda) const;
  double predictedSquaredError(double lambda) const;
};
/// `bitsPerCoefficient` is the target rate of the bands (Rate targets), or
/// 0 to calibrate at the lambda of the target distortion; an `anchorLambda`
/// (the lambda the segments before gave) calibrates and anchors there.
/// With a rate target, `consume` as for codeBands.
SegmentModel modelSegment(const Sequence& segment, const EncoderOptions& opt, int levels,
  const CodingOrder* mesh, double bitsPerCoefficient, double anchorLambda = 0,
  Sequence* consume = nullptr);
/// Codes one segment with given steps (3 per band), as many times as asked
/// (the two-pass encoder may code a segment twice): transformed once.
/// `consume` as for codeBands, and then no squared error can be measured.
class SegmentCoder
{
public:
  SegmentCoder(const Sequence& segment, const EncoderOptions& opt, int levels,
    const CodingOrder* mesh, Sequence* consume = nullptr);
  ~SegmentCoder();
  /// `squaredError`, if given, receives the reconstruction's squared error.
  CodedBands code(const std::vector<double>& steps, double* squaredError = nullptr);
  struct Internal;

private:
  std::unique_ptr<Internal> I;
};

/// The number of levels the model predicts to be best for this target.
int chooseLevels(const Sequence& seq, const EncoderOptions& opt, const CodingOrder* mesh);

} // namespace twc

#endif
