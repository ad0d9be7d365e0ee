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

#include <cstdint>
#include <vector>

namespace twc
{

/// The coded subbands and how they were obtained.
struct CodedBands
{
  std::vector<std::array<QuantizerParams, 3>> quantizers;
  std::vector<std::vector<std::uint8_t>> payloads; ///< BAND section payloads
  std::size_t bytes = 0;                           ///< of all payloads
  double parameter = 0;                            ///< the global step, or lambda
  int passes = 0;                                  ///< coding or reconstruction passes
  double transformSeconds = 0;  ///< the forward transform and synthesis gains
  double allocationSeconds = 0; ///< model fitting, rate-distortion curves, lambda choices
};

/// Transforms, allocates, quantizes and codes the bands of `seq` for the
/// target in `opt`; `fixedBytes` is what the rest of the file takes (the
/// rate target counts every byte). With `mesh` the bands get the mesh
/// coding in that order, else the paper's.
CodedBands codeBands(const Sequence& seq, const EncoderOptions& opt, int levels,
  std::size_t fixedBytes, const CodingOrder* mesh);

/// The number of levels the model predicts to be best for this target.
int chooseLevels(const Sequence& seq, const EncoderOptions& opt, const CodingOrder* mesh);

} // namespace twc

#endif
