// SPDX-License-Identifier: BSD-3-Clause
#include "twcStreamEncoder.h"

#include "twcArrayCoder.h"
#include "twcBlocks.h"
#include "twcByteIO.h"
#include "twcCodingOrder.h"
#include "twcConnectivityCoder.h"
#include "twcContainer.h"
#include "twcFormat.h"
#include "twcHeader.h"
#include "twcInputCheck.h"
#include "twcMemory.h"
#include "twcMetrics.h"
#include "twcOutput.h"
#include "twcRateControl.h"
#include "twcSegment.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "twcFieldCoder.h"

namespace twc
{

namespace
{

/// What both passes derive from the layout: the cells as coded, the coding
/// order, the segment length and levels, and the frames waiting for their
/// segment to fill.
struct Stream
{
  EncoderOptions Opt;
  Sequence Layout;  ///< cells as the decoder will have them; static arrays
  Sequence Pending; ///< the frames of the segment being filled
  std::vector<std::uint8_t> Conn;
  std::vector<std::int64_t> PointOrder; ///< renumbered: new i is old PointOrder[i]
  CodingOrder Mesh;
  bool PaperCoding = false;
  std::size_t SegmentFrames = 0;
  int Levels = -1; ///< fixed at the first segment (auto levels: chosen on it)
  std::size_t Frames = 0;
  std::size_t Handed = 0; ///< frames already in coded (or modelled) segments
  std::vector<double> Times;
  std::vector<std::size_t> Varying; ///< indices in Layout.arrays of the time-varying arrays
  std::vector<bool> Lossy;          ///< of each time-varying array: coded within a bound
  FieldOrderSet PointFields, CellFields; ///< the coding orders of lossy arrays
  std::vector<ArrayReport> Reports;     ///< of each time-varying array, summed over segments

  Stream(const Sequence& layout, const EncoderOptions& opt)
    : Opt(opt)
  {
    Layout.kind = layout.kind;
    Layout.scalar = layout.scalar;
    Layout.numPoints = layout.numPoints;
    Layout.cells = layout.cells;
    Layout.arrays = layout.arrays;
    Layout.blocks = layout.blocks;
    if (Layout.numPoints == 0)
      throw Error("The sequence has no points: there is nothing to encode.");
    Layout.cells.validate(Layout.numPoints);
    if (!Layout.blocks.empty())
    {
      validateBlocks(Layout.blocks, Layout.numPoints, Layout.cells);
      if (opt.renumberPoints)
        throw Error("The input has " + std::to_string(Layout.blocks.size()) +
          " blocks, whose points would be mixed by renumbering: leave out --renumber (or apply "
          "Merge Blocks first).");
    }
    if (!(opt.rounding > 0 && opt.rounding <= 0.5))
      throw Error("The quantizer rounding must lie in (0, 1/2].");
    if (opt.control == RateControl::Step && !(std::isfinite(opt.step) && opt.step > 0))
      throw Error("The quantization step must be a positive number.");
    if (opt.control == RateControl::Rate && !(std::isfinite(opt.rate) && opt.rate > 0))
      throw Error("The target rate must be a positive number of bits per vertex per frame.");
    if (opt.control == RateControl::KGError && !(opt.kgError > 0))
      throw Error("The KG error target must be a positive percentage.");
    if (opt.control == RateControl::MaxError && !(opt.maxError > 0))
      throw Error("The maximum error must be a positive distance.");
    SegmentFrames = opt.segmentFrames;
    const bool cellArrays = std::any_of(Layout.arrays.begin(), Layout.arrays.end(),
      [](const DataArray& a) { return a.association == DataArray::Association::Cell; });
    const ConnectivityChoice choice = encodeConnectivity(Layout.cells, Layout.numPoints, Conn,
      nullptr, opt.renumberPoints, opt.renumberPoints && !cellArrays);
    std::vector<std::int64_t> traversal = choice.traversal;
    if (choice.renumbered)
    {
      PointOrder = choice.traversal;
      Layout = renumberedSequence(Layout, PointOrder,
        decodeConnectivity(Conn.data(), Conn.size(), Layout.numPoints, nullptr, nullptr, NoMemoryLimit));
      traversal.resize(Layout.numPoints);
      std::iota(traversal.begin(), traversal.end(), 0);
    }
    PaperCoding = opt.paperCoding;
    if (!PaperCoding)
    {
      Mesh = traversal.empty() ? makeCodingOrder(Layout.cells, Layout.numPoints)
                               : makeCodingOrder(Layout.cells, Layout.numPoints, traversal);
    }
    Layout.arrays.erase(std::remove_if(Layout.arrays.begin(), Layout.arrays.end(),
                          [&](const DataArray& a) { return opt.boundOf(a).kind == FieldBound::Kind::Drop; }),
      Layout.arrays.end());
    for (std::size_t i = 0; i < Layout.arrays.size(); ++i)
    {
      DataArray& a = Layout.arrays[i];
      if (a.timeVarying)
      {
        Varying.push_back(i);
        const FieldBound& b = opt.boundOf(a);
        Lossy.push_back(lossyCodable(a) && (b.kind == FieldBound::Kind::Absolute || b.kind == FieldBound::Kind::Relative));
        ArrayReport r;
        r.name = a.name;
        r.association = a.association;
        r.components = a.components;
        r.timeVarying = true;
        r.lossy = Lossy.back();
        r.maxError.assign(r.lossy ? a.components : 0, 0.0);
        Reports.push_back(r);
        if (r.lossy && a.association == DataArray::Association::Point && PointFields.orders[0].size() == 0)
          PointFields = makeFieldOrders(Layout.cells, Layout.numPoints, false, traversal);
        if (r.lossy && a.association == DataArray::Association::Cell && CellFields.orders[0].size() == 0)
          CellFields = makeFieldOrders(Layout.cells, Layout.numPoints, true);
        a.values.clear();
      }
    }
    Pending.kind = Layout.kind;
    Pending.scalar = Layout.scalar;
    Pending.numPoints = Layout.numPoints;
    Pending.cells = Layout.cells;
    for (std::size_t i : Varying)
      Pending.arrays.push_back(Layout.arrays[i]);
  }

