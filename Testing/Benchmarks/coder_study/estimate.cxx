// SPDX-License-Identifier: BSD-3-Clause
// Estimator of a grouped multi-symbol band coder against TWC's current band coder.
// Reads the dumps written by the instrumented twcBandCoder.cxx (TWC_DUMP_BANDS),
// one file per band (the last encodeBand call of each band), and prints CSV rows:
//   file,variant,bytes
// Build: g++ -O2 -std=c++17 -o estimate estimate.cxx
// Run:   ./estimate DIR/*.bin   (DIR: run.sh dumps into WORK/dump/<seq>_<rate>)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

// ---------------------------------------------------------------- the band dump
struct Band
{
  int F = 0, V = 0, coded[3] = { 0, 0, 0 }, bytes = 0, warm = 0, similar = 0;
  std::vector<int> modes, order, priorBegin, prior;
  std::vector<std::int32_t> sv; // symbols, [f][vertex][c] (0 where c is not coded)
  std::int32_t at(int f, int v, int c) const { return sv[(std::size_t(f) * V + v) * 3 + c]; }
};

static Band readBand(const char* path)
{
  std::FILE* fp = std::fopen(path, "rb");
  if (!fp)
  {
    std::perror(path);
    std::exit(1);
  }
  std::int32_t h[11];
  if (std::fread(h, 4, 11, fp) != 11 || h[0] != 0x54574344)
  {
    std::fprintf(stderr, "%s: not a dump\n", path);
    std::exit(1);
  }
  Band b;
  b.F = h[1];
  b.V = h[2];
  for (int c = 0; c < 3; ++c)
    b.coded[c] = h[3 + c];
  b.bytes = h[6];
  b.warm = h[7];
  b.similar = h[8];
  const int nprior = h[9], nsym = h[10];
  auto rd = [&](std::vector<int>& v, std::size_t n) {
    v.resize(n);
    if (std::fread(v.data(), 4, n, fp) != n)
    {
      std::fprintf(stderr, "%s: short\n", path);
      std::exit(1);
    }
  };
  std::vector<int> syms;
  rd(b.modes, 3 * std::size_t(b.F));
  rd(b.order, b.V);
  rd(b.priorBegin, b.V + 1);
  rd(b.prior, nprior);
  rd(syms, nsym);
  std::fclose(fp);
  b.sv.assign(std::size_t(b.F) * b.V * 3, 0);
  std::size_t n = 0;
  for (int f = 0; f < b.F; ++f)
    for (int i = 0; i < b.V; ++i)
      for (int c = 0; c < 3; ++c)
        if (b.coded[c])
          b.sv[(std::size_t(f) * b.V + b.order[i]) * 3 + c] = syms[n++];
  if (n != syms.size())
  {
    std::fprintf(stderr, "%s: symbol count mismatch\n", path);
    std::exit(1);
  }
  return b;
}

static inline std::uint32_t mag(std::int32_t s)
{
  return s < 0 ? std::uint32_t(-std::int64_t(s)) : std::uint32_t(s);
}
static inline int bitlen(std::uint32_t x)
{
  return x ? 32 - __builtin_clz(x) : 0;
}

// ---------------------------------------------------------------- replica of the current coder
// BitModel exactly as IO/Format/twcRangeCoder.h; cost = -log2 of the model probability.
struct BitModel
{
  static constexpr std::uint32_t One = 1u << 15;
  static constexpr std::uint8_t Settled = 255;
  std::uint16_t fast = One / 2, slow = One / 2;
  std::uint8_t seen = Settled;
  void warm() { seen = 0; }
  std::uint32_t p0() const { return (std::uint32_t(fast) + slow) >> 1; }
  void update(int bit)
  {
    if (seen != Settled)
    {
      const std::uint32_t ds = std::uint32_t(seen) + 2, df = ds < 16 ? ds : 16;
      if (bit)
      {
        fast = std::uint16_t(fast - fast / df);
        slow = std::uint16_t(slow - slow / ds);
      }
      else
      {
        fast = std::uint16_t(fast + (One - fast) / df);
        slow = std::uint16_t(slow + (One - slow) / ds);
      }
      seen = ds + 1 >= 128 ? Settled : std::uint8_t(seen + 1);
      return;
    }
    if (bit)
    {
      fast -= fast >> 4;
      slow -= slow >> 7;
    }
    else
    {
      fast += (One - fast) >> 4;
      slow += (One - slow) >> 7;
    }
  }
};

