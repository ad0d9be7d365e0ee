// SPDX-License-Identifier: BSD-3-Clause
// The temporal lifting wavelet transform of Payan & Antonini (2007, §6): each
// vertex trajectory is split into even and odd samples, the odd ones predicted
// from the evens (P) and the evens updated from the details (U), N times over
// the approximation (Mallat decomposition). Many vertices are lifted at once:
// a block of columns of every frame goes through all the levels in cache.
#ifndef twcLifting_h
#define twcLifting_h

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace twc
{

/// The four lifting schemes of the paper's Table 2, named [predict taps, update taps].
enum class WaveletScheme : std::uint8_t
{
  W20 = 0, ///< [2,0]: linear predict, no update
  W22 = 1, ///< [2,2]: linear predict, update (1/4, 1/4)
  W42 = 2, ///< [4,2]: cubic predict, update (1/4, 1/4); the paper's choice
  W62 = 3, ///< [6,2]: quintic predict, update (1/4, 1/4)
};
constexpr int NumWaveletSchemes = 4;

/// The constants of one scheme, exactly as in the paper's Tables 1 and 2.
/// With these signs h = odd + sum(P * evens) and l = even + sum(U * h).
struct SchemeInfo
{
  const char* name;    ///< "[4,2]"
  int predictTaps;     ///< 2, 4 or 6
  double predict[6];   ///< P, applied to evens k-(taps/2-1) .. k+taps/2 for detail k
  int updateTaps;      ///< 0 or 2
  double update[2];    ///< U, applied to details m-1 and m for approximation m
  double wlf, whf;     ///< Table 1 weights of the low- and high-pass subbands
};

const SchemeInfo& schemeInfo(WaveletScheme scheme);
/// Parses "4,2", "[4,2]" or "42"; throws twc::Error with the accepted names.
WaveletScheme parseWaveletScheme(const std::string& text);

/// floor(log2 T): the most levels a sequence of T frames can be split into.
int maxLevels(std::size_t numFrames);
/// The default: 4 levels (the paper's best for short sequences), 7 for long
/// ones (T >= 1024, as the paper's FACE), never more than maxLevels.
int defaultLevels(std::size_t numFrames);

/// The largest factor by which a coefficient of `levels` levels of `scheme`
/// can exceed the largest input magnitude: per level the predict step adds
/// at most sum|P| times the evens, the update sum|U| times the details. The
/// encoder refuses coordinates that this factor would take past what the
/// transform's precision carries, rather than let them overflow to infinity.
double transformGrowth(WaveletScheme scheme, int levels);

/// Where each subband lies in the transformed buffer (frames). Band 0 is the
/// approximation l^(N); band b = 1..N is the detail subband h^(N-b+1), so the
/// bands run coarse to fine and the first framesUpToBand(k) frames hold
/// everything needed to rebuild the sequence at 1/2^(N-k) of its frame rate.
struct SubbandLayout
{
  std::size_t numFrames = 0;
  int levels = 0;
  std::vector<std::size_t> begin; ///< first frame of each band
  std::vector<std::size_t> count; ///< frames in each band

  SubbandLayout() = default;
  SubbandLayout(std::size_t numFrames, int levels);
  int numBands() const { return levels + 1; }
  /// Frames in bands 0..k, which is also the frame count of l^(N-k).
  std::size_t framesUpToBand(int k) const { return begin[k] + count[k]; }
  /// The decomposition level of band b (0 for the approximation, else N-b+1).
  int levelOfBand(int b) const { return b == 0 ? levels : levels - b + 1; }
};

/// Forward transform in place: frames[t*frameSize .. (t+1)*frameSize) is frame t
/// on input; on output the buffer holds the bands in SubbandLayout order.
/// Boundaries use whole-sample symmetric extension, so any T >= 1 works.
template <class Real>
void forwardTransform(Real* frames, std::size_t numFrames, std::size_t frameSize,
  WaveletScheme scheme, int levels);

/// Inverse of forwardTransform. With keptBands = k < levels+1 only the bands
/// 0..k-1 are used and k-1 levels undone: the first framesUpToBand(k-1) frames
/// then hold l^(N-k+1), the sequence at 1/2^(N-k+1) of the frame rate (its
/// frame m approximates original frame m*2^(N-k+1)).
template <class Real>
void inverseTransform(Real* frames, std::size_t numFrames, std::size_t frameSize,
  WaveletScheme scheme, int levels, int keptBands = -1);

/// The squared L2 norm of the synthesis function of each band, averaged over
/// the band's coefficients: the factor by which a unit of quantization MSE in
/// that band shows in the reconstruction. Computed exactly for this T and
/// boundary handling (the paper's Table 1 weights are its large-T limits,
/// multiplied by the band's share of the frames).
std::vector<double> synthesisGains(std::size_t numFrames, WaveletScheme scheme, int levels);

} // namespace twc

#endif