  const CodingOrder* mesh() const { return PaperCoding ? nullptr : &Mesh; }

  /// Appends `frames` to Pending, checked against the layout; calls
  /// `full(Pending)` each time a segment fills (and then empties it).
  template <class Full>
  void add(const Sequence& in, Full&& full)
  {
    if (in.numPoints != Layout.numPoints || in.scalar != Layout.scalar)
    {
      throw Error("Time step " + std::to_string(Frames) + " has " + std::to_string(in.numPoints) +
        " points" + (in.scalar != Layout.scalar ? " in another precision" : "") + " where the first has " +
        std::to_string(Layout.numPoints) + ": the points must stay the same over time.");
    }
    if (in.times.size() != in.numFrames || in.numValues() != (in.scalar == ScalarKind::Float32
          ? in.points32.size() : in.points64.size()))
    {
      throw Error("The frames pushed to the encoder do not hold their times and coordinates.");
    }
    // The time-varying arrays, matched by name, type and size.
    std::vector<const DataArray*> arrays;
    for (std::size_t i : Varying)
    {
      const DataArray& want = Layout.arrays[i];
      const auto it = std::find_if(in.arrays.begin(), in.arrays.end(), [&](const DataArray& a) {
        return a.name == want.name && a.association == want.association;
      });
      const std::size_t tuples =
        want.association == DataArray::Association::Point ? Layout.numPoints : Layout.cells.numCells();
      if (it == in.arrays.end() || it->vtkType != want.vtkType || it->components != want.components ||
        it->values.size() != want.frameBytes(tuples) * in.numFrames)
      {
        throw Error("Time step " + std::to_string(Frames) + " lacks the time-varying array '" +
          want.name + "' of the first, or holds it with another type or size.");
      }
      arrays.push_back(&*it);
    }
    const Sequence* source = &in;
    Sequence renumbered;
    if (!PointOrder.empty())
    {
      Sequence whole = in;
      whole.cells = Layout.cells;
      whole.arrays.clear();
      for (const DataArray* a : arrays)
        whole.arrays.push_back(*a);
      renumbered = renumberedSequence(whole, PointOrder, Layout.cells);
      source = &renumbered;
      for (std::size_t k = 0; k < arrays.size(); ++k)
        arrays[k] = &renumbered.arrays[k];
    }
    const std::size_t fs = 3 * Layout.numPoints;
    for (std::size_t t = 0; t < in.numFrames; ++t)
    {
      const double time = in.times[t];
      if (!std::isfinite(time) || (!Times.empty() && !(time > Times.back())))
      {
        throw Error("Time step " + std::to_string(Frames) + " has the time value " +
          formatNumber(time) + (Times.empty() ? "" : ", not after the previous " + formatNumber(Times.back())) +
          ": time values must be finite and increase.");
      }
      visitPoints(Pending, [&](auto& p) {
        using Real = typename std::decay_t<decltype(p)>::value_type;
        const std::vector<Real>& src = pointsOf<Real>(*source);
        p.insert(p.end(), src.begin() + t * fs, src.begin() + (t + 1) * fs);
      });
      for (std::size_t k = 0; k < arrays.size(); ++k)
      {
        const std::size_t fb = arrays[k]->values.size() / in.numFrames;
        Pending.arrays[k].values.insert(Pending.arrays[k].values.end(),
          arrays[k]->values.begin() + t * fb, arrays[k]->values.begin() + (t + 1) * fb);
      }
      Pending.times.push_back(time);
      ++Pending.numFrames;
      Times.push_back(time);
      ++Frames;
      // A segment is coded once half a segment more has come: the frames
      // that end the sequence join the last segment if they are fewer than
      // that (splitSegments).
      if (SegmentFrames > 0 && Pending.numFrames == SegmentFrames + (SegmentFrames + 1) / 2)
      {
        Sequence rest = takeTail(SegmentFrames);
        prepare();
        full(Pending);
        Handed += Pending.numFrames;
        Pending = std::move(rest);
      }
    }
  }

