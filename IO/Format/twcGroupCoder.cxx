// SPDX-License-Identifier: BSD-3-Clause
#include "twcGroupCoder.h"

#include "twcByteIO.h"
#include "twcMeshPrediction.h"
#include "twcSequence.h" // twc::Error
#include "twcSymbolCoder.h"

#include <algorithm>
#include <array>
#include <memory>

namespace twc
{

namespace
{

using namespace prediction;

constexpr std::size_t GroupSize = 16;
constexpr int Classes = 32;     ///< bit lengths 0..31 of |residual| < 2^31
constexpr int ModelledBits = 5; ///< of a magnitude above class 5, the top bits modelled

/// The models of one coordinate of one band.
struct GroupModels
{
  SymbolModel<Classes> cls[25];
  SymbolModel<2> mag1[4];
  SymbolModel<4> mag2[4];
  SymbolModel<8> mag3[4];
  SymbolModel<16> mag4[4];
  SymbolModel<32> mag5[4];
  SymbolModel<32> magHigh[Classes - 6][4]; ///< classes 6..31: the top 5 bits
  SymbolModel<2> sign[9];
  SymbolModel<2> predicted, motion; ///< the frame's predictor

  GroupModels()
  {
    // Most groups are zero or hold ones: the classes start there rather
    // than spread evenly over 32 (a band's first groups cost less).
    for (SymbolModel<Classes>& m : cls)
    {
      m.freq[0] = 8;
      m.freq[1] = 4;
      m.freq[2] = 2;
      m.total += 7 + 3 + 1;
    }
  }
};

inline std::uint32_t magnitudeOf(std::int64_t r)
{
  return static_cast<std::uint32_t>(r < 0 ? -r : r);
}

inline int bitLength(std::uint32_t a)
{
  return a == 0 ? 0 : 32 - __builtin_clz(a);
}

/// 0, 1 or 2 for a residual of 0, > 0 or < 0.
inline int signOf(std::int64_t r)
{
  return r == 0 ? 0 : (r > 0 ? 1 : 2);
}

/// The two directions share the symbol traversal, so that encoder and
/// decoder cannot drift apart: Io::symbol(model, s) codes s (encoder) or
/// returns the decoded symbol (decoder, s ignored).
struct EncodeIo
{
  static constexpr bool Encoding = true;
  SymbolEncoder rc;
  template <int N>
  int symbol(SymbolModel<N>& m, int s)
  {
    rc.encode(m, s);
    return s;
  }
  std::uint32_t bits(std::uint32_t v, int n)
  {
    rc.encodeBits(v, n);
    return v;
  }
};

struct DecodeIo
{
  static constexpr bool Encoding = false;
  SymbolDecoder rc;
  template <int N>
  int symbol(SymbolModel<N>& m, int)
  {
    return rc.decode(m);
  }
  std::uint32_t bits(std::uint32_t, int n) { return rc.decodeBits(n); }
};

/// Magnitude a (< 2^k) of a residual in a group of class k > 0.
template <class Io>
std::uint32_t codeMagnitude(Io& io, GroupModels& m, int k, int state, std::uint32_t a)
{
  switch (k)
  {
    case 1:
      return static_cast<std::uint32_t>(io.symbol(m.mag1[state], static_cast<int>(a)));
    case 2:
      return static_cast<std::uint32_t>(io.symbol(m.mag2[state], static_cast<int>(a)));
    case 3:
      return static_cast<std::uint32_t>(io.symbol(m.mag3[state], static_cast<int>(a)));
    case 4:
      return static_cast<std::uint32_t>(io.symbol(m.mag4[state], static_cast<int>(a)));
    case 5:
      return static_cast<std::uint32_t>(io.symbol(m.mag5[state], static_cast<int>(a)));
    default:
    {
      const int low = k - ModelledBits;
      std::uint32_t v = static_cast<std::uint32_t>(io.symbol(m.magHigh[k - 6][state], static_cast<int>(a >> low)));
      // The low bits raw, at most 16 at a time.
      for (int done = 0; done < low;)
      {
        const int n = std::min(16, low - done);
        const int shift = low - done - n;
        v = (v << n) | io.bits((a >> shift) & ((1u << n) - 1), n);
        done += n;
      }
      return v;
    }
  }
}

/// The coding of one coordinate of a band, a frame at a time: its models,
/// and what the contexts keep of the previous frame (its residuals and its
/// groups' classes). Io codes into (or from) this coordinate's own stream.
template <class Io>
class CoordinateCoder
{
public:
  CoordinateCoder(Io io, std::size_t points)
    : IO(std::move(io))
    , Models(std::make_unique<GroupModels>())
    , V(points)
    , Groups((points + GroupSize - 1) / GroupSize)
    , Classes(2 * Groups, 0)
    , Previous(points, 0)
  {
  }
  Io& io() { return IO; }
  /// The classes of the groups of the frame just coded.
  const std::uint8_t* classes() const { return Classes.data() + (Frame + 1) % 2 * Groups; }

