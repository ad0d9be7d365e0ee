// SPDX-License-Identifier: BSD-3-Clause
// twc_peers INPUT [--rate BPVF] [--repeat N] [--csv] [--sweep] [--check]:
// TWC beside three peers on one sequence, in one process, one thread, at equal
// KG error: memcpy (the baseline), TWC at --rate, zfp in fixed-accuracy mode,
// meshoptimizer's vertex and index codecs, and Draco per frame. For each it
// prints bpvf (every output byte, connectivity included), KG error, max error,
// encode and decode MB/s of raw float32 input (V T 12 bytes; median of
// --repeat runs) and peak memory (docs/BENCHMARKS.md says how each is coded).
//
// --sweep runs the whole comparison at TWC rates 1, 2, 4 and 8 (the RD plots);
// --check exits 1 unless every row has finite figures (the smoke test).
#include "twcCodec.h"
#include "twcMetrics.h"
#include "twcVTKSequence.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <meshoptimizer.h>
#include <zfp.h>

#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

/// One codec's figures.
struct Row
{
  char codec[32] = {};
  char parameter[96] = {};
  double bytes = 0;
  double bpvf = 0;
  double kg = 0;
  double maxError = 0;
  double encodeMBs = 0;
  double decodeMBs = 0;
  double peakMB = 0;
};

/// Median of `repeat` timed runs of f, in seconds: robust to the other load
/// on a shared machine, where the best run would flatter and the mean punish.
double median(int repeat, const std::function<void()>& f)
{
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i)
  {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

/// A field of /proc/self/status in MB (VmRSS, VmHWM), -1 if unreadable.
double procStatusMB(const char* key)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':')
      return std::atof(line.c_str() + n + 1) / 1024.0;
  return -1;
}