  /// Checks the segment and fixes the levels at the first one.
  void prepare()
  {
    Pending.validate();
    if (Levels < 0)
    {
      Levels = Opt.levels < 0 ? defaultLevels(Pending.numFrames) : Opt.levels;
      if (Levels > maxLevels(Pending.numFrames))
      {
        throw Error("A time segment of " + std::to_string(Pending.numFrames) +
          " time steps allows at most " + std::to_string(maxLevels(Pending.numFrames)) +
          " wavelet levels, not " + std::to_string(Levels) + ".");
      }
      if (Opt.autoLevels)
      {
        EncoderOptions o = Opt;
        o.segmentFrames = 0;
        o.progress = {};
        Levels = chooseLevels(Pending, o, mesh());
      }
    }
    checkTransformRange(Pending, Opt.scheme, levelsOf(Pending.numFrames));
  }

  int levelsOf(std::size_t frames) const { return std::min(Levels, maxLevels(frames)); }

  /// Splits Pending after `frames` frames: returns the frames after them
  /// (copied alone: Pending is the largest buffer the encoder holds).
  Sequence takeTail(std::size_t frames)
  {
    Sequence rest;
    rest.kind = Pending.kind;
    rest.scalar = Pending.scalar;
    rest.numPoints = Pending.numPoints;
    rest.cells = Pending.cells;
    const std::size_t fs = 3 * Layout.numPoints, n = Pending.numFrames;
    visitPoints(Pending, [&](auto& p) {
      using Real = typename std::decay_t<decltype(p)>::value_type;
      std::vector<Real>& r = pointsOf<Real>(rest);
      r.reserve((SegmentFrames + (SegmentFrames + 1) / 2) * fs);
      r.assign(p.begin() + frames * fs, p.end());
      p.resize(frames * fs);
    });
    rest.times.assign(Pending.times.begin() + frames, Pending.times.end());
    Pending.times.resize(frames);
    for (DataArray& a : Pending.arrays)
    {
      const std::size_t fb = a.values.size() / n;
      DataArray tail = a.described();
      tail.values.assign(a.values.begin() + frames * fb, a.values.end());
      rest.arrays.push_back(std::move(tail));
      a.values.resize(frames * fb);
    }
    rest.numFrames = n - frames;
    Pending.numFrames = frames;
    return rest;
  }

