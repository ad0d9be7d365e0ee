// SPDX-License-Identifier: BSD-3-Clause
// The HEAD section: what a decoder must know before it reads any subband.
#ifndef twcHeader_h
#define twcHeader_h

#include "twcLifting.h"
#include "twcQuantizer.h"
#include "twcSequence.h"

#include <array>
#include <cstdint>
#include <vector>

namespace twc
{

struct Header
{
  DatasetKind kind = DatasetKind::PolyData;
  ScalarKind scalar = ScalarKind::Float32;
  WaveletScheme scheme = WaveletScheme::W42;
  int levels = 0;
  std::uint64_t numPoints = 0;
  std::uint64_t numFrames = 0;
  /// One quantizer per band (coarse to fine) and coordinate.
  std::vector<std::array<QuantizerParams, 3>> quantizers;

  int numBands() const { return levels + 1; }
};

void writeHeader(const Header& h, std::vector<std::uint8_t>& out);
/// Checks every field (enumerations, levels against frames, sizes against the
/// format's limits, steps finite and positive) and throws twc::Error in words.
Header readHeader(const std::uint8_t* data, std::size_t size);

/// The TIME section: one f64 per frame.
void writeTimes(const std::vector<double>& times, std::vector<std::uint8_t>& out);
std::vector<double> readTimes(const std::uint8_t* data, std::size_t size, std::uint64_t numFrames);

} // namespace twc

#endif