/// Runs `measure` in a forked child and returns its row, with the child's
/// peak resident memory above its resident memory at the start: the peak is
/// reset through /proc/self/clear_refs (5 resets VmHWM), since getrusage's
/// ru_maxrss only grows and would carry the parent's and earlier codecs' peak.
Row inChild(const std::function<Row()>& measure)
{
  int fd[2];
  if (pipe(fd) != 0)
    throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0)
    throw std::runtime_error("fork failed");
  if (pid == 0)
  {
    close(fd[0]);
    Row r;
    try
    {
      malloc_trim(0); // give back what the parent freed, so growth is growth
      {
        std::ofstream clear("/proc/self/clear_refs");
        clear << "5";
      }
      const double rss0 = procStatusMB("VmRSS");
      r = measure();
      const double hwm = procStatusMB("VmHWM");
      r.peakMB = rss0 >= 0 && hwm >= 0 ? hwm - rss0 : std::nan("");
    }
    catch (const std::exception& ex)
    {
      std::fprintf(stderr, "twc_peers: %s\n", ex.what());
      _exit(1);
    }
    const ssize_t w = write(fd[1], &r, sizeof r);
    _exit(w == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  close(fd[1]);
  Row r;
  const ssize_t got = read(fd[0], &r, sizeof r);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != static_cast<ssize_t>(sizeof r) || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("a measurement child failed");
  return r;
}

/// The input and what every codec shares.
struct Bench
{
  twc::Sequence seq;
  std::vector<float> xyz;            ///< (T, V, 3) float32
  std::vector<std::uint32_t> tris;   ///< the cells as triangles (polygons fanned)
  std::vector<unsigned char> indexCode; ///< meshopt_encodeIndexBuffer of tris, once
  double rawMB = 0;
  int repeat = 3;

  double bpvf(double bytes) const
  {
    return twc::bitsPerVertexPerFrame(static_cast<std::size_t>(bytes), seq.numPoints, seq.numFrames);
  }
  /// KG and max error of a decoded (T, V, 3) float32 buffer.
  twc::ErrorStats errors(const std::vector<float>& decoded) const
  {
    twc::Sequence d;
    d.kind = seq.kind;
    d.scalar = twc::ScalarKind::Float32;
    d.numPoints = seq.numPoints;
    d.numFrames = seq.numFrames;
    d.times = seq.times;
    d.points32 = decoded;
    return twc::compareSequences(seq, d);
  }
};

// ---------------------------------------------------------------- zfp

/// zfp in fixed-accuracy mode on the (T, V, 3) array as a 3-D field (x: the
/// 3 coordinates, y: the V points, z: the T frames). zfp rounds its
/// tolerance down to a power of two, which would leave KG errors a factor of
/// about 2 apart; to reach any tolerance tau the field is scaled by
/// c = 2^k / tau (in [1/2, 1]) and coded with tolerance 2^k, then divided by
/// c: the same coder, a continuous knob. The scaling is in the timings.
struct ZfpCodec
{
  const Bench& b;
  double tau;
  std::vector<unsigned char> buffer;
  std::size_t size = 0;
  std::vector<float> scaled;

  int exponent() const { return static_cast<int>(std::floor(std::log2(tau))); }
  double scale() const { return std::ldexp(1.0, exponent()) / tau; }

  void encode()
  {
    const float c = static_cast<float>(scale());
    scaled.resize(b.xyz.size());
    for (std::size_t i = 0; i < scaled.size(); ++i)
      scaled[i] = b.xyz[i] * c;
    zfp_field* field = zfp_field_3d(scaled.data(), zfp_type_float, 3, b.seq.numPoints, b.seq.numFrames);
    zfp_stream* zfp = zfp_stream_open(nullptr);
    zfp_stream_set_accuracy(zfp, std::ldexp(1.0, exponent()));
    buffer.resize(zfp_stream_maximum_size(zfp, field));
    bitstream* stream = stream_open(buffer.data(), buffer.size());
    zfp_stream_set_bit_stream(zfp, stream);
    zfp_stream_rewind(zfp);
    zfp_write_header(zfp, field, ZFP_HEADER_FULL);
    size = zfp_compress(zfp, field);
    zfp_field_free(field);
    zfp_stream_close(zfp);
    stream_close(stream);
    if (!size)
      throw std::runtime_error("zfp_compress failed");
  }
  std::vector<float> decode() const
  {
    std::vector<float> out(b.xyz.size());
    zfp_field* field = zfp_field_alloc();
    zfp_stream* zfp = zfp_stream_open(nullptr);
    bitstream* stream = stream_open(const_cast<unsigned char*>(buffer.data()), size);
    zfp_stream_set_bit_stream(zfp, stream);
    zfp_stream_rewind(zfp);
    if (!zfp_read_header(zfp, field, ZFP_HEADER_FULL))
      throw std::runtime_error("zfp_read_header failed");
    zfp_field_set_pointer(field, out.data());
    if (!zfp_decompress(zfp, field))
      throw std::runtime_error("zfp_decompress failed");
    zfp_field_free(field);
    zfp_stream_close(zfp);
    stream_close(stream);
    const float inv = static_cast<float>(1.0 / scale());
    for (float& v : out)
      v *= inv;
    return out;
  }
  /// zfp codes no connectivity: meshoptimizer's index code of it is counted.
  double bytes() const { return static_cast<double>(size + b.indexCode.size()); }
};

// ---------------------------------------------------------- meshoptimizer

/// meshoptimizer's vertex codec, frames coded independently: each frame's
/// coordinates on one uniform grid of step `step` over the bounding box of
/// all frames, as 16-bit integers (x, y, z and a zero pad: the codec wants a
/// vertex size that is a multiple of 4); the grid's origin and step are 16
/// bytes of header. Points and triangles stay in file order, as TWC keeps
/// them (meshopt_optimizeVertexFetch would renumber them).
struct MeshoptCodec
{
  const Bench& b;
  double step;
  std::array<float, 3> origin{};
  std::vector<std::vector<unsigned char>> frames;
  std::vector<std::uint16_t> q;

  void encode()
  {
    const std::size_t V = b.seq.numPoints, T = b.seq.numFrames;
    origin = { b.xyz[0], b.xyz[1], b.xyz[2] };
    for (std::size_t i = 0; i < b.xyz.size(); ++i)
      origin[i % 3] = std::min(origin[i % 3], b.xyz[i]);
    const double inv = 1.0 / step;
    q.assign(4 * V, 0);
    frames.resize(T);
    for (std::size_t t = 0; t < T; ++t)
    {
      const float* p = b.xyz.data() + 3 * V * t;
      for (std::size_t v = 0; v < V; ++v)
        for (int c = 0; c < 3; ++c)
        {
          const double k = std::nearbyint((p[3 * v + c] - origin[c]) * inv);
          q[4 * v + c] = static_cast<std::uint16_t>(std::min(65535.0, std::max(0.0, k)));
        }
      std::vector<unsigned char>& out = frames[t];
      out.resize(meshopt_encodeVertexBufferBound(V, 8));
      out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), q.data(), V, 8));
    }
  }
  std::vector<float> decode() const
  {
    const std::size_t V = b.seq.numPoints, T = b.seq.numFrames;
    std::vector<float> out(3 * V * T);
    std::vector<std::uint16_t> d(4 * V);
    for (std::size_t t = 0; t < T; ++t)
    {
      if (meshopt_decodeVertexBuffer(d.data(), V, 8, frames[t].data(), frames[t].size()) != 0)
        throw std::runtime_error("meshopt_decodeVertexBuffer failed");
      float* p = out.data() + 3 * V * t;
      for (std::size_t v = 0; v < V; ++v)
        for (int c = 0; c < 3; ++c)
          p[3 * v + c] = static_cast<float>(origin[c] + step * d[4 * v + c]);
    }
    // The connectivity is decoded too: the decoder's work includes it.
    std::vector<std::uint32_t> tris(b.tris.size());
    if (meshopt_decodeIndexBuffer(tris.data(), tris.size(), 4, b.indexCode.data(), b.indexCode.size()) != 0)
      throw std::runtime_error("meshopt_decodeIndexBuffer failed");
    return out;
  }
  double bytes() const
  {
    double n = 16 + static_cast<double>(b.indexCode.size());
    for (const auto& f : frames)
      n += static_cast<double>(f.size());
    return n;
  }
};