  void clearPending()
  {
    Pending.points32.clear();
    Pending.points64.clear();
    Pending.times.clear();
    Pending.numFrames = 0;
    for (DataArray& a : Pending.arrays)
      a.values.clear();
  }

  bool anyLossy() const { return std::find(Lossy.begin(), Lossy.end(), true) != Lossy.end(); }

  /// The ARRY payloads of the pending frames' time-varying arrays; with
  /// `report`, their bytes and errors are added to Reports. A relative bound
  /// the caller did not turn into absolute ones (from a first pass over the
  /// whole range, as `twc encode` does) takes each segment's own range: a
  /// range within the whole one, so the bound asked still holds.
  std::vector<std::vector<std::uint8_t>> segmentArrays(bool report = false)
  {
    std::vector<std::vector<std::uint8_t>> out;
    for (std::size_t i = 0; i < Pending.arrays.size(); ++i)
    {
      const DataArray& a = Pending.arrays[i];
      const std::size_t tuples =
        a.association == DataArray::Association::Point ? Layout.numPoints : Layout.cells.numCells();
      out.emplace_back();
      if (Lossy[i])
      {
        std::vector<double> reached;
        encodeLossyArray(a, tuples, Pending.numFrames, absoluteBounds(a, tuples, Opt.boundOf(a)),
          (a.association == DataArray::Association::Cell ? CellFields : PointFields).pointers(),
          out.back(), reached);
        if (report)
        {
          Reports[i].bound = absoluteBounds(a, tuples, Opt.boundOf(a));
          for (std::size_t c = 0; c < reached.size(); ++c)
            Reports[i].maxError[c] = std::max(Reports[i].maxError[c], reached[c]);
        }
      }
      else
        encodeArray(a, tuples, Pending.numFrames, out.back());
      if (report)
      {
        Reports[i].bytes += out.back().size();
        Reports[i].values += tuples * static_cast<std::size_t>(a.components) * Pending.numFrames;
      }
    }
    return out;
  }

  /// Bytes of a segment's section other than its bands, and its share of
  /// the index and the time values.
  static std::size_t segmentFixed(int levels, std::size_t frames,
    const std::vector<std::vector<std::uint8_t>>& arrays)
  {
    std::size_t bytes = format::SectionHeaderSize + 17 + (levels + 1) * (3 * format::HeaderPerQuantizer + 4) +
      4 + format::IndexEntrySize + 8 * frames;
    for (const auto& a : arrays)
      bytes += a.size() + 4;
    return bytes;
  }

  /// The sections before the segments, and what the file spends outside them.
  std::vector<std::uint8_t> prologue(Header& h) const
  {
    h.kind = Layout.kind;
    h.scalar = Layout.scalar;
    h.scheme = Opt.scheme;
    h.levels = Levels;
    h.numPoints = Layout.numPoints;
    h.numFrames = Frames;
    h.segmentFrames = SegmentFrames;
    std::vector<std::uint8_t> out, head;
    // The grouped band coder makes a 5.x file; else lossy arrays or a block
    // table (a composite input) make a 3.x file.
    writePreamble(out,
      Opt.groupedBands() ? format::GroupedMajor
        : anyLossy() || !Layout.blocks.empty()      ? 3
                                                    : 2,
      0);
    writeHeader(h, head);
    appendSection(out, format::TagHeader, head.data(), head.size());
    appendSection(out, format::TagConnectivity, Conn.data(), Conn.size());
    if (!Layout.blocks.empty())
    {
      std::vector<std::uint8_t> blocks;
      writeBlocks(Layout.blocks, Layout.arrays, blocks);
      appendSection(out, format::TagBlocks, blocks.data(), blocks.size());
    }
    for (const DataArray& a : Layout.arrays)
    {
      if (a.timeVarying)
        continue;
      std::vector<std::uint8_t> p;
      encodeArray(a, a.association == DataArray::Association::Point ? Layout.numPoints : Layout.cells.numCells(),
        1, p);
      appendSection(out, format::TagArray, p.data(), p.size());
    }
    return out;
  }
  /// What the file spends outside the segments (prologue, TIME and INDX
  /// framing, end marker).
  std::size_t globalFixed() const
  {
    Header h;
    return prologue(h).size() + 2 * format::SectionHeaderSize + 8 + 4 + format::SectionHeaderSize +
      format::EndPayloadSize;
  }