struct BitCost
{
  double bits = 0;
  int bit(BitModel& m, int b)
  {
    const double p0 = m.p0() / double(BitModel::One);
    bits -= std::log2(b ? 1 - p0 : p0);
    m.update(b);
    return b;
  }
  void direct() { bits += 1; }
};

static inline int activityClass(std::uint32_t a)
{
  static constexpr std::uint8_t T[41] = { 0, 1, 2, 3, 3, 4, 4, 4, 5, 5, 5, 5, 5, 6, 6, 6, 6, 6, 6, 6, 6,
    7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7 };
  return a <= 40 ? T[a] : 8;
}

struct CoordModels
{
  BitModel zero[9], sign[3], greater1[9], greater2[9], prefix[3][31], mantissaTop[32];
  void warm()
  {
    for (auto& m : zero) m.warm();
    for (auto& m : sign) m.warm();
    for (auto& m : greater1) m.warm();
    for (auto& m : greater2) m.warm();
    for (auto& g : prefix) for (auto& m : g) m.warm();
    for (auto& m : mantissaTop) m.warm();
  }
};

// Part costs of the current coder (bits): modes, zero flags, signs, >1/>2, the rest.
struct ReplicaCost
{
  double modes = 0, zero = 0, sign = 0, g12 = 0, eg = 0;
  double total() const { return modes + zero + sign + g12 + eg; }
};

// ablate: bit 0 drops the previous-frame term, bit 1 the neighbour term, bit 2
// the previous-coordinate term, bit 3 the sign context.
static ReplicaCost replica(const Band& b, int ablate)
{
  ReplicaCost r;
  CoordModels models[3];
  BitModel predicted[3], motion[3], closest[3], repeated[3];
  if (b.warm)
    for (int c = 0; c < 3; ++c)
    {
      models[c].warm();
      predicted[c].warm();
      motion[c].warm();
      closest[c].warm();
      repeated[c].warm();
    }
  BitCost bc;
  for (int f = 0; f < b.F; ++f)
  {
    double before = bc.bits;
    for (int c = 0; c < 3; ++c)
    {
      if (!b.coded[c])
        continue;
      const int mc = b.modes[3 * f + c];
      if (bc.bit(predicted[c], mc != 0))
      {
        if (f > 0 && bc.bit(motion[c], mc == 2 || mc == 3 || mc == 4))
        {
          if (b.similar && bc.bit(closest[c], mc == 3 || mc == 4))
            bc.bit(repeated[c], mc == 4);
        }
      }
    }
    r.modes += bc.bits - before;
    for (int i = 0; i < b.V; ++i)
    {
      const int v = b.order[i];
      for (int c = 0; c < 3; ++c)
      {
        if (!b.coded[c])
          continue;
        std::uint32_t nsum = 0, n = 0;
        for (int j = b.priorBegin[i]; j < b.priorBegin[i + 1]; ++j, ++n)
          nsum += std::min(mag(b.at(f, b.prior[j], c)), 64u);
        const std::uint32_t t = (f > 0 && !(ablate & 1)) ? std::min(mag(b.at(f - 1, v, c)), 64u) : 0;
        const std::uint32_t p = (n && !(ablate & 2)) ? (nsum + n / 2) / n : 0;
        const std::uint32_t o = (c > 0 && !(ablate & 4)) ? std::min(mag(b.at(f, v, c - 1)), 64u) : 0;
        const int cls = activityClass(2 * t + p + o);
        const std::int32_t sp = f > 0 ? b.at(f - 1, v, c) : 0;
        const int signCtx = (ablate & 8) || sp == 0 ? 0 : (sp > 0 ? 1 : 2);
        const std::int32_t s = b.at(f, v, c);
        CoordModels& m = models[c];
        double x = bc.bits;
        bc.bit(m.zero[cls], s != 0);
        r.zero += bc.bits - x;
        if (s == 0)
          continue;
        x = bc.bits;
        bc.bit(m.sign[signCtx], s < 0);
        r.sign += bc.bits - x;
        x = bc.bits;
        const std::uint32_t a = mag(s);
        if (bc.bit(m.greater1[cls], a > 1) && bc.bit(m.greater2[cls], a > 2))
        {
          r.g12 += bc.bits - x;
          x = bc.bits;
          const std::uint32_t r1 = a - 2;
          const int len = bitlen(r1);
          BitModel* pre = m.prefix[std::min(cls / 3, 2)];
          for (int d = 1; d <= len; ++d)
            bc.bit(pre[d - 1], d < len);
          for (int k = len - 2; k >= 0; --k)
          {
            if (k == len - 2)
              bc.bit(m.mantissaTop[len], int((r1 >> k) & 1u));
            else
              bc.direct();
          }
          r.eg += bc.bits - x;
        }
        else
          r.g12 += bc.bits - x;
      }
    }
  }
  return r;
}

