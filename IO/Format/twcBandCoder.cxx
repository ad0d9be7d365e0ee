// SPDX-License-Identifier: BSD-3-Clause
#include "twcBandCoder.h"

#include "twcMeshPrediction.h"

#include "twcQuantizer.h" // MaxQuantizedMagnitude
#include "twcRangeCoder.h"
#include "twcSequence.h" // twc::Error

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <unordered_map>

namespace twc
{

namespace
{

using namespace prediction;

constexpr int NumClasses = 9;
constexpr int NumGroups = 3;
constexpr int MaxPrefix = 31; // Exp-Golomb prefix: values up to 2^31

/// Neighbourhood activity (2 * previous frame + previous vertex + previous
/// coordinate, in quantization steps) mapped to a context class.
inline int activityClass(std::uint32_t a)
{
  static constexpr std::uint8_t Table[41] = { 0, 1, 2, 3, 3, 4, 4, 4, 5, 5, 5, 5, 5, 6, 6, 6, 6,
    6, 6, 6, 6, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7 };
  return a <= 40 ? Table[a] : 8;
}

/// The adaptive models of one coordinate of one band.
struct CoordinateModels
{
  BitModel zero[NumClasses];
  BitModel sign[3]; // by the sign of the same vertex in the previous frame
  BitModel greater1[NumClasses];
  BitModel greater2[NumClasses];
  BitModel prefix[NumGroups][MaxPrefix];
  BitModel mantissaTop[MaxPrefix + 1];

