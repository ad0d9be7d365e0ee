// SPDX-License-Identifier: BSD-3-Clause
// The HEAD section: what a decoder must know before it reads any subband.
#ifndef twcHeader_h
#define twcHeader_h

#include "twcByteIO.h"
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
  /// Frames per time segment (the last may hold fewer); 0 for a file of one
  /// segment (format 1.x), whose quantizers are here. In a file of several
  /// (2.x) each segment carries its own levels and quantizers, and `levels`
  /// is that of a full segment.
  std::uint64_t segmentFrames = 0;
  /// One quantizer per band (coarse to fine) and coordinate (1.x files).
  std::vector<std::array<QuantizerParams, 3>> quantizers;

  int numBands() const { return levels + 1; }
};

/// Writes the 1.x layout when segmentFrames is 0, else the 2.x one.
void writeHeader(const Header& h, std::vector<std::uint8_t>& out);
/// Checks every field (enumerations, levels against frames, sizes against the
/// format's limits, steps finite and positive) and throws twc::Error in words.
/// `major` is the file's format version (1: quantizers here; 2: segments).
Header readHeader(const std::uint8_t* data, std::size_t size, int major = 1);

/// Reads one band's three quantizers (step f64, offset f64), checked.
void readQuantizers(ByteReader& r, std::array<QuantizerParams, 3>& band);
void writeQuantizers(ByteWriter& w, const std::array<QuantizerParams, 3>& band);

/// The TIME section: one f64 per frame.
void writeTimes(const std::vector<double>& times, std::vector<std::uint8_t>& out);
std::vector<double> readTimes(const std::uint8_t* data, std::size_t size, std::uint64_t numFrames);

} // namespace twc

#endif