  /// The whole sequence held in Pending, with the static arrays: for a
  /// stream that never filled a segment.
  Sequence whole() const
  {
    Sequence s = Pending;
    s.arrays.clear();
    std::size_t k = 0;
    for (const DataArray& a : Layout.arrays)
      s.arrays.push_back(a.timeVarying ? Pending.arrays[k++] : a);
    return s;
  }
};

/// The target of a rate budget or a squared-error budget, met by one lambda
/// over the models of several segments.
double solveLambda(const std::vector<SegmentModel>& models, std::size_t from, double budget,
  bool rate, double correction)
{
  const auto total = [&](double logLambda) {
    double sum = 0;
    for (std::size_t s = from; s < models.size(); ++s)
    {
      sum += rate ? models[s].predictedBytes(std::exp(logLambda))
                  : models[s].predictedSquaredError(std::exp(logLambda));
    }
    return correction * sum;
  };
  double lo = std::log(1e-300), hi = std::log(1e300);
  for (std::size_t s = from; s < models.size(); ++s)
  {
    lo = std::max(lo, std::log(models[s].allocator->minLambda()) - 2);
    hi = std::min(hi, std::log(models[s].allocator->maxLambda()) + 2);
  }
  if (!(lo < hi))
    std::swap(lo, hi);
  // The bytes fall and the squared error grows with lambda.
  for (int it = 0; it < 100; ++it)
  {
    const double m = 0.5 * (lo + hi);
    const double v = total(m);
    const bool lambdaTooSmall = rate ? v > budget : v < budget;
    (lambdaTooSmall ? lo : hi) = m;
  }
  return std::exp(0.5 * (lo + hi));
}

} // namespace

// --- The first pass ------------------------------------------------------------

struct RatePlan::Internal
{
  Stream S;
  std::vector<SegmentModel> Models;
  std::vector<std::size_t> SegmentFixed;
  bool Finished = false;
  double Budget = 0; ///< band bytes (rate) or squared error (KG) for all segments

  Internal(const Sequence& layout, const EncoderOptions& opt)
    : S(layout, opt)
  {
  }