  /// Codes frame f's predictor and the residuals r of its points in the
  /// coding order (encoder: input; decoder: output, all zero on entry).
  void frame(std::size_t f, std::uint8_t& mode, std::int32_t* r)
  {
    GroupModels& m = *Models;
    if (IO.symbol(m.predicted, mode != NoPrediction))
      mode = f > 0 && IO.symbol(m.motion, mode == Motion) ? Motion : Spatial;
    else
      mode = NoPrediction;
    const std::int32_t* rPrev = f > 0 ? Previous.data() : nullptr;
    std::uint8_t* cls = Classes.data() + Frame % 2 * Groups;
    const std::uint8_t* clsPrev = Classes.data() + (Frame + 1) % 2 * Groups;
    for (std::size_t g = 0; g < Groups; ++g)
    {
      const std::size_t i0 = g * GroupSize, i1 = std::min(V, i0 + GroupSize);
      std::uint32_t largest = 0;
      if (Io::Encoding)
        for (std::size_t i = i0; i < i1; ++i)
          largest = std::max(largest, magnitudeOf(r[i]));
      const int a = f == 0 ? 4 : std::min<int>(clsPrev[g], 3);
      const int b = g == 0 ? 4 : std::min<int>(cls[g - 1], 3);
      const int k = IO.symbol(m.cls[5 * a + b], bitLength(largest));
      cls[g] = static_cast<std::uint8_t>(k);
      if (k == 0)
        continue;
      for (std::size_t i = i0; i < i1; ++i)
      {
        const int state = rPrev ? static_cast<int>(std::min<std::uint32_t>(magnitudeOf(rPrev[i]), 3)) : 0;
        const std::uint32_t mag = codeMagnitude(IO, m, k, state, magnitudeOf(r[i])) & 0x7FFFFFFFu;
        if (mag == 0)
        {
          r[i] = 0;
          continue;
        }
        const int ctx = 3 * (rPrev ? signOf(rPrev[i]) : 0) + (i > 0 ? signOf(r[i - 1]) : 0);
        const int negative = IO.symbol(m.sign[ctx], r[i] < 0);
        // (|r| < 2^31: class 31 at most; the caller checks the value it rebuilds)
        r[i] = negative ? -static_cast<std::int32_t>(mag) : static_cast<std::int32_t>(mag);
      }
    }
    std::copy(r, r + V, Previous.begin());
    ++Frame;
  }

private:
  Io IO;
  std::unique_ptr<GroupModels> Models;
  std::size_t V, Groups;
  std::vector<std::uint8_t> Classes; ///< this frame's and the previous one's
  std::vector<std::int32_t> Previous;
  std::size_t Frame = 0;
};

/// The coder keeps a band's frames in the coding order, one plane per
/// coordinate: value c of the i-th point coded is at [c V + i]. The walks
/// over prior neighbours (CodingOrder::priorRank) then stay near in memory,
/// where point ids would scatter them over the frame, and the residuals the
/// coordinate coders take have the same layout.
///
/// What the predictions of the i-th point start from (as
/// prediction::neighbourSums, the three coordinates in one walk): the sums,
/// over its prior neighbours (or, with none, the point coded just before
/// it), of their values in frame `cur` and of their change since `prev`
/// (null for the band's first frame).
struct PointSums
{
  std::int64_t value[3] = { 0, 0, 0 }, change[3] = { 0, 0, 0 }, n = 0;
};

inline PointSums sumNeighbours(
  const std::int32_t* cur, const std::int32_t* prev, std::size_t V, const CodingOrder& order, std::size_t i)
{
  PointSums s;
  const auto add = [&](std::size_t p) {
    for (int c = 0; c < 3; ++c)
    {
      const std::int64_t v = cur[c * V + p];
      s.value[c] += v;
      if (prev)
        s.change[c] += v - prev[c * V + p];
    }
    ++s.n;
  };
  for (std::uint32_t j = order.priorBegin[i]; j < order.priorBegin[i + 1]; ++j)
    add(order.priorRank[j]);
  if (s.n == 0 && i > 0)
    add(i - 1);
  return s;
}

/// prediction::predict's Spatial and Motion predictions from those sums.
inline std::int64_t spatialPrediction(const PointSums& s, int c)
{
  return std::clamp<std::int64_t>(
    s.n > 0 ? roundedMean(s.value[c], s.n) : 0, -MaxQuantizedMagnitude, MaxQuantizedMagnitude);
}

inline std::int64_t motionPrediction(const PointSums& s, int c, std::int64_t previous)
{
  return std::clamp<std::int64_t>(
    previous + (s.n > 0 ? roundedMean(s.change[c], s.n) : 0), -MaxQuantizedMagnitude, MaxQuantizedMagnitude);
}

/// Which coordinates hold a nonzero index (the others are not coded).
std::array<bool, 3> codedCoordinates(const std::int32_t* q, const BandView& band)
{
  bool any[3] = { false, false, false };
  const std::size_t n = band.size() / 3;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      any[c] |= q[3 * i + c] != 0;
  return { any[0], any[1], any[2] };
}

} // namespace

namespace
{
/// The encoder's view of a band, a frame at a time: the frame and the one
/// before in the coding order, its residuals under each predictor the
/// grouped coder offers, and the choice among them, from one walk over each
/// point's prior neighbours for its three coordinates. The choice is
/// prediction::choosePredictors' (the smallest sum of absolute residuals,
/// the first of equals), which would walk the neighbours three times more
/// and leave the coder a fourth walk for the residuals.
class FramePredictions
{
public:
  explicit FramePredictions(std::size_t points)
    : V(points)
    , Cur(3 * points)
    , Prev(3 * points)
    , Spatial(3 * points)
    , Motion(3 * points)
  {
  }