  /// Every model learns as a count does at first (BitModel::warm).
  void warm()
  {
    for (BitModel* group : { zero, greater1, greater2 })
      for (int k = 0; k < NumClasses; ++k)
        group[k].warm();
    for (BitModel& m : sign)
      m.warm();
    for (auto& g : prefix)
      for (BitModel& m : g)
        m.warm();
    for (BitModel& m : mantissaTop)
      m.warm();
  }
};

std::vector<CoordinateModels> newModels(bool warm)
{
  std::vector<CoordinateModels> models(3);
  if (warm)
    for (CoordinateModels& m : models)
      m.warm();
  return models;
}

/// The two directions share one traversal, so that encoder and decoder
/// cannot drift apart: Io::bit(model, b) codes b (encoder) or returns the
/// decoded bit (decoder, b ignored).
struct EncodeIo
{
  RangeEncoder rc;
  int bit(BitModel& m, int b)
  {
    rc.encode(m, b);
    return b;
  }
  int direct(int b)
  {
    rc.encodeDirect(b);
    return b;
  }
};

struct DecodeIo
{
  RangeDecoder rc;
  int bit(BitModel& m, int) { return rc.decode(m); }
  int direct(int) { return rc.decodeDirect(); }
};

template <class Io>
std::int32_t codeSymbol(Io& io, CoordinateModels& m, int cls, int signCtx, std::int32_t s)
{
  if (!io.bit(m.zero[cls], s != 0))
  {
    return 0;
  }
  const int negative = io.bit(m.sign[signCtx], s < 0);
  std::uint32_t mag = static_cast<std::uint32_t>(s < 0 ? -static_cast<std::int64_t>(s) : s);
  if (!io.bit(m.greater1[cls], mag > 1))
  {
    mag = 1;
  }
  else if (!io.bit(m.greater2[cls], mag > 2))
  {
    mag = 2;
  }
  else
  {
    // Exp-Golomb of r = mag - 3: the bit length L of r + 1 in unary, then
    // its L - 1 bits under the leading one (the first one modelled).
    const std::uint32_t r1 = mag - 2;
    int len = 1;
    while (len < 32 && (r1 >> len) != 0) // (the decoder's r1 is meaningless)
    {
      ++len;
    }
    BitModel* prefix = m.prefix[std::min(cls / 3, NumGroups - 1)];
    int decodedLen = 1;
    while (io.bit(prefix[decodedLen - 1], decodedLen < len))
    {
      if (++decodedLen > MaxPrefix)
      {
        throw Error("A coefficient stream holds an impossible value: the file is corrupt.");
      }
    }
    std::uint32_t v = 1;
    for (int i = decodedLen - 2; i >= 0; --i)
    {
      const int b = static_cast<int>((r1 >> i) & 1u);
      v = (v << 1) |
        static_cast<std::uint32_t>(
          i == decodedLen - 2 ? io.bit(m.mantissaTop[decodedLen], b) : io.direct(b));
    }
    mag = v + 2;
  }
  const std::int64_t value = negative ? -static_cast<std::int64_t>(mag) : mag;
  if (value > INT32_MAX || value < INT32_MIN)
  {
    throw Error("A coefficient stream holds an impossible value: the file is corrupt.");
  }
  return static_cast<std::int32_t>(value);
}

inline std::uint32_t magnitude(std::int32_t s)
{
  return s < 0 ? static_cast<std::uint32_t>(-static_cast<std::int64_t>(s)) : std::uint32_t(s);
}

/// Codes the symbols of the coordinates flagged in `coded`, frame by frame,
/// vertex by vertex, x y z. `sym` holds the symbols (encoder: input,
/// decoder: output).
template <class Io>
void traverse(Io& io, std::int32_t* sym, const BandView& band, const std::array<bool, 3>& coded,
  bool warm)
{
  std::vector<CoordinateModels> models = newModels(warm);
  const std::size_t V = band.points;
  for (std::size_t f = 0; f < band.frames; ++f)
  {
    std::int32_t* cur = sym + f * V * 3;
    const std::int32_t* prev = f > 0 ? cur - V * 3 : nullptr;
    for (std::size_t v = 0; v < V; ++v)
    {
      for (int c = 0; c < 3; ++c)
      {
        if (!coded[c])
        {
          continue;
        }
        const std::size_t i = v * 3 + c;
        const std::uint32_t t = prev ? std::min(magnitude(prev[i]), 64u) : 0;
        const std::uint32_t p = v > 0 ? std::min(magnitude(cur[i - 3]), 64u) : 0;
        const std::uint32_t o = c > 0 ? std::min(magnitude(cur[i - 1]), 64u) : 0;
        const int cls = activityClass(2 * t + p + o);
        const int signCtx = !prev || prev[i] == 0 ? 0 : (prev[i] > 0 ? 1 : 2);
        cur[i] = codeSymbol(io, models[c], cls, signCtx, cur[i]);
      }
    }
  }
}


/// The mesh coding of a band: points in the coding order, each index
/// predicted (per frame and coordinate: not at all, from the neighbours, or
/// from the previous frame and the neighbours' motion) and coded with
/// contexts from its neighbours coded before it. `q` holds the indices
/// (encoder: input; decoder: output); `modes` the predictor of each frame
/// and coordinate (encoder: input; decoder: filled).
template <class Io>
void traverseMesh(Io& io, std::int32_t* q, const BandView& band, const std::array<bool, 3>& coded,
  const CodingOrder& m, std::vector<std::uint8_t>& modes, bool warm, bool similar)
{
  std::vector<CoordinateModels> models = newModels(warm);
  BitModel predicted[3], motion[3], closest[3], repeated[3];
  if (warm)
    for (int c = 0; c < 3; ++c)
    {
      predicted[c].warm();
      motion[c].warm();
      closest[c].warm();
      repeated[c].warm();
    }
  const std::size_t V = band.points, fs = 3 * V;
  std::vector<std::int32_t> sym(2 * fs, 0); // the symbols of this frame and the previous
  std::vector<HistoryMatch> history;
  if (similar)
    history.assign(3, HistoryMatch(V));
  for (std::size_t f = 0; f < band.frames; ++f)
  {
    std::int32_t* cur = q + f * fs;
    const std::int32_t* prev = f > 0 ? cur - fs : nullptr;
    std::int32_t* s = sym.data() + (f % 2) * fs;
    const std::int32_t* sPrev = f > 0 ? sym.data() + ((f + 1) % 2) * fs : nullptr;
    int mode[3] = { 0, 0, 0 };
    for (int c = 0; c < 3; ++c)
    {
      if (!coded[c])
        continue;
      std::uint8_t& mc = modes[3 * f + c];
      if (io.bit(predicted[c], mc != NoPrediction))
      {
        if (f > 0 && io.bit(motion[c], mc == Motion || mc == Similar || mc == Repeated))
        {
          if (similar && io.bit(closest[c], mc == Similar || mc == Repeated))
            mc = io.bit(repeated[c], mc == Repeated) ? Repeated : Similar;
          else
            mc = Motion;
        }
        else
          mc = Spatial;
      }
      else
      {
        mc = NoPrediction;
      }
      mode[c] = mc;
      if (similar)
        history[c].start();
    }
    for (std::size_t i = 0; i < V; ++i)
    {
      const std::size_t v = m.order[i];
      for (int c = 0; c < 3; ++c)
      {
        if (!coded[c])
          continue;
        const std::size_t k = 3 * v + c;
        const std::int64_t pred = mode[c] == NoPrediction ? 0
          : mode[c] == Similar  ? predictSimilar(cur, prev, f > 1 ? prev - fs : nullptr, m, i, c)
          : mode[c] == Repeated ? predictRepeated(cur, prev, f > 1 ? prev - fs : nullptr, m, i, c, history[c])
                               : predict(mode[c], neighbourSums(cur, mode[c] == Motion ? prev : nullptr, m, i, c),
                                   mode[c] == Motion ? prev[k] : 0);
        // Contexts: the same point in the previous frame, the neighbours
        // coded before (their mean magnitude), the previous coordinate.
        std::uint32_t nsum = 0, n = 0;
        for (std::uint32_t j = m.priorBegin[i]; j < m.priorBegin[i + 1]; ++j, ++n)
          nsum += std::min(magnitude(s[3 * std::size_t(m.prior[j]) + c]), 64u);
        const std::uint32_t t = sPrev ? std::min(magnitude(sPrev[k]), 64u) : 0;
        const std::uint32_t p = n ? (nsum + n / 2) / n : 0;
        const std::uint32_t o = c > 0 ? std::min(magnitude(s[k - 1]), 64u) : 0;
        const int cls = activityClass(2 * t + p + o);
        const int signCtx = !sPrev || sPrev[k] == 0 ? 0 : (sPrev[k] > 0 ? 1 : 2);
        s[k] = codeSymbol(io, models[c], cls, signCtx, static_cast<std::int32_t>(cur[k] - pred));
        const std::int64_t value = pred + s[k];
        if (value > MaxQuantizedMagnitude || value < -MaxQuantizedMagnitude)
        {
          throw Error("A coefficient stream holds an impossible value: the file is corrupt.");
        }
        cur[k] = static_cast<std::int32_t>(value);
        if (mode[c] == Repeated)
          history[c].remember(k, static_cast<std::uint32_t>(v));
      }
    }
    for (HistoryMatch& h : history)
      h.append(cur);
  }
}


/// Indices to the symbols coded: themselves, or differences along the
/// vertex order within each frame and coordinate.
void toSymbols(const std::int32_t* q, const BandView& band, bool differential, std::int32_t* sym)
{
  const std::size_t n = band.size(), fs = band.points * 3;
  if (!differential)
  {
    std::copy(q, q + n, sym);
    return;
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    sym[i] = (i % fs) < 3 ? q[i] : q[i] - q[i - 3];
  }
}

void fromSymbols(const std::int32_t* sym, const BandView& band, bool differential, std::int32_t* q)
{
  const std::size_t n = band.size(), fs = band.points * 3;
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::int64_t v = (differential && (i % fs) >= 3) ? std::int64_t(sym[i]) + q[i - 3] : sym[i];
    if (v > INT32_MAX || v < INT32_MIN)
    {
      throw Error("A coefficient stream holds an impossible value: the file is corrupt.");
    }
    q[i] = static_cast<std::int32_t>(v);
  }
}

} // namespace

