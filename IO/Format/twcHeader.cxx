// SPDX-License-Identifier: BSD-3-Clause
#include "twcHeader.h"

#include "twcByteIO.h"
#include "twcFormat.h"

#include <cmath>

namespace twc
{

void writeHeader(const Header& h, std::vector<std::uint8_t>& out)
{
  ByteWriter w(out);
  w.u8(static_cast<std::uint8_t>(h.kind));
  w.u8(static_cast<std::uint8_t>(h.scalar));
  w.u8(static_cast<std::uint8_t>(h.scheme));
  w.u8(static_cast<std::uint8_t>(h.levels));
  w.u64(h.numPoints);
  w.u64(h.numFrames);
  if (h.segmentFrames > 0)
  {
    w.u64(h.segmentFrames);
    return;
  }
  for (const auto& band : h.quantizers)
  {
    writeQuantizers(w, band);
  }
}

void writeQuantizers(ByteWriter& w, const std::array<QuantizerParams, 3>& band)
{
  for (const QuantizerParams& q : band)
  {
    w.f64(q.step);
    w.f64(q.offset);
  }
}

void readQuantizers(ByteReader& r, std::array<QuantizerParams, 3>& band)
{
  for (QuantizerParams& q : band)
  {
    q.step = r.f64();
    q.offset = r.f64();
    if (!(std::isfinite(q.step) && q.step > 0) || !(q.offset >= -0.5 && q.offset <= 0.5))
    {
      throw Error("The file holds an invalid quantizer: it is corrupt.");
    }
  }
}

Header readHeader(const std::uint8_t* data, std::size_t size, int major)
{
  ByteReader r(data, size, "header");
  Header h;
  const std::uint8_t kind = r.u8(), scalar = r.u8(), scheme = r.u8(), levels = r.u8();
  if (kind > 1)
  {
    throw Error("The header names an unknown dataset type (" + std::to_string(kind) + ").");
  }
  if (scalar > 1)
  {
    throw Error("The header names an unknown coordinate precision (" + std::to_string(scalar) + ").");
  }
  if (scheme >= NumWaveletSchemes)
  {
    throw Error("The header names an unknown wavelet (" + std::to_string(scheme) + ").");
  }
  h.kind = static_cast<DatasetKind>(kind);
  h.scalar = static_cast<ScalarKind>(scalar);
  h.scheme = static_cast<WaveletScheme>(scheme);
  h.levels = levels;
  h.numPoints = r.u64();
  h.numFrames = r.u64();
  if (h.numPoints == 0 || h.numPoints > format::MaxPoints || h.numFrames == 0 ||
    h.numFrames > format::MaxFrames || 3 * h.numPoints * h.numFrames > format::MaxValues)
  {
    throw Error("The header declares " + std::to_string(h.numPoints) + " points and " +
      std::to_string(h.numFrames) + " time steps, which this format does not allow: the file is "
                                    "corrupt.");
  }
  if (major > 1)
  {
    h.segmentFrames = r.u64();
    if (h.segmentFrames == 0 || h.segmentFrames > h.numFrames || h.levels > format::MaxLevels ||
      h.levels > maxLevels(h.segmentFrames) || r.remaining() != 0)
    {
      throw Error("The header declares " + std::to_string(h.levels) + " wavelet levels over time "
        "segments of " + std::to_string(h.segmentFrames) + " of " + std::to_string(h.numFrames) +
        " time steps: the file is corrupt.");
    }
    return h;
  }
  if (h.levels > format::MaxLevels || h.levels > maxLevels(h.numFrames))
  {
    throw Error("The header declares " + std::to_string(h.levels) + " wavelet levels for " +
      std::to_string(h.numFrames) + " time steps: the file is corrupt.");
  }
  if (r.remaining() != static_cast<std::size_t>(h.numBands()) * 3 * format::HeaderPerQuantizer)
  {
    throw Error("The header has the wrong size for its quantizers: the file is corrupt.");
  }
  h.quantizers.resize(h.numBands());
  for (auto& band : h.quantizers)
  {
    readQuantizers(r, band);
  }
  return h;
}

void writeTimes(const std::vector<double>& times, std::vector<std::uint8_t>& out)
{
  ByteWriter w(out);
  for (double t : times)
  {
    w.f64(t);
  }
}

std::vector<double> readTimes(const std::uint8_t* data, std::size_t size, std::uint64_t numFrames)
{
  if (size != numFrames * 8)
  {
    throw Error("The time section has " + std::to_string(size) + " bytes for " +
      std::to_string(numFrames) + " time steps: the file is corrupt.");
  }
  ByteReader r(data, size, "time section");
  std::vector<double> times(numFrames);
  for (std::size_t k = 0; k < times.size(); ++k)
  {
    times[k] = r.f64();
    // The encoder writes finite, increasing times (Sequence::validate); a
    // reader's time steps (ParaView's animation) rely on that order.
    if (!std::isfinite(times[k]) || (k > 0 && !(times[k] > times[k - 1])))
    {
      throw Error("The time values of the file do not increase: the file is corrupt.");
    }
  }
  return times;
}

} // namespace twc