  /// Takes the band's next frame (point-id order, 3 values a point), and
  /// chooses the predictors of its coordinates: `mode` receives them
  /// (NoPrediction where not `coded`).
  ///
  /// The walk over the neighbours costs as much as the coding, and most
  /// frames are clear cases (the mean of the neighbours won 492 of the 525
  /// frames and coordinates of vlasic-crane at --step 0.0015): first on a
  /// sample of the points (one in
  /// 8), where a predictor's residuals cost under 3/4 of every other's it is
  /// chosen, and only its residuals are computed; an all-zero coordinate
  /// takes no prediction (no residual beats zeros, and the first of equals
  /// is NoPrediction). Otherwise, and for fewer than 256 points, the full
  /// comparison decides. Coded with --step 0.004 and 0.0015, cow, dance,
  /// horse-gallop and vlasic-crane gave the same files as with the full
  /// comparison on every frame but for one byte less in one of the eight.
  void next(const std::int32_t* frame, bool first, const CodingOrder& order, const std::array<bool, 3>& coded,
    std::uint8_t* mode)
  {
    Cur.swap(Prev);
    bool nonzero[3] = { false, false, false };
    for (std::size_t i = 0; i < V; ++i)
    {
      const std::int32_t* at = frame + 3 * std::size_t(order.order[i]);
      for (int c = 0; c < 3; ++c)
      {
        Cur[c * V + i] = at[c];
        nonzero[c] |= at[c] != 0;
      }
    }
    const std::int32_t* prev = first ? nullptr : Prev.data();
    const int last = prev ? prediction::Motion : prediction::Spatial; // the predictors on offer
    constexpr std::size_t Stride = 8;
    bool decided = true;
    bool sampled = false;
    for (int c = 0; c < 3; ++c)
    {
      mode[c] = NoPrediction;
      sampled = sampled || (coded[c] && nonzero[c]);
    }
    if (sampled && V >= 32 * Stride)
    {
      std::int64_t cost[3][3];
      costs(prev, order, Stride, false, cost);
      for (int c = 0; c < 3 && decided; ++c)
      {
        if (!coded[c] || !nonzero[c])
          continue;
        int best = NoPrediction;
        for (int m = prediction::Spatial; m <= last; ++m)
          if (cost[c][m] < cost[c][best])
            best = m;
        for (int m = NoPrediction; m <= last; ++m)
          decided = decided && (m == best || 4 * cost[c][best] < 3 * cost[c][m]);
        mode[c] = static_cast<std::uint8_t>(best);
      }
    }
    else
      decided = !sampled;
    if (!decided)
    {
      std::int64_t cost[3][3];
      costs(prev, order, 1, true, cost);
      for (int c = 0; c < 3; ++c)
      {
        int best = NoPrediction;
        for (int m = prediction::Spatial; m <= last; ++m)
          if (cost[c][m] < cost[c][best])
            best = m;
        mode[c] = static_cast<std::uint8_t>(coded[c] ? best : NoPrediction);
      }
      return;
    }
    // Only the residuals of the chosen predictors.
    const bool spatial = mode[0] == prediction::Spatial || mode[1] == prediction::Spatial || mode[2] == prediction::Spatial;
    const bool motion = mode[0] == prediction::Motion || mode[1] == prediction::Motion || mode[2] == prediction::Motion;
    if (!spatial && !motion)
      return;
    for (std::size_t i = 0; i < V; ++i)
    {
      const PointSums sums = sumNeighbours(Cur.data(), motion ? prev : nullptr, V, order, i);
      for (int c = 0; c < 3; ++c)
      {
        const std::int64_t x = Cur[c * V + i];
        if (mode[c] == prediction::Spatial)
          Spatial[c * V + i] = static_cast<std::int32_t>(x - spatialPrediction(sums, c));
        else if (mode[c] == prediction::Motion)
          Motion[c * V + i] = static_cast<std::int32_t>(x - motionPrediction(sums, c, prev[c * V + i]));
      }
    }
  }

