// SPDX-License-Identifier: BSD-3-Clause
// Encoding a sequence that arrives a few frames at a time (a solver's steps,
// a PVD read file by file, the VTK writer fed one time step per request),
// with memory bounded by one time segment whatever the number of frames:
// each segment is transformed, quantized, coded and written to the output
// as soon as it fills.
//
// A target that holds for the whole file needs to know the whole file. Two
// ways are offered:
//  - one pass (no plan): each segment meets the target on its own, so that
//    a step or a maximum error holds for the file exactly, a KG error at
//    most as asked (the squared errors and deviations add up), and a rate
//    for the segments' bytes (the cells, static arrays and index come on
//    top, as they would for a file of unknown length);
//  - two passes (a RatePlan from a first reading of the frames): one lambda
//    for every segment from the models of every segment, corrected as the
//    segments are coded by what they really took, so that a rate or a KG
//    error holds for the whole file.
#ifndef twcStreamEncoder_h
#define twcStreamEncoder_h

#include "twcCodec.h"

#include <memory>
#include <string>

namespace twc
{

/// The first pass of a two-pass encoding: the frames pushed to it are
/// transformed segment by segment and each segment's rate-distortion models
/// calibrated on the real coder; nothing is written, and only the models
/// are kept (a few kilobytes a segment).
class RatePlan
{
public:
  /// `layout` as for StreamEncoder; `opt` the same options the encoder gets.
  RatePlan(const Sequence& layout, const EncoderOptions& opt);
  ~RatePlan();
  RatePlan(RatePlan&&) noexcept;
  void addFrames(const Sequence& frames);
  /// Ends the first pass: the frames seen and the lambda the models give.
  void finish();
  std::size_t numFrames() const;

private:
  friend class StreamEncoder;
  struct Internal;
  std::unique_ptr<Internal> I;
};

class StreamEncoder
{
public:
  /// `layout` gives the kind, precision, number of points, cells and data
  /// arrays: the static ones with their values, the time-varying ones
  /// described (values empty; each frame's values come with addFrames).
  /// Its frames, if any, are ignored. Nothing shows at `path` until finish().
  StreamEncoder(const std::string& path, const Sequence& layout, const EncoderOptions& opt,
    const RatePlan* plan = nullptr);
  ~StreamEncoder();

  /// Appends frames: `frames` holds their times (increasing, after those
  /// before), coordinates, and the values of every time-varying array of
  /// the layout, in its order. Its cells are not looked at.
  void addFrames(const Sequence& frames);
  std::size_t numFrames() const;

  /// Codes what is left, writes the index and renames the file into place.
  /// The result has the header, the file's size in `bytes.size()` is not
  /// kept: `fileBytes` says it.
  struct Result
  {
    Header header;
    std::uint64_t fileBytes = 0;
    std::size_t segments = 0;
    int passes = 0;
    std::vector<std::int64_t> pointOrder; ///< as EncodeResult::pointOrder
    std::vector<ArrayReport> arrays;      ///< the layout's arrays that were kept, in order
    double bitsPerVertexPerFrame() const;
  };
  Result finish();

private:
  struct Internal;
  std::unique_ptr<Internal> I;
};

} // namespace twc

#endif