void encodeBand(const std::int32_t* q, const BandView& band, bool differential,
  std::vector<std::uint8_t>& out, const CodingOrder* mesh, bool warm, bool similar)
{
  std::array<bool, 3> coded{ false, false, false };
  for (std::size_t i = 0; i < band.size(); ++i)
  {
    coded[i % 3] = coded[i % 3] || q[i] != 0;
  }
  for (int c = 0; c < 3; ++c)
  {
    out.push_back(coded[c] ? 1 : 0);
  }
  EncodeIo io{ RangeEncoder(out) };
  std::vector<std::int32_t> sym(q, q + band.size());
  if (mesh)
  {
    std::vector<std::uint8_t> modes = choosePredictors(q, band, *mesh, similar);
    traverseMesh(io, sym.data(), band, coded, *mesh, modes, warm, similar);
  }
  else
  {
    toSymbols(q, band, differential, sym.data());
    traverse(io, sym.data(), band, coded, warm);
  }
  io.rc.finish();
}

std::array<bool, 3> checkBandStream(const std::uint8_t* data, std::size_t size, const BandView& band)
{
  if (size < 3)
  {
    throw Error("A subband section is too short: the file is truncated or corrupt.");
  }
  std::array<bool, 3> coded{};
  std::size_t codedValues = 0;
  for (int c = 0; c < 3; ++c)
  {
    if (data[c] > 1)
    {
      throw Error("A subband section has an invalid coordinate flag: the file is corrupt.");
    }
    coded[c] = data[c] == 1;
    codedValues += coded[c] ? band.frames * band.points : 0;
  }
  // Each coded index costs at least one binary decision, and each decision
  // at least MinBitsPerDecision bits: a short stream cannot hold many.
  const double capacity = 8.0 * (static_cast<double>(size) + 2) / MinBitsPerDecision;
  if (static_cast<double>(codedValues) > capacity)
  {
    throw Error("A subband section is far too short for the values it should hold: the file is "
                "truncated or corrupt.");
  }
  return coded;
}