// ---------------------------------------------------------------- multi-symbol models
// One model: the symbol counts (static) or the adaptive frequencies.
struct Model
{
  int n = 0;                           // alphabet size
  std::vector<std::uint64_t> count;    // static: occurrences
  std::vector<std::uint32_t> freq;     // adaptive: frequencies
  std::uint32_t total = 0;
  double adaptiveBits = 0;
  static std::uint32_t FastLimit; // the fast flavour halves above this (2^12; env TWC_EST_FAST_LIMIT)
  std::vector<std::uint32_t> freqF;
  std::uint32_t totalF = 0;
  double fastBits = 0;
  void init(int alphabet)
  {
    n = alphabet;
    count.assign(n, 0);
    freq.assign(n, 1);
    total = n;
    freqF.assign(n, 1);
    totalF = n;
  }
  void code(int s)
  {
    ++count[s];
    adaptiveBits -= std::log2(double(freq[s]) / total);
    freq[s] += 24;
    total += 24;
    if (total > 65536)
    {
      total = 0;
      for (auto& f : freq)
      {
        f = (f + 1) >> 1;
        total += f;
      }
    }
    fastBits -= std::log2(double(freqF[s]) / totalF);
    freqF[s] += 24;
    totalF += 24;
    if (totalF > FastLimit)
    {
      totalF = 0;
      for (auto& f : freqF)
      {
        f = (f + 1) >> 1;
        totalF += f;
      }
    }
  }
  bool used() const
  {
    for (auto x : count)
      if (x)
        return true;
    return false;
  }
};

std::uint32_t Model::FastLimit = 1u << 12;

// 12-bit quantized frequencies of a static model: every symbol seen gets >= 1,
// the total is 4096 exactly (the largest absorbs the rounding).
static std::vector<int> quantize12(const std::vector<std::uint64_t>& count)
{
  std::uint64_t tot = 0;
  for (auto x : count)
    tot += x;
  std::vector<int> q(count.size(), 0);
  if (!tot)
    return q;
  int sum = 0, big = 0;
  for (std::size_t s = 0; s < count.size(); ++s)
  {
    if (!count[s])
      continue;
    q[s] = std::max<int>(1, int(std::llround(double(count[s]) * 4096.0 / double(tot))));
    sum += q[s];
    if (count[s] > count[big])
      big = int(s);
  }
  q[big] += 4096 - sum;
  if (q[big] < 1) // (cannot happen with alphabets of at most 32)
  {
    std::fprintf(stderr, "quantize12 failed\n");
    std::exit(1);
  }
  return q;
}

struct StaticCost
{
  double bits = 0;      // payload with the 12-bit probabilities
  double ideal = 0;     // payload with the exact (unquantized) probabilities
  std::size_t nnz = 0;  // nonzero table entries
  double tableBits = 0; // the concrete table format (see below)
};