  void model(Sequence& seg)
  {
    const int levels = S.levelsOf(seg.numFrames);
    const std::size_t fixed = Stream::segmentFixed(levels, seg.numFrames, S.segmentArrays());
    SegmentFixed.push_back(fixed);
    double bits = 0;
    if (S.Opt.control == RateControl::Rate)
    {
      const double coefficients = 3.0 * seg.numPoints * seg.numFrames;
      const double target = S.Opt.rate * seg.numPoints * seg.numFrames / 8.0 - static_cast<double>(fixed);
      bits = std::max(8.0 * target / coefficients, 1e-3);
    }
    EncoderOptions o = S.Opt;
    o.progress = {};
    // Anchored at the lambda the segments so far give for their share of
    // the target: the predictions are then measured where the whole file's
    // lambda will be (each segment's own lambda can lie far from it).
    const double anchor = S.Opt.control == RateControl::Rate && !Models.empty()
      ? solveLambda(Models, 0, BudgetSoFar, true, 1.0)
      : 0.0;
    Models.push_back(modelSegment(seg, o, levels, S.mesh(), bits, anchor, &seg));
    BudgetSoFar += bits * 3.0 * seg.numPoints * seg.numFrames / 8.0;
    const SegmentModel& m = Models.back();
    S.Opt.reportPhase("time segment " + std::to_string(Models.size()) + " modelled: lambda " +
      formatNumber(m.lambda) + ", " + formatNumber(m.anchorBytes) + " bytes, squared error " +
      formatNumber(m.anchorSquaredError));
  }
  /// The band bytes the segments modelled so far may take, at the target.
  double BudgetSoFar = 0;
};

RatePlan::RatePlan(const Sequence& layout, const EncoderOptions& opt)
  : I(new Internal(layout, opt))
{
  if (opt.control != RateControl::Rate && opt.control != RateControl::KGError)
  {
    throw Error("A two-pass plan serves a rate or a KG error target; a step or a maximum error "
                "holds segment by segment.");
  }
}
RatePlan::~RatePlan() = default;
RatePlan::RatePlan(RatePlan&&) noexcept = default;

void RatePlan::addFrames(const Sequence& frames)
{
  I->S.add(frames, [this](Sequence& seg) { I->model(seg); });
}

void RatePlan::finish()
{
  Stream& s = I->S;
  if (s.Pending.numFrames > 0)
  {
    s.prepare();
    I->model(s.Pending);
    s.Handed += s.Pending.numFrames;
    s.clearPending();
  }
  if (s.Opt.control == RateControl::Rate)
  {
    const double vt = static_cast<double>(s.Layout.numPoints) * static_cast<double>(s.Frames);
    double fixed = static_cast<double>(s.globalFixed());
    for (std::size_t f : I->SegmentFixed)
      fixed += static_cast<double>(f);
    I->Budget = s.Opt.rate * vt / 8.0 - fixed;
    if (!(I->Budget > 0))
    {
      throw Error("A rate of " + formatNumber(s.Opt.rate) +
        " bits per vertex per frame cannot be met: the header, time values, connectivity and data "
        "arrays alone take " + formatNumber(8.0 * fixed / vt) + ". Ask for more than that.");
    }
  }
  else
  {
    double deviation = 0;
    for (const SegmentModel& m : I->Models)
      deviation += m.deviation;
    if (!(deviation > 0))
      throw Error("The KG error is undefined for a sequence whose frames are single points "
                  "(no deviation from the mean).");
    I->Budget = std::pow(s.Opt.kgError / 100, 2) * deviation;
  }
  I->Finished = true;
}

std::size_t RatePlan::numFrames() const
{
  return I->S.Frames;
}

// --- The encoder ---------------------------------------------------------------

struct StreamEncoder::Internal
{
  std::string Path;
  Stream S;
  const RatePlan* Plan = nullptr;
  std::unique_ptr<AtomicFile> File;
  Header Head;
  FileIndex Index;
  std::size_t Segments = 0;
  int Passes = 0;
  // Two passes: what the segments coded so far spent, and what the models
  // had predicted for them.
  double Spent = 0, Predicted = 0;
  double LambdaStar = 0; ///< the plan's lambda for the whole file

  Internal(const std::string& path, const Sequence& layout, const EncoderOptions& opt, const RatePlan* plan)
    : Path(path)
    , S(layout, opt)
    , Plan(plan)
  {
    if (plan && !plan->I->Finished)
      throw Error("The rate plan's first pass was not finished.");
    if (plan)
      S.Levels = plan->I->S.Levels;
    outputFolderOf(path);
  }