// ------------------------------------------------------------------ Draco

/// Draco per frame: one draco::Mesh built once with the triangles, its
/// positions replaced each frame (in the timing), coded with the default
/// encoder (edgebreaker, speed 5) and `bits` quantization bits on the
/// positions; every frame's buffer carries the connectivity, as Draco must.
/// Edgebreaker renumbers the points; the permutation, which depends on the
/// connectivity only, is read once from a probe encoding whose positions
/// are the point ids (outside the timings and the bytes).
struct DracoCodec
{
  const Bench& b;
  int bits;
  draco::Mesh mesh;
  int position = -1;
  std::vector<std::vector<char>> frames; ///< each frame's Draco bytes, exactly
  std::vector<std::int64_t> original; ///< decoded point -> original point

  explicit DracoCodec(const Bench& bench, int quantizationBits)
    : b(bench)
    , bits(quantizationBits)
  {
    const std::size_t V = b.seq.numPoints;
    mesh.set_num_points(static_cast<std::uint32_t>(V));
    for (std::size_t f = 0; f < b.tris.size(); f += 3)
      mesh.AddFace({ draco::PointIndex(b.tris[f]), draco::PointIndex(b.tris[f + 1]),
        draco::PointIndex(b.tris[f + 2]) });
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
      sizeof(float) * 3, 0);
    position = mesh.AddAttribute(ga, true, static_cast<std::uint32_t>(V));
    setFrame(0);
    findPermutation();
  }
  void setFrame(std::size_t t)
  {
    const float* p = b.xyz.data() + 3 * b.seq.numPoints * t;
    draco::PointAttribute* pa = mesh.attribute(position);
    for (std::size_t v = 0; v < b.seq.numPoints; ++v)
      pa->SetAttributeValue(draco::AttributeValueIndex(static_cast<std::uint32_t>(v)), p + 3 * v);
  }
  void findPermutation()
  {
    // A probe of the same connectivity whose positions are the point ids,
    // (id, 0, 0), quantized finely enough to read them back. (A point-id
    // attribute added to the real mesh changes edgebreaker's order: measured.)
    draco::Mesh probe;
    probe.Copy(mesh);
    draco::PointAttribute* pa = probe.attribute(position);
    for (std::uint32_t v = 0; v < b.seq.numPoints; ++v)
    {
      const float p[3] = { static_cast<float>(v), 0.0f, 0.0f };
      pa->SetAttributeValue(draco::AttributeValueIndex(v), p);
    }
    draco::Encoder enc;
    // Bits enough to tell the ids apart, no more: the entropy coder's tables
    // grow with the bits (30 bits measured 450 MB).
    int probeBits = 2;
    while ((std::size_t(1) << probeBits) < 4 * b.seq.numPoints)
      ++probeBits;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, probeBits);
    draco::EncoderBuffer buf;
    if (!enc.EncodeMeshToBuffer(probe, &buf).ok())
      throw std::runtime_error("Draco could not encode the mesh");
    draco::DecoderBuffer in;
    in.Init(buf.data(), buf.size());
    draco::Decoder dec;
    auto decoded = dec.DecodeMeshFromBuffer(&in);
    if (!decoded.ok())
      throw std::runtime_error("Draco could not decode its mesh");
    const std::unique_ptr<draco::Mesh> m = std::move(decoded).value();
    const draco::PointAttribute* ids = m->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    original.assign(m->num_points(), -1);
    for (std::uint32_t i = 0; i < m->num_points(); ++i)
    {
      float p[3];
      ids->GetMappedValue(draco::PointIndex(i), p);
      const long v = std::lround(p[0]);
      if (v < 0 || v >= static_cast<long>(b.seq.numPoints))
        throw std::runtime_error("Draco's point order could not be read back");
      original[i] = v;
    }
  }
  void encode()
  {
    frames.resize(b.seq.numFrames);
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
    // One scratch buffer, its bytes copied out: an EncoderBuffer keeps
    // megabytes of capacity, which kept per frame measured 3.8 MB a frame.
    draco::EncoderBuffer buf;
    for (std::size_t t = 0; t < b.seq.numFrames; ++t)
    {
      setFrame(t);
      buf.Clear();
      if (!enc.EncodeMeshToBuffer(mesh, &buf).ok())
        throw std::runtime_error("Draco could not encode a frame");
      frames[t].assign(buf.data(), buf.data() + buf.size());
    }
  }
  std::vector<float> decode() const
  {
    const std::size_t V = b.seq.numPoints;
    // A point Draco dropped (unreferenced) keeps NaN: the error shows it.
    std::vector<float> out(3 * V * b.seq.numFrames, std::numeric_limits<float>::quiet_NaN());
    draco::Decoder dec;
    for (std::size_t t = 0; t < b.seq.numFrames; ++t)
    {
      draco::DecoderBuffer in;
      in.Init(frames[t].data(), frames[t].size());
      auto decoded = dec.DecodeMeshFromBuffer(&in);
      if (!decoded.ok())
        throw std::runtime_error("Draco could not decode a frame");
      const std::unique_ptr<draco::Mesh> m = std::move(decoded).value();
      const draco::PointAttribute* pa = m->GetNamedAttribute(draco::GeometryAttribute::POSITION);
      float* p = out.data() + 3 * V * t;
      const std::size_t n = std::min<std::size_t>(m->num_points(), original.size());
      for (std::uint32_t i = 0; i < n; ++i)
        pa->GetMappedValue(draco::PointIndex(i), p + 3 * original[i]);
    }
    return out;
  }
  double bytes() const
  {
    double n = 0;
    for (const auto& f : frames)
      n += static_cast<double>(f.size());
    return n;
  }
};