// Table format of one model family (one per band and coordinate):
//   a bitmap of the contexts used (1 bit per context); for each used context
//   a bitmap of the symbols present (1 bit per alphabet entry), then the
//   12-bit frequency of every present symbol but the last (implied: the sum
//   is 4096) in 1 byte if < 128 else 2 bytes (7 bits + a continuation bit).
static void staticCost(const std::vector<Model>& family, StaticCost& sc)
{
  sc.tableBits += family.size();
  for (const Model& m : family)
  {
    if (!m.used())
      continue;
    const std::vector<int> q = quantize12(m.count);
    std::uint64_t tot = 0;
    int present = 0;
    for (int s = 0; s < m.n; ++s)
      if (m.count[s])
      {
        tot += m.count[s];
        ++present;
      }
    sc.tableBits += m.n;
    int seen = 0;
    for (int s = 0; s < m.n; ++s)
    {
      if (!m.count[s])
        continue;
      ++sc.nnz;
      sc.bits -= double(m.count[s]) * std::log2(q[s] / 4096.0);
      sc.ideal -= double(m.count[s]) * std::log2(double(m.count[s]) / double(tot));
      if (++seen < present)
        sc.tableBits += q[s] < 128 ? 8 : 16;
    }
  }
}

// ---------------------------------------------------------------- the grouped coder
struct Config
{
  int G = 16;
  int classCtx = 0; // 0: (min(kf,3)|none) x (min(kg,3)|none); 1: (min(kf,7)|none) x (min(kg,7)|none);
                    // 2: as 0 x (min(kc,3)|none), kc = class of the same group, previous coordinate
  int magCtx = 0;   // 0: by k; 1: by k and whether the same vertex was zero in the previous frame;
                    // 2: by k and min(|same vertex, previous frame|, 3)
  int signCtx = 0;  // 0: raw bit; 1: a 2-symbol model by the sign of the same vertex in the previous frame (0/+/-);
                    // 2: by that and the sign of the vertex coded before in this frame (9 contexts);
                    // 3: by those and the sign of the previous coordinate of the same vertex (27)
  std::string name() const
  {
    char s[64];
    static const char* cn[] = { "c4x4", "c8x8", "c4x4x4" };
    static const char* mn[] = { "mk", "mkz", "mkp4" };
    static const char* sn[] = { "sraw", "sctx", "sctx9", "sctx27" };
    std::snprintf(s, sizeof s, "G%d_%s_%s_%s", G, cn[classCtx], mn[magCtx], sn[signCtx]);
    return s;
  }
};

constexpr int K = 15;       // class alphabet 0..15, 15 = escape (then 5 raw bits: the class)
constexpr int TopBits = 5;  // magnitude bits modelled; below them raw

struct GroupResult
{
  double adaptiveBits = 0, rawBits = 0;
  double aClass = 0, aMag = 0, aSign = 0, rawSign = 0, rawLow = 0; // adaptive breakdown
  double fastBits = 0, fClass = 0, fMag = 0, fSign = 0;
  StaticCost st;
  std::uint64_t groups = 0, zeroGroups = 0, coefs = 0, zeroCoefs = 0;
};

static inline int bucket(int k, int cap, bool none) { return none ? cap + 1 : std::min(k, cap); }