  /// Coordinate c's residuals under `mode`: the coordinate coder's input,
  /// which it rewrites with the same values.
  std::int32_t* residuals(int c, int mode)
  {
    std::vector<std::int32_t>& r = mode == prediction::Spatial ? Spatial : mode == prediction::Motion ? Motion : Cur;
    return r.data() + c * V;
  }

private:
  /// The sums of absolute residuals of every predictor (cost[c][mode]) over
  /// every `stride`-th point; with `store`, the residuals too.
  void costs(const std::int32_t* prev, const CodingOrder& order, std::size_t stride, bool store, std::int64_t cost[3][3])
  {
    for (int c = 0; c < 3; ++c)
      cost[c][0] = cost[c][1] = cost[c][2] = 0;
    for (std::size_t i = 0; i < V; i += stride)
    {
      const PointSums sums = sumNeighbours(Cur.data(), prev, V, order, i);
      for (int c = 0; c < 3; ++c)
      {
        const std::int64_t x = Cur[c * V + i];
        const std::int64_t s = x - spatialPrediction(sums, c);
        if (store)
          Spatial[c * V + i] = static_cast<std::int32_t>(s);
        cost[c][NoPrediction] += x < 0 ? -x : x;
        cost[c][prediction::Spatial] += s < 0 ? -s : s;
        if (prev)
        {
          const std::int64_t m = x - motionPrediction(sums, c, prev[c * V + i]);
          if (store)
            Motion[c * V + i] = static_cast<std::int32_t>(m);
          cost[c][prediction::Motion] += m < 0 ? -m : m;
        }
      }
    }
  }