/// Times a codec (encode(), decode(), bytes()) in a child and fills its row.
template <class Codec>
Row measure(const Bench& b, const char* name, const std::string& parameter,
  const std::function<Codec()>& make)
{
  return inChild([&] {
    Codec codec = make();
    const double te = median(b.repeat, [&] { codec.encode(); });
    std::vector<float> decoded;
    const double td = median(b.repeat, [&] { decoded = codec.decode(); });
    const twc::ErrorStats e = b.errors(decoded);
    Row r;
    std::snprintf(r.codec, sizeof r.codec, "%s", name);
    std::snprintf(r.parameter, sizeof r.parameter, "%s", parameter.c_str());
    r.bytes = codec.bytes();
    r.bpvf = b.bpvf(r.bytes);
    r.kg = e.kgError;
    r.maxError = e.maxError;
    r.encodeMBs = b.rawMB / te;
    r.decodeMBs = b.rawMB / td;
    return r;
  });
}

/// KG error of a codec at parameter x, coded and decoded once.
template <class Codec>
double kgAt(const Bench& b, Codec codec)
{
  codec.encode();
  return b.errors(codec.decode()).kgError;
}

/// The x in [lo, hi] (KG increasing with x) whose KG error is within 2 % of
/// target, by bisection on log x; the closest probe when none is.
double bisect(double target, double lo, double hi, const std::function<double(double)>& kg)
{
  double best = hi, bestGap = 1e300;
  for (int i = 0; i < 40; ++i)
  {
    const double x = std::sqrt(lo * hi);
    const double e = kg(x);
    const double gap = std::fabs(std::log(e / target));
    if (gap < bestGap)
    {
      best = x;
      bestGap = gap;
    }
    if (std::fabs(e / target - 1) < 0.02)
      break;
    (e < target ? lo : hi) = x;
  }
  return best;
}