static void grouped(const Band& b, const Config& cfg, GroupResult& res)
{
  const int G = cfg.G, V = b.V, NG = (V + G - 1) / G;
  const int capf = cfg.classCtx == 1 ? 7 : 3, capg = capf, capc = 3;
  const int nf = capf + 2, ng = capg + 2, nc = cfg.classCtx == 2 ? capc + 2 : 1;
  std::vector<std::vector<int>> cls(3, std::vector<int>(std::size_t(b.F) * NG, 0));
  for (int c = 0; c < 3; ++c)
  {
    if (!b.coded[c])
      continue;
    for (int f = 0; f < b.F; ++f)
      for (int g = 0; g < NG; ++g)
      {
        std::uint32_t mx = 0;
        for (int i = g * G; i < std::min(V, (g + 1) * G); ++i)
          mx = std::max(mx, mag(b.at(f, b.order[i], c)));
        cls[c][std::size_t(f) * NG + g] = bitlen(mx);
      }
  }
  for (int c = 0; c < 3; ++c)
  {
    if (!b.coded[c])
      continue;
    std::vector<Model> classModels(nf * ng * nc), magModels(32 * 4), signModels(27);
    for (auto& m : classModels)
      m.init(K + 1);
    for (int k = 0; k < 32; ++k)
      for (int z = 0; z < 4; ++z)
        magModels[4 * k + z].init(k <= TopBits ? (1 << k) : (1 << TopBits));
    for (auto& m : signModels)
      m.init(2);
    const int cprev = c - 1 >= 0 && b.coded[c - 1] ? c - 1 : -1;
    for (int f = 0; f < b.F; ++f)
      for (int g = 0; g < NG; ++g)
      {
        const int k = cls[c][std::size_t(f) * NG + g];
        const int kf = f > 0 ? cls[c][std::size_t(f - 1) * NG + g] : 0;
        const int kg = g > 0 ? cls[c][std::size_t(f) * NG + g - 1] : 0;
        const int kc = cprev >= 0 ? cls[cprev][std::size_t(f) * NG + g] : 0;
        int ctx = bucket(kf, capf, f == 0) * ng + bucket(kg, capg, g == 0);
        if (nc > 1)
          ctx = ctx * nc + bucket(kc, capc, cprev < 0);
        classModels[ctx].code(std::min(k, K));
        if (k >= K)
        {
          res.rawBits += 5;
          res.rawLow += 5;
        }
        ++res.groups;
        const int n = std::min(V, (g + 1) * G) - g * G;
        res.coefs += n;
        if (k == 0)
        {
          ++res.zeroGroups;
          res.zeroCoefs += n;
          continue;
        }
        for (int i = g * G; i < g * G + n; ++i)
        {
          const int v = b.order[i];
          const std::int32_t s = b.at(f, v, c);
          const std::uint32_t a = mag(s);
          const std::int32_t sp = f > 0 ? b.at(f - 1, v, c) : 0;
          const int z = cfg.magCtx == 1 ? (f > 0 && sp == 0 ? 1 : 0)
            : cfg.magCtx == 2 ? (f > 0 ? int(std::min(mag(sp), 3u)) : 0)
                              : 0;
          Model& m = magModels[4 * std::min(k, 31) + z];
          if (k <= TopBits)
            m.code(int(a));
          else
          {
            m.code(int(a >> (k - TopBits)));
            res.rawBits += k - TopBits;
            res.rawLow += k - TopBits;
          }
          if (a)
          {
            if (cfg.signCtx == 0)
            {
              res.rawBits += 1;
              res.rawSign += 1;
            }
            else
            {
              auto sg = [](std::int32_t x) { return x == 0 ? 0 : (x > 0 ? 1 : 2); };
              int sctx = sg(sp);
              if (cfg.signCtx >= 2)
                sctx = 3 * sctx + (i > 0 ? sg(b.at(f, b.order[i - 1], c)) : 0);
              if (cfg.signCtx >= 3)
                sctx = 3 * sctx + (cprev >= 0 ? sg(b.at(f, v, cprev)) : 0);
              signModels[sctx].code(s < 0);
            }
          }
          else
            ++res.zeroCoefs;
        }
      }
    for (auto& m : classModels)
      res.aClass += m.adaptiveBits;
    for (auto& m : magModels)
      res.aMag += m.adaptiveBits;
    for (auto& m : signModels)
      res.aSign += m.adaptiveBits;
    res.adaptiveBits = res.aClass + res.aMag + res.aSign;
    for (auto& m : classModels)
      res.fClass += m.fastBits;
    for (auto& m : magModels)
      res.fMag += m.fastBits;
    for (auto& m : signModels)
      res.fSign += m.fastBits;
    res.fastBits = res.fClass + res.fMag + res.fSign;
    staticCost(classModels, res.st);
    staticCost(magModels, res.st);
    staticCost(signModels, res.st);
  }
}