void decodeBand(const std::uint8_t* data, std::size_t size, const BandView& band, bool differential,
  std::int32_t* q, const CodingOrder* mesh, bool warm, bool similar)
{
  const std::array<bool, 3> coded = checkBandStream(data, size, band);
  if (mesh && mesh->size() != band.points)
  {
    throw Error("The coding order does not match the band.");
  }
  DecodeIo io{ RangeDecoder(data + 3, size - 3) };
  if (mesh)
  {
    std::fill(q, q + band.size(), 0);
    std::vector<std::uint8_t> modes(3 * band.frames, 0);
    traverseMesh(io, q, band, coded, *mesh, modes, warm, similar);
  }
  else
  {
    std::vector<std::int32_t> sym(band.size(), 0);
    traverse(io, sym.data(), band, coded, warm);
    fromSymbols(sym.data(), band, differential, q);
  }
  if (io.rc.overrun())
  {
    throw Error("A subband section ends before its values: the file is truncated or corrupt.");
  }
}

double zerothOrderEntropyBits(
  const std::int32_t* q, const BandView& band, bool differential, const CodingOrder* mesh)
{
  std::vector<std::int32_t> sym(band.size());
  if (mesh)
  {
    // The residuals of the predictors the encoder chooses.
    const std::vector<std::uint8_t> modes = choosePredictors(q, band, *mesh);
    const std::size_t fs = 3 * band.points;
    for (std::size_t f = 0; f < band.frames; ++f)
    {
      const std::int32_t* cur = q + f * fs;
      for (std::size_t i = 0; i < band.points; ++i)
        for (int c = 0; c < 3; ++c)
        {
          const std::size_t k = 3 * std::size_t(mesh->order[i]) + c;
          const std::int32_t* prev = f > 0 ? cur - fs : nullptr;
          const int mode = modes[3 * f + c];
          const std::int64_t pred = mode == NoPrediction
            ? 0
            : predict(mode, neighbourSums(cur, prev, *mesh, i, c), prev ? prev[k] : 0);
          sym[f * fs + k] = static_cast<std::int32_t>(cur[k] - pred);
        }
    }
  }
  else
  {
    toSymbols(q, band, differential, sym.data());
  }
  double bits = 0;
  for (int c = 0; c < 3; ++c)
  {
    std::unordered_map<std::int32_t, std::size_t> histogram;
    std::size_t n = 0;
    for (std::size_t i = c; i < sym.size(); i += 3, ++n)
    {
      ++histogram[sym[i]];
    }
    for (const auto& kv : histogram)
    {
      const double p = static_cast<double>(kv.second) / static_cast<double>(n);
      bits -= static_cast<double>(kv.second) * std::log2(p);
    }
  }
  return bits;
}

} // namespace twc