std::string format(const char* fmt, double v)
{
  char s[64];
  std::snprintf(s, sizeof s, fmt, v);
  return s;
}

/// Every row of one comparison at TWC rate `rate`.
std::vector<Row> compare(const Bench& b, double rate)
{
  std::vector<Row> rows;

  // TWC: the rate search is part of its encoding, as in `twc encode`.
  twc::EncoderOptions opt;
  opt.rate = rate;
  struct TwcCodec
  {
    const Bench& b;
    twc::EncoderOptions opt;
    twc::EncodeResult enc;
    void encode() { enc = twc::encode(b.seq, opt); }
    std::vector<float> decode() const
    {
      const twc::DecodeResult dec = twc::decode(enc.bytes.data(), enc.bytes.size());
      std::vector<float> out(dec.sequence.numValues());
      for (std::size_t i = 0; i < out.size(); ++i)
        out[i] = dec.sequence.scalar == twc::ScalarKind::Float32
          ? dec.sequence.points32[i] : static_cast<float>(dec.sequence.points64[i]);
      return out;
    }
    double bytes() const { return static_cast<double>(enc.bytes.size()); }
  };
  rows.push_back(measure<TwcCodec>(b, "twc", format("rate %.2f", rate), [&] { return TwcCodec{ b, opt, {} }; }));
  const double target = rows.back().kg;

  // The bounding box sets the search ranges.
  float lo[3], hi[3];
  for (int c = 0; c < 3; ++c)
    lo[c] = hi[c] = b.xyz[c];
  for (std::size_t i = 0; i < b.xyz.size(); ++i)
  {
    lo[i % 3] = std::min(lo[i % 3], b.xyz[i]);
    hi[i % 3] = std::max(hi[i % 3], b.xyz[i]);
  }
  const double extent = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-30f });

  const double tau = bisect(target, extent * 1e-9, extent, [&](double x) {
    return kgAt(b, ZfpCodec{ b, x, {}, 0, {} });
  });
  rows.push_back(measure<ZfpCodec>(b, "zfp", format("tolerance %.4g", tau), [&] {
    return ZfpCodec{ b, tau, {}, 0, {} };
  }));

  // The finest grid 16 bits hold; coarser when that matches TWC's error.
  const double step16 = extent / 65535.0;
  double step = step16;
  if (kgAt(b, MeshoptCodec{ b, step16, {}, {}, {} }) < target)
    step = bisect(target, step16, extent, [&](double x) {
      return kgAt(b, MeshoptCodec{ b, x, {}, {}, {} });
    });
  // (16-bit floor: TWC's error is below what the finest 16-bit grid reaches)
  const std::string meshoptParameter =
    format("step %.4g", step) + (step == step16 ? " (16-bit floor)" : "");
  rows.push_back(measure<MeshoptCodec>(b, "meshopt", meshoptParameter, [&] {
    return MeshoptCodec{ b, step, {}, {}, {} };
  }));

  // Draco's bits are integers: the count whose KG error is closest in ratio.
  int bits = 4;
  double bestGap = 1e300;
  for (int q = 4; q <= 24; ++q)
  {
    const double e = kgAt(b, DracoCodec(b, q));
    const double gap = std::fabs(std::log(e / target));
    if (gap < bestGap)
    {
      bits = q;
      bestGap = gap;
    }
    if (e < target)
      break;
  }
  rows.push_back(measure<DracoCodec>(b, "draco", "bits " + std::to_string(bits), [&] {
    return DracoCodec(b, bits);
  }));
  return rows;
}
} // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr,
      "usage: twc_peers INPUT [--rate BPVF] [--repeat N] [--csv] [--sweep] [--check]\n");
    return 2;
  }
  double rate = 2;
  bool csv = false, sweep = false, check = false;
  Bench b;
  for (int i = 2; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--rate") && i + 1 < argc)
      rate = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      b.repeat = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--csv"))
      csv = true;
    else if (!std::strcmp(argv[i], "--sweep"))
      sweep = true;
    else if (!std::strcmp(argv[i], "--check"))
      check = true;
    else
    {
      std::fprintf(stderr, "twc_peers: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  try
  {
    b.seq = twc::readSequence(argv[1]);
    // Geometry and connectivity only: the peers carry no data arrays.
    b.seq.keepArrays(twc::ArraySelection::None);
    const std::size_t V = b.seq.numPoints, T = b.seq.numFrames;
    b.rawMB = 12.0 * V * T / 1e6;
    b.xyz.resize(b.seq.numValues());
    for (std::size_t i = 0; i < b.xyz.size(); ++i)
      b.xyz[i] = b.seq.scalar == twc::ScalarKind::Float32 ? b.seq.points32[i]
                                                           : static_cast<float>(b.seq.points64[i]);
    const twc::CellArray& cells = b.seq.cells;
    for (std::size_t c = 0; c < cells.numCells(); ++c)
    {
      const std::int64_t o = cells.offsets[c], n = cells.offsets[c + 1] - o;
      const int type = cells.types[c];
      if (type != 5 && type != 7 && type != 9) // triangle, polygon, quad
        throw std::runtime_error("the peers code surface meshes (triangles, quads, polygons) only");
      for (std::int64_t k = 1; k + 1 < n; ++k) // a fan: triangles stay triangles
        for (std::int64_t j : { std::int64_t(0), k, k + 1 })
          b.tris.push_back(static_cast<std::uint32_t>(cells.connectivity[o + j]));
    }
    if (b.tris.empty())
      throw std::runtime_error("the sequence has no surface cells");
    b.indexCode.resize(meshopt_encodeIndexBufferBound(b.tris.size(), V));
    b.indexCode.resize(meshopt_encodeIndexBuffer(b.indexCode.data(), b.indexCode.size(),
      b.tris.data(), b.tris.size()));

    std::vector<Row> rows;
    Row copy;
    std::snprintf(copy.codec, sizeof copy.codec, "memcpy");
    {
      std::vector<float> dst(b.xyz.size());
      const double t = median(b.repeat, [&] { std::memcpy(dst.data(), b.xyz.data(), 4 * dst.size()); });
      copy.bytes = 4.0 * b.xyz.size();
      copy.bpvf = 32 * 3;
      copy.encodeMBs = copy.decodeMBs = b.rawMB / t;
    }
    std::vector<double> rates = sweep ? std::vector<double>{ 1, 2, 4, 8 } : std::vector<double>{ rate };
    std::vector<double> rowRate;
    rows.push_back(copy);
    rowRate.push_back(0);
    for (double r : rates)
      for (const Row& row : compare(b, r))
      {
        rows.push_back(row);
        rowRate.push_back(r);
      }

    const char* name = std::strrchr(argv[1], '/') ? std::strrchr(argv[1], '/') + 1 : argv[1];
    if (csv)
    {
      std::printf("sequence,V,T,twc_rate,codec,parameter,bytes,bpvf,kg_percent,max_error,"
                  "encode_MBps,decode_MBps,peak_MB\n");
      for (std::size_t i = 0; i < rows.size(); ++i)
      {
        const Row& r = rows[i];
        std::printf("%s,%zu,%zu,%g,%s,%s,%.0f,%.5f,%.6g,%.6g,%.2f,%.2f,%.2f\n", name, V, T,
          rowRate[i], r.codec, r.parameter, r.bytes, r.bpvf, r.kg, r.maxError, r.encodeMBs,
          r.decodeMBs, r.peakMB);
      }
    }
    else
    {
      std::printf("%s: V=%zu T=%zu, %.2f MB raw float32, %zu triangles, one thread\n", argv[1], V, T,
        b.rawMB, b.tris.size() / 3);
      std::printf("%-8s %-20s %10s %10s %12s %10s %10s %9s\n", "codec", "parameter", "bpvf", "KG %",
        "max error", "enc MB/s", "dec MB/s", "peak MB");
      for (const Row& r : rows)
        std::printf("%-8s %-20s %10.4f %10.5f %12.4g %10.1f %10.1f %9.1f\n", r.codec, r.parameter,
          r.bpvf, r.kg, r.maxError, r.encodeMBs, r.decodeMBs, r.peakMB);
    }
    if (check)
      for (const Row& r : rows)
        if (!std::isfinite(r.bpvf) || !std::isfinite(r.kg) || !std::isfinite(r.maxError) ||
          !std::isfinite(r.encodeMBs) || !std::isfinite(r.decodeMBs) || r.bytes <= 0 ||
          (std::strcmp(r.codec, "memcpy") && (!std::isfinite(r.peakMB) || r.kg <= 0)))
        {
          std::fprintf(stderr, "twc_peers: the %s row has a figure that is not finite\n", r.codec);
          return 1;
        }
  }
  catch (const std::exception& ex)
  {
    std::fprintf(stderr, "twc_peers: %s\n", ex.what());
    return 1;
  }
  return 0;
}