int main(int argc, char** argv)
{
  if (const char* e = std::getenv("TWC_EST_FAST_LIMIT"))
    Model::FastLimit = std::uint32_t(std::atoi(e));
  const char* only = std::getenv("TWC_EST_ONLY"); // a variant name: only that one
  std::vector<Config> configs;
  for (int G : { 8, 16, 32 })
    for (int cc = 0; cc < 3; ++cc)
      for (int mc = 0; mc < 3; ++mc)
        for (int sc = 0; sc < 4; ++sc)
          if (!only || Config{ G, cc, mc, sc }.name() == only)
            configs.push_back(Config{ G, cc, mc, sc });
  // per file accumulators: variant -> bytes
  std::map<std::string, double> acc;
  std::vector<std::string> names;
  auto add = [&](const std::string& n, double v) {
    if (!acc.count(n))
      names.push_back(n);
    acc[n] += v;
  };
  for (int a = 1; a < argc; ++a)
  {
    const Band b = readBand(argv[a]);
    int ncoded = b.coded[0] + b.coded[1] + b.coded[2];
    add("actual", b.bytes);
    add("bands", 1);
    add("coefs_coded", double(b.F) * b.V * ncoded);
    const ReplicaCost r = replica(b, 0);
    // the current coder: 3 flag bytes + the range coder's 5 flush bytes + the bits
    add("replica", 3 + 5 + r.total() / 8);
    add("replica_modes", r.modes / 8);
    add("replica_zero", r.zero / 8);
    add("replica_sign", r.sign / 8);
    add("replica_g12", r.g12 / 8);
    add("replica_eg", r.eg / 8);
    static const char* abl[] = { "", "replica_noPrevFrame", "replica_noNeighbours", "", "replica_noPrevCoord",
      "", "replica_prevFrameOnly", "" };
    for (int ab : { 1, 2, 4, 6 })
      add(abl[ab], 3 + 5 + replica(b, ab).total() / 8);
    add("replica_noSignCtx", 3 + 5 + replica(b, 8).total() / 8);
    // overhead every grouped variant keeps: 3 flag bytes, the predictor modes
    // (as the current coder codes them), 4 flush bytes for the entropy coder.
    const double overhead = 3 + r.modes / 8 + 4;
    for (const Config& cfg : configs)
    {
      GroupResult g;
      grouped(b, cfg, g);
      const std::string n = cfg.name();
      add("A_" + n, overhead + (g.adaptiveBits + g.rawBits) / 8);
      add("AF_" + n, overhead + (g.fastBits + g.rawBits) / 8);
      add("AFclass_" + n, g.fClass / 8);
      add("AFmag_" + n, g.fMag / 8);
      add("AFsign_" + n, (g.fSign + g.rawSign) / 8);
      add("S15_" + n, overhead + (g.st.bits + g.rawBits) / 8 + 1.5 * g.st.nnz);
      add("Stab_" + n, overhead + (g.st.bits + g.rawBits + g.st.tableBits) / 8);
      add("Sideal_" + n, overhead + (g.st.ideal + g.rawBits) / 8);
      add("tab_" + n, g.st.tableBits / 8);
      add("Aclass_" + n, g.aClass / 8);
      add("Amag_" + n, g.aMag / 8);
      add("Asign_" + n, (g.aSign + g.rawSign) / 8);
      add("rawlow_" + n, g.rawLow / 8);
      if (cfg.classCtx == 0 && cfg.magCtx == 0 && cfg.signCtx == 0)
      {
        add("groups_G" + std::to_string(cfg.G), g.groups);
        add("zeroGroups_G" + std::to_string(cfg.G), g.zeroGroups);
        if (cfg.G == 16)
          add("zeroCoefs", g.zeroCoefs);
      }
    }
  }
  for (const auto& n : names)
    std::printf("%s,%.1f\n", n.c_str(), acc[n]);
  return 0;
}