  void code(Sequence& seg)
  {
    throwIfInterrupted();
    const int levels = S.levelsOf(seg.numFrames);
    const SegmentSpan span{ S.Handed, seg.numFrames, levels };
    const std::vector<std::vector<std::uint8_t>> arrays = S.segmentArrays(true);
    const std::size_t fixed = Stream::segmentFixed(levels, seg.numFrames, arrays);
    CodedBands bands;
    EncoderOptions o = S.Opt;
    o.progress = {};
    o.segmentFrames = 0;
    if (Plan)
    {
      const RatePlan::Internal& p = *Plan->I;
      if (Segments >= p.Models.size() || p.Models[Segments].coefficients != 3.0 * seg.numPoints * seg.numFrames)
      {
        throw Error("The frames of the second pass differ from those of the first.");
      }
      const bool rate = S.Opt.control == RateControl::Rate;
      const SegmentModel& model = p.Models[Segments];
      const auto predict = [&](double l) {
        return rate ? model.predictedBytes(l) : model.predictedSquaredError(l);
      };
      // What the segments still to code may take: for a rate, the target
      // less the bytes written so far, the end of the file and the other
      // parts of the segments (this one's as coded, the others' in
      // proportion to their frames); for a KG error, the squared error the
      // plan allows less what the coded segments left.
      double budget = p.Budget - Spent;
      if (rate)
      {
        const double frames = static_cast<double>(p.S.Frames);
        Header h;
        const double written = File ? static_cast<double>(File->size()) : static_cast<double>(S.prologue(h).size());
        // The end of the file: TIME and INDX framing, the end marker, and the
        // index entries and time values of the segments already written (the
        // others' are in their `fixed`).
        const double tail = 2 * format::SectionHeaderSize + 8 + 4 + format::SectionHeaderSize +
          format::EndPayloadSize + static_cast<double>(format::IndexEntrySize * Segments + 8 * span.first);
        const double later = frames - static_cast<double>(span.first + span.frames);
        budget = S.Opt.rate * static_cast<double>(S.Layout.numPoints) * frames / 8.0 - written - tail -
          static_cast<double>(fixed) * (1 + later / static_cast<double>(span.frames));
        if (!(budget > 0))
        {
          throw Error("A rate of " + formatNumber(S.Opt.rate) + " bits per vertex per frame cannot be "
            "met: the cells, data arrays, time values and index alone take more.");
        }
      }
      if (Segments == 0)
        LambdaStar = solveLambda(p.Models, 0, budget, rate, 1.0);
      // What the segments before this one really took against what their
      // models predicted corrects the prediction for the rest; the lambda
      // stays within a factor 2 of the plan's, so that one segment the
      // models misjudge cannot starve the ones after it.
      const double correction = Predicted > 0 ? std::clamp(Spent / Predicted, 0.5, 2.0) : 1.0;
      const auto bounded = [&](double l) { return std::clamp(l, LambdaStar / 2, LambdaStar * 2); };
      double lambda = bounded(solveLambda(p.Models, Segments, budget, rate, correction));
      const double allotted = correction * predict(lambda);
      double sse = 0;
      // A rate target needs the bytes only: the frames are transformed in place.
      SegmentCoder coder(seg, o, levels, S.mesh(), rate ? &seg : nullptr);
      bands = coder.code(model.allocator->forLambda(lambda).steps, rate ? nullptr : &sse);
      double got = rate ? static_cast<double>(bands.bytes) : sse;
      if (std::abs(got / allotted - 1) > 0.03 && std::abs(std::log(lambda / model.lambda)) > 0.01)
      {
        // Misjudged: coded once more at the lambda that the segment's own
        // curve, through its anchor and this pass, gives for its share.
        const double anchor = rate ? model.anchorBytes : model.anchorSquaredError;
        const double slope = std::log(got / anchor) / std::log(lambda / model.lambda);
        if (anchor > 0 && std::isfinite(slope) && (rate ? slope < -0.05 : slope > 0.05))
        {
          const double retry = bounded(lambda * std::pow(allotted / got, 1 / slope));
          double sse2 = 0;
          CodedBands again = coder.code(model.allocator->forLambda(retry).steps, rate ? nullptr : &sse2);
          const double got2 = rate ? static_cast<double>(again.bytes) : sse2;
          Passes += bands.passes;
          if (std::abs(got2 / allotted - 1) < std::abs(got / allotted - 1))
          {
            bands = std::move(again);
            got = got2;
            sse = sse2;
            lambda = retry;
          }
        }
      }
      Spent += got;
      Predicted += predict(lambda);
      S.Opt.reportPhase("time segment " + std::to_string(Segments + 1) + ": lambda " +
        formatNumber(lambda) + " (the plan's " + formatNumber(LambdaStar) + "), " + formatNumber(got) +
        (rate ? " bytes" : " squared error") + " where " + formatNumber(allotted) + " were allotted");
    }
    else
    {
      // The segment's frames are not needed after: transformed in place.
      bands = codeBands(seg, o, { SegmentSpan{ 0, seg.numFrames, levels } }, fixed, S.mesh(), true, &seg);
    }
    Passes += bands.passes;
    if (!File)
    {
      File = std::make_unique<AtomicFile>(Path);
      File->write(S.prologue(Head));
    }
    std::vector<const std::vector<std::uint8_t>*> bandPayloads, arrayPayloads;
    for (const auto& b : bands.payloads)
      bandPayloads.push_back(&b);
    for (const auto& a : arrays)
      arrayPayloads.push_back(&a);
    std::vector<std::uint8_t> payload, section;
    writeSegment(span, bands.quantizers, bandPayloads, arrayPayloads, payload);
    appendSection(section, format::TagSegment, payload.data(), payload.size());
    Index.segments.push_back(SegmentEntry{ File->size(), payload.size(), span.first, span.frames });
    File->write(section);
    ++Segments;
    S.Opt.reportPhase("time segment " + std::to_string(Segments) + " written (time steps " +
      std::to_string(span.first) + " to " + std::to_string(span.first + span.frames - 1) + ")");
  }
};

StreamEncoder::StreamEncoder(
  const std::string& path, const Sequence& layout, const EncoderOptions& opt, const RatePlan* plan)
  : I(new Internal(path, layout, opt, plan))
{
}

StreamEncoder::~StreamEncoder() = default;

void StreamEncoder::addFrames(const Sequence& frames)
{
  I->S.add(frames, [this](Sequence& seg) { I->code(seg); });
}

std::size_t StreamEncoder::numFrames() const
{
  return I->S.Frames;
}

double StreamEncoder::Result::bitsPerVertexPerFrame() const
{
  return twc::bitsPerVertexPerFrame(static_cast<std::size_t>(fileBytes), header.numPoints, header.numFrames);
}

StreamEncoder::Result StreamEncoder::finish()
{
  Stream& s = I->S;
  Result result;
  result.pointOrder = s.PointOrder;
  if (s.Frames == 0)
  {
    throw Error("No time step was given: there is nothing to encode.");
  }
  if (!I->File)
  {
    // Never a full segment: the frames are one segment, a 1.x file coded
    // exactly as encode() codes it in memory.
    Sequence whole = s.whole();
    EncoderOptions o = s.Opt;
    o.segmentFrames = 0;
    o.renumberPoints = false; // the points were renumbered as they came
    if (!s.PointOrder.empty())
    {
      // Renumbered points keep the valence coder's traversal 0, 1, 2...: the
      // same file as encode() with renumberPoints.
      o.renumberPoints = true;
    }
    EncodeResult r = encode(whole, o);
    writeFileAtomically(I->Path, r.bytes);
    result.arrays = r.arrays;
    result.header = r.header;
    result.fileBytes = r.bytes.size();
    result.segments = 1;
    result.passes = r.iterations;
    if (!s.PointOrder.empty() && !r.pointOrder.empty())
    {
      // Composed: decoded i is renumbered r.pointOrder[i], which is original PointOrder[...].
      std::vector<std::int64_t> order(r.pointOrder.size());
      for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = s.PointOrder[static_cast<std::size_t>(r.pointOrder[i])];
      result.pointOrder = order;
    }
    return result;
  }
  if (s.Pending.numFrames > 0)
  {
    s.prepare();
    I->code(s.Pending);
    s.Handed += s.Pending.numFrames;
    s.clearPending();
  }
  if (I->Plan && I->Segments != I->Plan->I->Models.size())
  {
    throw Error("The frames of the second pass differ from those of the first.");
  }
  AtomicFile& f = *I->File;
  std::vector<std::uint8_t> times, section, payload;
  writeTimes(s.Times, times);
  I->Index.timeOffset = f.size();
  appendSection(section, format::TagTimes, times.data(), times.size());
  f.write(section);
  const std::uint64_t indexOffset = f.size();
  writeIndex(I->Index, payload);
  section.clear();
  appendSection(section, format::TagIndex, payload.data(), payload.size());
  appendEnd(section, indexOffset);
  f.write(section);
  // The header now knows the number of frames: rewritten in place (same size).
  std::vector<std::uint8_t> prologue = s.prologue(I->Head);
  f.writeAt(0, prologue.data(), format::PreambleSize + format::SectionHeaderSize + format::HeaderSegmentedSize);
  result.fileBytes = f.size();
  f.commit();
  std::size_t k = 0;
  for (const DataArray& a : s.Layout.arrays)
  {
    if (a.timeVarying)
    {
      result.arrays.push_back(s.Reports[k++]);
      continue;
    }
    ArrayReport r;
    r.name = a.name;
    r.association = a.association;
    r.components = a.components;
    result.arrays.push_back(r);
  }
  result.header = I->Head;
  result.segments = I->Segments;
  result.passes = I->Passes;
  return result;
}

} // namespace twc