  std::size_t V;
  std::vector<std::int32_t> Cur, Prev, Spatial, Motion;
};
} // namespace

void encodeGroupedBand(
  const std::int32_t* q, const BandView& band, const CodingOrder& order, std::vector<std::uint8_t>& out)
{
  const std::size_t V = band.points, F = band.frames, fs = 3 * V;
  const std::array<bool, 3> coded = codedCoordinates(q, band);
  for (int c = 0; c < 3; ++c)
    out.push_back(coded[c] ? 1 : 0);
  std::vector<std::vector<std::uint8_t>> streams(3);
  std::vector<std::unique_ptr<CoordinateCoder<EncodeIo>>> coders(3);
  for (int c = 0; c < 3; ++c)
    if (coded[c])
      coders[c] = std::make_unique<CoordinateCoder<EncodeIo>>(EncodeIo{ SymbolEncoder(streams[c]) }, V);
  FramePredictions frames(V);
  for (std::size_t f = 0; f < F; ++f)
  {
    std::uint8_t mode[3];
    frames.next(q + f * fs, f == 0, order, coded, mode);
    for (int c = 0; c < 3; ++c)
      if (coded[c])
        coders[c]->frame(f, mode[c], frames.residuals(c, mode[c]));
  }
  for (int c = 0; c < 3; ++c)
    if (coded[c])
      coders[c]->io().rc.finish();
  int last = 2;
  while (last >= 0 && !coded[last])
    --last;
  ByteWriter w(out);
  for (int c = 0; c < last; ++c)
    if (coded[c])
      w.varint(streams[c].size());
  for (int c = 0; c < 3; ++c)
    out.insert(out.end(), streams[c].begin(), streams[c].end());
}

namespace
{
/// The streams of a grouped band: which coordinates are coded, where each
/// stream starts and how long it is; checked against the bytes.
struct GroupedStreams
{
  std::array<bool, 3> coded{};
  std::array<std::size_t, 3> offset{}, length{};
};

GroupedStreams groupedStreams(const std::uint8_t* data, std::size_t size, const BandView& band)
{
  const std::size_t V = band.points, F = band.frames;
  if (size < 3)
    throw Error("A subband section is too short: the file is truncated or corrupt.");
  std::array<bool, 3> coded{};
  for (int c = 0; c < 3; ++c)
  {
    if (data[c] > 1)
      throw Error("A subband section has an invalid coordinate flag: the file is corrupt.");
    coded[c] = data[c] == 1;
  }
  int last = 2;
  while (last >= 0 && !coded[last])
    --last;
  ByteReader r(data + 3, size - 3, "subband section");
  std::array<std::size_t, 3> length{ 0, 0, 0 };
  for (int c = 0; c < last; ++c)
    if (coded[c])
      length[c] = static_cast<std::size_t>(r.varint());
  std::size_t at = 3 + r.position();
  if (last < 0 && size != 3)
    throw Error("A subband section holds bytes after its values: the file is corrupt.");
  for (int c = 0; c < 3; ++c)
  {
    if (!coded[c])
      continue;
    if (c == last)
      length[c] = size >= at ? size - at : 0;
    // Each group's class is one symbol, and a symbol costs at least
    // MinBitsPerSymbol: a short stream cannot hold a large band.
    const double symbols = static_cast<double>(F) * static_cast<double>((V + GroupSize - 1) / GroupSize);
    if (length[c] > size - std::min(size, at) || symbols * MinBitsPerSymbol > 8.0 * (static_cast<double>(length[c]) + 2))
      throw Error("A subband section is far too short for the values it should hold: the file is truncated or "
                  "corrupt.");
    at += length[c];
  }
  GroupedStreams out;
  out.coded = coded;
  out.length = length;
  at = 3 + r.position();
  for (int c = 0; c < 3; ++c)
  {
    out.offset[c] = at;
    at += coded[c] ? length[c] : 0;
  }
  return out;
}
} // namespace

void checkGroupedBandStream(const std::uint8_t* data, std::size_t size, const BandView& band)
{
  groupedStreams(data, size, band);
}

void decodeGroupedBand(
  const std::uint8_t* data, std::size_t size, const BandView& band, const CodingOrder& order, std::int32_t* q)
{
  const std::size_t V = band.points, F = band.frames, fs = 3 * V;
  if (order.size() != V)
    throw Error("The coding order does not match the band.");
  const GroupedStreams streams = groupedStreams(data, size, band);
  std::fill(q, q + band.size(), 0);
  std::vector<std::unique_ptr<CoordinateCoder<DecodeIo>>> coders(3);
  for (int c = 0; c < 3; ++c)
    if (streams.coded[c])
      coders[c] = std::make_unique<CoordinateCoder<DecodeIo>>(
        DecodeIo{ SymbolDecoder(data + streams.offset[c], streams.length[c]) }, V);
  // The frame being decoded and the one before, in the coding order
  // (planes, as the encoder's FramePredictions), and the residuals.
  std::vector<std::int32_t> cur(3 * V), prev(3 * V), res(3 * V);
  const std::size_t groups = (V + GroupSize - 1) / GroupSize;
  const auto check = [](std::int64_t value) {
    if (value > MaxQuantizedMagnitude || value < -MaxQuantizedMagnitude)
      throw Error("A coefficient stream holds an impossible value: the file is corrupt.");
    return static_cast<std::int32_t>(value);
  };
  for (std::size_t f = 0; f < F; ++f)
  {
    std::int32_t* out = q + f * fs;
    cur.swap(prev);
    std::uint8_t mode[3] = { NoPrediction, NoPrediction, NoPrediction };
    std::fill(res.begin(), res.end(), 0);
    for (int c = 0; c < 3; ++c)
      if (streams.coded[c])
        coders[c]->frame(f, mode[c], res.data() + c * V);
    if (mode[0] == NoPrediction && mode[1] == NoPrediction && mode[2] == NoPrediction)
    {
      // The indices are the residuals: only the nonzero groups to store.
      cur.swap(res);
      for (int c = 0; c < 3; ++c)
      {
        if (!streams.coded[c])
          continue;
        const std::uint8_t* cls = coders[c]->classes();
        const std::int32_t* r = cur.data() + c * V;
        for (std::size_t g = 0; g < groups; ++g)
          if (cls[g] != 0)
            for (std::size_t i = g * GroupSize; i < std::min(V, (g + 1) * GroupSize); ++i)
              out[3 * std::size_t(order.order[i]) + c] = check(r[i]);
      }
      continue;
    }
    const std::int32_t* before = f > 0 ? prev.data() : nullptr;
    for (std::size_t i = 0; i < V; ++i)
    {
      const PointSums sums = sumNeighbours(cur.data(), before, V, order, i);
      for (int c = 0; c < 3; ++c)
      {
        const std::int64_t p = mode[c] == prediction::Spatial ? spatialPrediction(sums, c)
          : mode[c] == prediction::Motion                     ? motionPrediction(sums, c, prev[c * V + i])
                                                              : 0;
        cur[c * V + i] = check(p + res[c * V + i]);
      }
    }
    for (std::size_t i = 0; i < V; ++i)
    {
      std::int32_t* at = out + 3 * std::size_t(order.order[i]);
      for (int c = 0; c < 3; ++c)
        at[c] = cur[c * V + i];
    }
  }
  for (int c = 0; c < 3; ++c)
    if (streams.coded[c] && (coders[c]->io().rc.overrun() || coders[c]->io().rc.damaged()))
      throw Error("A subband section ends before its values: the file is truncated or corrupt.");
}

} // namespace twc
