// SPDX-License-Identifier: BSD-3-Clause
// twc: the command-line tool for batch work. encode, decode, info, compare.
#include "twcCodec.h"
#include "twcDecoder.h"
#include "twcParallel.h"
#include "twcPieces.h"
#include "twcStreamEncoder.h"
#include "twcConnectivityCoder.h"
#include "twcFormat.h"
#include "twcGLTFInput.h"
#include "twcInfo.h"
#include "twcInputCheck.h"
#include "twcMeshCheck.h"
#include "twcMemory.h"
#include "twcArrayMetrics.h"
#include "twcMetrics.h"
#include "twcOutput.h"
#include "twcVTKPartition.h"
#include "twcVTKPieces.h"
#include "twcVTKSequence.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <functional>
#include <future>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace
{

const char* Overview = R"(twc: temporal wavelet compression of animated meshes and time-varying point sets

usage:
  twc encode INPUT -o OUT.twc [--rate BPVF | --kg-error PCT | --max-error ABS | --step Q]
             [--wavelet 4,2] [--levels N|auto] [--allocation model|uniform|operational]
             [--arrays all|static|none] [--field NAME=BOUND]... [--fields BOUND]
             [--no-displacement] [--renumber] [--paper-weights] [--paper] [--band-coder grouped|binary]
             [--animation NAME|INDEX] [--fps F] [--segment L] [--stream]
             [--pieces P] [--threads N] [--max-memory SIZE]
  twc decode IN.twc -o OUT.pvd [--level K] [--frames A:B] [--keep-pieces] [--threads N] [--max-memory SIZE]
  twc info IN.twc [--json] [--max-memory SIZE]
  twc compare ORIGINAL OTHER [--json] [--animation A] [--fps F]
  twc check INPUT [--self-intersections] [--animation A] [--fps F]
  twc --version

INPUT and ORIGINAL: a .pvd; a .series file; a quoted glob of .vtu/.vtp/.vtk/.obj/.ply
files (one per time step, natural order); an Exodus II file; a glTF file (.glb, .gltf:
one animation, --animation and --fps); or one dataset file.
OTHER: a .twc file or a decoded series in any of those forms.
'twc COMMAND --help' describes one command. Exit codes: 0 done, 1 failed (the reason
on standard error), 2 wrong usage.
)";

/// Each command's usage line and options, for 'twc COMMAND --help' and the
/// overview (the options listed together).
struct CommandHelp
{
  const char* name;
  const char* usage;
  const char* options;
};

const CommandHelp Commands[] = {
  { "encode",
    "twc encode INPUT -o OUT.twc [--rate BPVF | --kg-error PCT | --max-error ABS | --step Q]\n"
    "           [--wavelet 4,2] [--levels N|auto] [--allocation model|uniform|operational]\n"
    "           [--arrays all|static|none] [--field NAME=BOUND]... [--fields BOUND]\n"
    "           [--no-displacement] [--renumber] [--paper-weights] [--paper] [--band-coder grouped|binary]\n"
    "           [--animation NAME|INDEX] [--fps F] [--segment L] [--stream]\n"
    "           [--pieces P] [--threads N] [--max-memory SIZE]",
    R"(compress INPUT into OUT.twc; prints the rate, the KG error and the maximum error reached
  --rate BPVF     target bits per vertex per frame, every byte counted (default 2)
  --kg-error PCT  target KG error in percent (met within 1%)
  --max-error ABS every decoded coordinate within ABS of the original (guaranteed)
  --step Q        quantize as finely as a uniform grid of step Q on the coordinates
  --wavelet S     lifting scheme 2,0 | 2,2 | 4,2 | 6,2 (default 4,2)
  --levels N      temporal decomposition levels (default 4, 7 from 1024 steps);
                  'auto' lets the rate-distortion models choose
  --allocation A  'model' (default): the paper's model-based bit allocation;
                  'uniform': one step scaled by each subband's synthesis gain;
                  'operational': every band coded at many steps, best mix (slower)
  --arrays A      the point and cell data arrays kept, exactly: 'all' (default),
                  'static' (those that do not change over time) or 'none'
  --field N=BOUND the time-varying float array N (point or cell data) within BOUND:
                  'abs:E' every decoded value within E of the original (guaranteed);
                  'rel:E' within E times the range of each component over all
                  steps (as zfp and SZ3 users set bounds); 'lossless' (default)
                  or 'drop'. Repeat for each array; integer arrays stay exact
  --fields BOUND  the same for every array not named by --field
  --no-displacement
                  code the points as geometry even where a point array is their
                  motion (points = reference + array; by default the points are then
                  rebuilt from the array when that meets the target)
  --renumber      keep the mesh and its motion but not the point ids (nor the cell
                  order, without cell arrays): saves the permutation's bits; the
                  decoded points come in the connectivity coder's traversal order
  --paper-weights weigh subbands by the paper's Table 1 instead of exact gains
  --paper         code the subbands as the paper does (points in file order, the
                  approximation as differences along it) instead of predicting each
                  point from its mesh neighbours; reproduces the paper's results
  --band-coder C  the entropy coder of the geometry: 'grouped' (default; a format
                  5.0 file) or 'binary', the coder of formats 1.0-3.0, which older
                  TWC releases read (slower, the same size within about 1 %)
  --animation A   glTF input (.glb, .gltf): the animation, by name or index (default 0)
  --fps F         glTF input: sample the animation at F frames per second (default:
                  at the animation's own keyframe times)
  --segment L     code the time steps in segments of L (default 128), each
                  decodable on its own: a reader seeks to any step, and long inputs
                  are encoded with memory for a few segments; 0: one segment (with
                  --band-coder binary, a format 1.0 file, as before segments)
  --stream        read the input a segment at a time even if it fits in memory
                  (a .pvd, .series or file pattern; done anyway when holding it
                  would take more than --max-memory): the target then holds for
                  the whole file through a first pass over the input that fits
                  the models of every segment (rate within about 1 %)
  --pieces P      split the dataset into P spatial pieces (ParaView's kd-tree
                  partitioner on the first time step), each coded on its own, so
                  that the ranks of a parallel ParaView read one piece each; the
                  target holds for the whole file (a rate or KG error target
                  under one lambda for all pieces, coded side by side), and
                  decoding merges the pieces back into the input's points and
                  cells (a format 4.0 file)
  --threads N     threads (default: one per core); the output is the same for any N
  --max-memory SZ the memory the input may take whole (default: TWC_MAX_MEMORY,
                  else half of the memory available now)
)" },
  { "decode", "twc decode IN.twc -o OUT.pvd [--level K] [--frames A:B] [--keep-pieces] [--threads N] [--max-memory SIZE]",
    R"(decompress IN.twc into a PVD collection, one .vtp or .vtu per time step in OUT/
  --level K          decode the approximation and K detail levels only: the sequence
                     at 1/2^(N-K) of its frame rate (default: all N levels)
  --frames A:B       the time steps A to B-1 only (A: or :B leave one end open); only
                     the time segments that hold them are read and decoded
  --keep-pieces      a file of spatial pieces (format 4.0): one dataset per piece
                     and time step, listed with its part in the PVD (a partitioned
                     dataset in ParaView), instead of the pieces merged into one
  --threads N        threads (default: one per core)
  --max-memory SIZE  refuse a file whose decoding needs more (e.g. 4G; default:
                     TWC_MAX_MEMORY, else half of the memory available now)
The frames and the .pvd are written beside OUT.pvd and swapped in when all are
written: on any failure or interruption an earlier decode stays as it was.
)" },
  { "info", "twc info IN.twc [--json] [--max-memory SIZE]",
    R"(the header, the quantization steps, the mesh, and the bytes and bits per vertex per
frame of every section
  --json             the same as one JSON object
  --max-memory SIZE  as for decode (the cells are decoded to describe them)
)" },
  { "compare", "twc compare ORIGINAL OTHER [--json] [--animation A] [--fps F]",
    R"(KG error (%), RMSE, max coordinate error (absolute and relative to the bounding-box
diagonal); for a .twc also its rate. A decoded series at a reduced frame rate is
matched to the original frames by time.
  --json  the same as one JSON object
)" },
  { "check", "twc check INPUT [--self-intersections] [--animation A] [--fps F]",
    R"(the mesh as the connectivity coders see it (CGAL): manifoldness, orientation,
boundaries, components, genus, degenerate and duplicate faces, unused points, and
which connectivity coder applies, with its repairs
  --self-intersections  also intersecting faces in the first frame (slower)
)" },
};

const CommandHelp* findCommand(const std::string& name)
{
  for (const CommandHelp& c : Commands)
    if (name == c.name)
      return &c;
  return nullptr;
}

/// A mistake in the command line itself (exit code 2), as opposed to a
/// failure of the work it asked for (exit code 1).
class UsageError : public twc::Error
{
public:
  explicit UsageError(const std::string& what)
    : twc::Error(what)
  {
  }
};

/// Thrown by parseArgs for --help: main prints the command's help, exit 0.
struct HelpRequested
{
};

struct Args
{
  std::vector<std::string> positional;
  std::map<std::string, std::string> options; // --name value
  std::set<std::string> flags;                // --name
  std::vector<std::string> fields;            // every --field NAME=BOUND, in order
  bool json = false;
};

/// Options that take no value.
const std::set<std::string> Flags = { "--json", "--paper-weights", "--paper",
  "--self-intersections", "--renumber", "--stream", "--no-displacement", "--keep-pieces" };

Args parseArgs(int argc, char** argv, const std::vector<std::string>& valued)
{
  Args a;
  for (int i = 2; i < argc; ++i)
  {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h")
    {
      throw HelpRequested{};
    }
    if (Flags.count(s))
    {
      a.flags.insert(s);
      a.json = a.json || s == "--json";
    }
    else if (s.size() > 1 && s[0] == '-' && !(s[1] >= '0' && s[1] <= '9'))
    {
      bool known = false;
      for (const std::string& v : valued)
      {
        known = known || v == s;
      }
      if (!known)
      {
        throw UsageError("Unknown option '" + s + "' (see 'twc " + argv[1] + " --help').");
      }
      if (i + 1 >= argc)
      {
        throw UsageError("Option '" + s + "' needs a value.");
      }
      if (s == "--field")
        a.fields.push_back(argv[++i]); // may be given many times
      else
        a.options[s] = argv[++i];
    }
    else
    {
      a.positional.push_back(s);
    }
  }
  return a;
}

double toNumber(const std::string& s, const std::string& what)
{
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0')
  {
    throw UsageError("The " + what + " '" + s + "' is not a number.");
  }
  return v;
}

int toInteger(const std::string& s, const std::string& what)
{
  const double v = toNumber(s, what);
  if (v != static_cast<int>(v))
  {
    throw UsageError("The " + what + " '" + s + "' is not a whole number.");
  }
  return static_cast<int>(v);
}

bool endsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string lowered(std::string s)
{
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double seconds(std::chrono::steady_clock::time_point since)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string number(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// `s` as the inside of a JSON string.
std::string jsonEscaped(const std::string& s)
{
  std::string o;
  for (char c : s)
  {
    if (c == '"' || c == '\\')
      o += '\\';
    if (static_cast<unsigned char>(c) < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
      continue;
    }
    o += c;
  }
  return o;
}

const char* kindName(twc::DatasetKind k)
{
  return k == twc::DatasetKind::PolyData ? "polydata" : "unstructured grid";
}

/// How the encoder shows its progress: on a terminal, one line with a bar,
/// the percentage and the phase, redrawn in place and cleared when done;
/// otherwise (a log, a pipe) one line per phase with the time since the
/// start, so that a batch log says where the time went. The encoder's own
/// fractions take the first 90 %; writing and checking the file the rest.
class ProgressBar
{
public:
  ProgressBar(twc::EncoderOptions& opt, const char* what)
    : What(what)
    , Start(std::chrono::steady_clock::now())
    , Terminal(isatty(STDERR_FILENO) != 0)
  {
    opt.phase = [this](const std::string& p) { this->phase(p); };
    if (this->Terminal)
      opt.progress = [this](double f) { this->set(0.9 * f); };
  }
  void set(double f)
  {
    this->Fraction = std::max(this->Fraction, f);
    this->draw();
  }
  void phase(const std::string& p)
  {
    this->Phase = p;
    if (this->Terminal)
      this->draw();
    else
      std::fprintf(stderr, "%s: %s (%.2f s)\n", this->What, p.c_str(), seconds(this->Start));
  }

private:
  void draw() const
  {
    if (!this->Terminal)
      return;
    constexpr int Width = 30;
    const int filled = static_cast<int>(Width * this->Fraction + 0.5);
    if (this->Fraction >= 1)
      std::fprintf(stderr, "\r\033[K");
    else
      std::fprintf(stderr, "\r\033[K%s [%s%s] %3d%%  %s", this->What,
        std::string(filled, '#').c_str(), std::string(Width - filled, '.').c_str(),
        static_cast<int>(100 * this->Fraction + 0.5), this->Phase.c_str());
    std::fflush(stderr);
  }
  const char* What;
  std::chrono::steady_clock::time_point Start;
  bool Terminal;
  double Fraction = 0;
  std::string Phase;
};

/// An input as the user named it: glTF through ParaView's glTF reader with
/// --animation and --fps, anything else through readSequence.
twc::Sequence readInput(const std::string& path, const Args& a)
{
  if (twc::isGLTFFile(path))
  {
    twc::GLTFOptions gltf;
    if (a.options.count("--animation"))
      gltf.animation = a.options.at("--animation");
    if (a.options.count("--fps"))
    {
      gltf.fps = toNumber(a.options.at("--fps"), "frame rate");
      if (!(gltf.fps > 0))
        throw UsageError("The frame rate --fps must be a positive number of frames per second.");
    }
    return twc::readGLTF(path, gltf);
  }
  if (a.options.count("--animation") || a.options.count("--fps"))
  {
    throw UsageError("--animation and --fps apply to glTF files (.glb, .gltf) only.");
  }
  // A partitioned series (.pvd of .pvtu/.pvtp files): its pieces merged by
  // their global ids, as the file `twc encode` makes of it decodes (without
  // ids they follow each other, as VTK appends them). --pieces reads it as
  // VTK appends it, to split it anew.
  const std::size_t pieces = twc::partitionedPieces(path);
  if (pieces > 1 && !a.options.count("--pieces"))
    return twc::mergeGivenPieces(twc::readPartitioned(path, pieces));
  return twc::readSequence(path);
}

/// --max-memory SIZE, or 0 for the decoders' default.
std::uint64_t maxMemory(const Args& a)
{
  try
  {
    return a.options.count("--max-memory") ? twc::parseByteSize(a.options.at("--max-memory")) : 0;
  }
  catch (const twc::Error& e)
  {
    throw UsageError(e.what());
  }
}

/// SIGINT, SIGTERM, SIGHUP: a write in progress is asked to stop, remove what
/// it wrote and leave the earlier output as it was (main re-raises the
/// signal then); with nothing being written, the program ends at once.
extern "C" void onSignal(int signal)
{
  if (!twc::requestInterrupt(signal))
  {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

void installSignalHandlers()
{
  for (int s : { SIGINT, SIGTERM, SIGHUP })
  {
    struct sigaction action = {};
    action.sa_handler = onSignal;
    sigemptyset(&action.sa_mask);
    sigaction(s, &action, nullptr);
  }
}

/// --arrays all | static | none: which data arrays travel with the geometry.
twc::ArraySelection arraySelection(const std::string& which)
{
  if (which == "none")
    return twc::ArraySelection::None;
  if (which == "static")
    return twc::ArraySelection::Static;
  if (which != "all")
    throw UsageError("Unknown --arrays '" + which + "': choose all, static or none.");
  return twc::ArraySelection::All;
}

/// --threads N (default: one per core).
void applyThreads(const Args& a)
{
  int n = 0;
  if (a.options.count("--threads"))
  {
    n = toInteger(a.options.at("--threads"), "number of threads");
    if (n < 1)
      throw UsageError("The number of threads must be 1 or more.");
  }
  twc::setThreads(n);
}

/// Inputs that FrameReader reads step by step.
bool isStreamable(const std::string& input)
{
  const std::string l = lowered(input);
  return endsWith(l, ".pvd") || endsWith(l, ".series") || input.find_first_of("*?") != std::string::npos;
}

/// The report both encoders print.
void printReport(const Args& a, const twc::Sequence& shape, std::size_t frames,
  const std::vector<twc::DataArray>& arrays, const twc::Header& header, const twc::EncoderOptions& opt,
  int passes, std::size_t segments, std::uint64_t fileBytes, const twc::ErrorStats& e, bool renumbered,
  double arrayBytes, const std::vector<twc::ArrayReport>& reports = {})
{
  std::printf("input     %s: %zu points, %zu time steps, %zu cells (%s, %s)\n",
    a.positional[0].c_str(), shape.numPoints, frames, shape.cells.numCells(),
    kindName(shape.kind), shape.scalar == twc::ScalarKind::Float32 ? "float32" : "float64");
  for (std::size_t i = 0; i < arrays.size(); ++i)
  {
    const twc::DataArray& d = arrays[i];
    const twc::ArrayReport* r = i < reports.size() ? &reports[i] : nullptr;
    if (r && r->dropped)
    {
      std::printf("array     %s, dropped\n", twc::describeArray(d).c_str());
      continue;
    }
    if (!r || !r->lossy)
    {
      std::printf("array     %s, kept exactly%s\n", twc::describeArray(d).c_str(),
        r && opt.boundOf(d).kind != twc::FieldBound::Kind::Lossless
          ? (d.timeVarying ? " (integer values are never coded lossily)" : " (static arrays are kept exactly)")
          : "");
      continue;
    }
    std::string bound, reached;
    for (std::size_t c = 0; c < r->bound.size(); ++c)
    {
      bound += (c ? " " : "") + twc::formatNumber(r->bound[c]);
      reached += (c ? " " : "") + twc::formatNumber(r->maxError[c]);
    }
    std::printf("array     %s, within %s: %zu bytes, %.4f bits per value\n"
                "          bound %s, max error %s\n",
      twc::describeArray(d).c_str(), opt.boundOf(d).describe().c_str(), r->bytes,
      r->values ? 8.0 * static_cast<double>(r->bytes) / static_cast<double>(r->values) : 0.0,
      bound.c_str(), reached.c_str());
  }
  std::printf("wavelet   %s, %d levels; %s allocation, %d passes of the rate control\n",
    twc::schemeInfo(header.scheme).name, header.levels,
    opt.control == twc::RateControl::Step ? "uniform"
      : opt.allocation == twc::Allocation::Model ? "model-based"
      : opt.allocation == twc::Allocation::Uniform ? "uniform" : "operational",
    passes);
  if (segments > 1)
  {
    std::printf("segments  %zu of %zu time steps (the last %zu)\n", segments,
      static_cast<std::size_t>(header.segmentFrames),
      twc::splitSegments(frames, static_cast<std::size_t>(header.segmentFrames), header.levels)
        .back().frames);
  }
  std::printf("output    %s: %llu bytes, %.4f bits per vertex per frame\n",
    a.options.at("-o").c_str(), static_cast<unsigned long long>(fileBytes),
    twc::bitsPerVertexPerFrame(static_cast<std::size_t>(fileBytes), shape.numPoints, frames));
  std::printf("error     KG %.4f %%, max %.6g (%.3g of the bounding-box diagonal), RMSE %.6g%s\n",
    e.kgError, e.maxError, e.maxErrorRelative(), e.rmse,
    renumbered ? " (points renumbered in traversal order)" : "");
  // The ratio against what the file holds, raw: the coordinates in their
  // precision and the data arrays kept.
  double raw = 3.0 * static_cast<double>(shape.numPoints) * static_cast<double>(frames) *
    (shape.scalar == twc::ScalarKind::Float32 ? 4 : 8);
  raw += arrayBytes;
  std::printf("ratio     %.1f : 1 against the raw %s coordinates%s\n",
    raw / static_cast<double>(fileBytes),
    shape.scalar == twc::ScalarKind::Float32 ? "float32" : "float64",
    arrays.empty() ? "" : " and data arrays");
}

/// `seq` with its points in the order the file numbers them.
twc::Sequence renumbered(const twc::Sequence& seq, const std::vector<std::int64_t>& order)
{
  twc::Sequence original = seq;
  visitPoints(original, [&](auto& p) {
    const auto old = p;
    for (std::size_t t = 0; t < seq.numFrames; ++t)
      for (std::size_t i = 0; i < seq.numPoints; ++i)
        for (int c = 0; c < 3; ++c)
          p[(t * seq.numPoints + i) * 3 + c] = old[(t * seq.numPoints + order[i]) * 3 + c];
  });
  return original;
}

/// The encoder for inputs longer than memory: the input read a segment at a
/// time, up to three times: a first pass finds the arrays that change and,
/// for a rate or KG target, fits the models of every segment (RatePlan);
/// the second codes and writes each segment as it fills; the third decodes
/// the file segment by segment and measures its error against the input.
int encodeStreamed(const Args& a, twc::EncoderOptions& opt, ProgressBar& bar)
{
  const std::string& input = a.positional[0];
  const std::string& output = a.options.at("-o");
  const twc::EncoderOptions asked = opt; // as given, for the report
  const std::string which = a.options.count("--arrays") ? a.options.at("--arrays") : "all";
  const twc::ArraySelection selection = arraySelection(which);
  twc::FrameReader in(input);
  const std::size_t T = in.numFrames(), L = opt.segmentFrames;
  // Read a quarter segment at a time: the encoder holds a segment and a
  // half of frames anyway, the reader need not hold another segment.
  const std::size_t piece = std::max<std::size_t>(1, L / 4);
  // The next part is read on a thread of its own while this one is coded:
  // reading (parsing the files) is serial, and would otherwise hold the
  // coder's threads idle.
  const auto chunks = [&](const std::function<void(twc::Sequence&)>& f) {
    const auto readPart = [&](std::size_t first) {
      twc::Sequence part = in.read(first, std::min(piece, T - first));
      if (selection == twc::ArraySelection::None)
        part.arrays.clear();
      return part;
    };
    std::future<twc::Sequence> next = std::async(std::launch::async, readPart, std::size_t(0));
    for (std::size_t first = 0; first < T; first += piece)
    {
      twc::Sequence part = next.get();
      if (first + piece < T)
        next = std::async(std::launch::async, readPart, first + piece);
      f(part);
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  // The layout: frame 0, its arrays; which of them change is seen in pass 1.
  twc::Sequence layout = in.read(0, 1);
  if (selection == twc::ArraySelection::None)
    layout.arrays.clear();
  std::vector<bool> changes(layout.arrays.size(), false);
  // Relative bounds need each component's range over every step: found in
  // the first pass, then given to the encoder as absolute bounds.
  std::vector<std::vector<double>> low(layout.arrays.size()), high(layout.arrays.size());
  std::vector<bool> relative(layout.arrays.size(), false);
  for (std::size_t i = 0; i < layout.arrays.size(); ++i)
  {
    const twc::DataArray& d = layout.arrays[i];
    relative[i] = opt.boundOf(d).kind == twc::FieldBound::Kind::Relative && (d.vtkType == 10 || d.vtkType == 11);
    low[i].assign(static_cast<std::size_t>(d.components), std::numeric_limits<double>::infinity());
    high[i].assign(static_cast<std::size_t>(d.components), -std::numeric_limits<double>::infinity());
  }
  twc::Sequence shape = layout;
  shape.arrays.clear();
  const bool planned = opt.control == twc::RateControl::Rate || opt.control == twc::RateControl::KGError;
  std::unique_ptr<twc::RatePlan> plan;
  if (planned)
  {
    // Which arrays change is not known yet: the plan counts them all in
    // every segment (the encoder then works from the bytes it writes).
    twc::Sequence planLayout = layout;
    for (twc::DataArray& d : planLayout.arrays)
    {
      d.timeVarying = true;
      d.values.clear();
    }
    plan = std::make_unique<twc::RatePlan>(planLayout, opt);
  }
  if (planned || !layout.arrays.empty())
  {
    bar.phase(planned ? "first pass: the models of every segment" : "first pass: the arrays that change");
    chunks([&](twc::Sequence& part) {
      for (std::size_t i = 0; i < layout.arrays.size(); ++i)
      {
        const std::vector<std::uint8_t>& one = layout.arrays[i].values;
        const std::vector<std::uint8_t>& all = part.arrays[i].values;
        for (std::size_t k = 0; k < part.numFrames && !changes[i]; ++k)
          changes[i] = !std::equal(one.begin(), one.end(), all.begin() + k * one.size());
        if (relative[i])
        {
          twc::DataArray whole = part.arrays[i];
          whole.timeVarying = true;
          // The range of each component: its bound at 1 is that range.
          const std::vector<double> lohi = twc::componentRanges(whole);
          for (std::size_t c = 0; c < low[i].size(); ++c)
          {
            low[i][c] = std::min(low[i][c], lohi[2 * c]);
            high[i][c] = std::max(high[i][c], lohi[2 * c + 1]);
          }
        }
      }
      if (plan)
        plan->addFrames(part);
      bar.set(0.4 * static_cast<double>(part.times.back() == in.times().back() ? 1 : 0));
    });
    if (plan)
      plan->finish();
  }
  std::vector<twc::DataArray> kept;
  for (std::size_t i = 0; i < layout.arrays.size(); ++i)
  {
    twc::DataArray& d = layout.arrays[i];
    if (relative[i] && changes[i])
    {
      twc::FieldBound b;
      b.kind = twc::FieldBound::Kind::Absolute;
      const double rel = opt.boundOf(d).value;
      for (std::size_t c = 0; c < low[i].size(); ++c)
        b.components.push_back(high[i][c] > low[i][c] ? rel * (high[i][c] - low[i][c]) : 0.0);
      opt.fieldBounds.insert(opt.fieldBounds.begin(), { d.name, b }); // found first
    }
    if (opt.boundOf(d).kind == twc::FieldBound::Kind::Drop)
      continue;
    d.timeVarying = changes[i];
    if (d.timeVarying && selection == twc::ArraySelection::Static)
      continue;
    kept.push_back(d);
    if (d.timeVarying)
      kept.back().values.clear();
  }
  layout.arrays = kept;
  bar.phase("coding and writing the segments");
  twc::StreamEncoder encoder(output, layout, opt, plan.get());
  chunks([&](twc::Sequence& part) { encoder.addFrames(part); });
  const twc::StreamEncoder::Result r = encoder.finish();
  const double encodeTime = seconds(t0);
  bar.set(0.93);
  bar.phase("measuring the error of the file written");
  twc::ErrorAccumulator accumulated;
  {
    const twc::FileDecoder file(output, twc::NoMemoryLimit);
    for (std::size_t k = 0; k < file.numSegments(); ++k)
    {
      const twc::SegmentSpan& g = file.segment(k);
      // The input read while the file is decoded.
      std::future<twc::Sequence> reading =
        std::async(std::launch::async, [&in, &g] { return in.read(g.first, g.frames); });
      const twc::DecodeResult d = file.decodeFrames(g.first, g.first + g.frames);
      twc::Sequence original = reading.get();
      accumulated.add(r.pointOrder.empty() ? original : renumbered(original, r.pointOrder), d.sequence);
    }
  }
  bar.set(1.0);
  double arrayBytes = 0;
  for (const twc::DataArray& d : layout.arrays)
  {
    arrayBytes += static_cast<double>(d.frameBytes(d.association == twc::DataArray::Association::Point
                    ? layout.numPoints : layout.cells.numCells())) * (d.timeVarying ? static_cast<double>(T) : 1.0);
  }
  printReport(a, shape, T, layout.arrays, r.header, asked, r.passes, r.segments, r.fileBytes,
    accumulated.result(), !r.pointOrder.empty(), arrayBytes, r.arrays);
  std::printf("time      encode %.3f s, reading the input %s (%s)\n", encodeTime,
    plan || !layout.arrays.empty() ? "twice" : "once",
    plan ? "a first pass fitted the models of every segment" : "each segment meets the target");
  return 0;
}

int encodeCommand(int argc, char** argv)
{
  const Args a = parseArgs(argc, argv,
    { "-o", "--rate", "--step", "--kg-error", "--max-error", "--wavelet", "--levels",
      "--allocation", "--arrays", "--animation", "--fps", "--segment", "--threads", "--max-memory",
      "--field", "--fields", "--pieces", "--band-coder" });
  if (a.positional.size() != 1 || !a.options.count("-o"))
  {
    throw UsageError(std::string("usage: ") + findCommand("encode")->usage);
  }
  const int targets = static_cast<int>(a.options.count("--rate") + a.options.count("--step") +
    a.options.count("--kg-error") + a.options.count("--max-error"));
  if (targets > 1)
  {
    throw UsageError("Give one target: --rate, --kg-error, --max-error or --step, not both.");
  }
  twc::EncoderOptions opt;
  if (a.options.count("--step"))
  {
    opt.control = twc::RateControl::Step;
    opt.step = toNumber(a.options.at("--step"), "step");
  }
  else if (a.options.count("--kg-error"))
  {
    opt.control = twc::RateControl::KGError;
    opt.kgError = toNumber(a.options.at("--kg-error"), "KG error");
  }
  else if (a.options.count("--max-error"))
  {
    opt.control = twc::RateControl::MaxError;
    opt.maxError = toNumber(a.options.at("--max-error"), "maximum error");
  }
  else if (a.options.count("--rate"))
  {
    opt.rate = toNumber(a.options.at("--rate"), "rate");
  }
  if (a.options.count("--allocation"))
  {
    const std::string& s = a.options.at("--allocation");
    if (s == "model")
      opt.allocation = twc::Allocation::Model;
    else if (s == "uniform")
      opt.allocation = twc::Allocation::Uniform;
    else if (s == "operational")
      opt.allocation = twc::Allocation::Operational;
    else
      throw UsageError("Unknown allocation '" + s + "': choose model, uniform or operational.");
  }
  opt.paperWeights = a.flags.count("--paper-weights") > 0;
  opt.paperCoding = a.flags.count("--paper") > 0;
  if (a.options.count("--band-coder"))
  {
    const std::string& s = a.options.at("--band-coder");
    if (s == "grouped")
      opt.bandCoder = twc::BandCoder::Grouped;
    else if (s == "binary")
      opt.bandCoder = twc::BandCoder::Binary;
    else
      throw UsageError("Unknown band coder '" + s + "': choose grouped or binary.");
  }
  opt.renumberPoints = a.flags.count("--renumber") > 0;
  opt.rebuildFromDisplacement = a.flags.count("--no-displacement") == 0;
  if (a.options.count("--wavelet"))
  {
    try
    {
      opt.scheme = twc::parseWaveletScheme(a.options.at("--wavelet"));
    }
    catch (const twc::Error& e)
    {
      throw UsageError(e.what());
    }
  }
  if (a.options.count("--levels"))
  {
    if (a.options.at("--levels") == "auto")
      opt.autoLevels = true;
    else
      opt.levels = toInteger(a.options.at("--levels"), "number of levels");
  }
  try
  {
    for (const std::string& f : a.fields)
    {
      // NAME=BOUND; a name may hold '=', a bound never does.
      const std::size_t eq = f.rfind('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("--field takes NAME=BOUND (U=rel:1e-3, p=abs:0.5, ids=lossless, T=drop), not '" + f + "'.");
      opt.fieldBounds.emplace_back(f.substr(0, eq), twc::FieldBound::parse(f.substr(eq + 1)));
    }
    if (a.options.count("--fields"))
      opt.otherFields = twc::FieldBound::parse(a.options.at("--fields"));
  }
  catch (const twc::Error& e)
  {
    throw UsageError(e.what());
  }
  opt.segmentFrames = twc::DefaultSegmentFrames;
  if (a.options.count("--segment"))
  {
    const int L = toInteger(a.options.at("--segment"), "segment length");
    if (L < 0)
      throw UsageError("The segment length must be 0 (one segment) or more time steps.");
    opt.segmentFrames = static_cast<std::size_t>(L);
  }
  std::size_t pieces = 1;
  if (a.options.count("--pieces"))
  {
    const int P = toInteger(a.options.at("--pieces"), "number of pieces");
    if (P < 1)
      throw UsageError("The number of pieces must be 1 or more.");
    if (a.flags.count("--stream"))
      throw UsageError("--pieces holds the input whole: leave out --stream.");
    pieces = static_cast<std::size_t>(P);
  }
  applyThreads(a);
  ProgressBar bar(opt, "encoding");
  if (!endsWith(lowered(a.options.at("-o")), ".twc"))
  {
    // A .twc file named .vtp would be offered to VTK's readers and fail there.
    throw UsageError("The output of 'twc encode' is a .twc file: name it OUT.twc, not '" +
      a.options.at("-o") + "'.");
  }
  twc::outputFolderOf(a.options.at("-o")); // before the work, not after
  const std::uint64_t budget = maxMemory(a) ? maxMemory(a) : twc::defaultMemoryLimit();
  if (opt.segmentFrames > 0 && pieces == 1 && isStreamable(a.positional[0]))
  {
    // Held whole, the encoder takes about five times the raw coordinates
    // (the input, the coefficients, their indices, a reconstruction); a
    // longer input is read a segment at a time.
    twc::FrameReader probe(a.positional[0]);
    if (probe.numFrames() > opt.segmentFrames)
    {
      const twc::Sequence first = probe.read(0, 1);
      const double raw = 3.0 * static_cast<double>(first.numPoints) *
        static_cast<double>(probe.numFrames()) * (first.scalar == twc::ScalarKind::Float32 ? 4 : 8);
      if (a.flags.count("--stream") || 5 * raw > static_cast<double>(budget))
        return encodeStreamed(a, opt, bar);
    }
  }
  else if (a.flags.count("--stream"))
  {
    throw UsageError("--stream reads a .pvd, a .series or a file pattern a segment at a time; '" +
      a.positional[0] + "' is read whole" + (opt.segmentFrames == 0 ? " (and --segment 0 keeps one segment)" : "") + ".");
  }

  const auto t0 = std::chrono::steady_clock::now();
  opt.reportPhase("reading " + a.positional[0]);
  // A partitioned series keeps its pieces (unless --pieces asks otherwise).
  const std::size_t inputPieces = a.options.count("--pieces") ? 1 : twc::partitionedPieces(a.positional[0]);
  std::vector<twc::GivenPiece> given;
  if (inputPieces > 1)
  {
    given = twc::readPartitioned(a.positional[0], inputPieces);
    for (twc::GivenPiece& p : given)
      p.sequence.keepArrays(arraySelection(a.options.count("--arrays") ? a.options.at("--arrays") : "all"));
  }
  twc::Sequence seq = inputPieces > 1 ? twc::mergeGivenPieces(given) : readInput(a.positional[0], a);
  seq.keepArrays(arraySelection(a.options.count("--arrays") ? a.options.at("--arrays") : "all"));
  const double readTime = seconds(t0);
  const twc::OutlierReport outliers = twc::findOutliers(seq);
  if (!outliers.empty())
  {
    std::fprintf(stderr, "twc encode: warning: %s\n", outliers.describe().c_str());
  }
  const auto t1 = std::chrono::steady_clock::now();
  twc::EncodeResult r;
  if (inputPieces > 1)
  {
    bar.phase("coding the input's " + std::to_string(inputPieces) + " pieces");
    std::string why;
    r = twc::encodeGivenPieces(std::move(given), opt, why);
    if (!why.empty())
      std::fprintf(stderr, "twc encode: warning: %s\n", why.c_str());
  }
  else if (pieces > 1)
  {
    bar.phase("splitting into " + std::to_string(pieces) + " pieces");
    r = twc::encodePieces(seq, twc::partitionCells(seq, pieces), pieces, opt);
  }
  else
    r = twc::encode(seq, opt);
  const double encodeTime = seconds(t1);
  bar.phase("writing " + a.options.at("-o"));
  twc::writeFileAtomically(a.options.at("-o"), r.bytes);
  bar.set(0.93);
  bar.phase("measuring the error of the file written");
  // The error reached, from the decoder's own reconstruction of the bytes
  // written: what every reader of the file gets. The file was made here from
  // data in memory, so no memory budget applies to decoding it again.
  twc::DecoderOptions again;
  again.maxMemory = twc::NoMemoryLimit;
  const twc::DecodeResult d = twc::decode(r.bytes.data(), r.bytes.size(), again);
  twc::ErrorStats e;
  if (r.pointOrder.empty())
  {
    e = twc::compareSequences(seq, d.sequence);
  }
  else
  {
    // `twc compare` cannot match renumbered points to the original: the
    // original is renumbered here the same way.
    e = twc::compareSequences(renumbered(seq, r.pointOrder), d.sequence);
  }
  bar.set(1.0); // cleared: the report follows
  const twc::FileDecoder written(r.bytes.data(), r.bytes.size(), twc::NoMemoryLimit);
  double arrayBytes = 0;
  for (const twc::DataArray& array : seq.arrays)
    arrayBytes += static_cast<double>(array.values.size());
  printReport(a, seq, seq.numFrames, seq.arrays, r.header, opt, r.iterations, written.numSegments(),
    r.bytes.size(), e, !r.pointOrder.empty(), arrayBytes, r.arrays);
  if (written.numPieces() > 1)
  {
    std::size_t stored = 0, largest = 0;
    for (std::size_t k = 0; k < written.numPieces(); ++k)
    {
      stored += written.piece(k).header().numPoints;
      largest = std::max(largest, written.piece(k).cells().numCells());
    }
    std::printf("pieces    %zu, each coded on its own: %zu points stored (%zu more than the input's, on "
                "the cuts), the largest piece %.2f times the mean number of cells\n",
      written.numPieces(), stored, stored - seq.numPoints,
      static_cast<double>(largest) * static_cast<double>(written.numPieces()) /
        static_cast<double>(std::max<std::size_t>(seq.cells.numCells(), 1)));
  }
  if (!r.pointsFrom.empty())
    std::printf("points    rebuilt from the array '%s' (reference coordinates + %s, within the target): "
                "the motion is stored once\n", r.pointsFrom.c_str(), r.pointsFrom.c_str());
  std::printf("time      read %.3f s, encode %.3f s (transform %.3f s, allocation %.3f s, the rest "
              "quantization and coding)\n",
    readTime, encodeTime, r.transformSeconds, r.allocationSeconds);
  return 0;
}

int decodeCommand(int argc, char** argv)
{
  const Args a = parseArgs(argc, argv, { "-o", "--level", "--max-memory", "--frames", "--threads" });
  if (a.positional.size() != 1 || !a.options.count("-o"))
  {
    throw UsageError(std::string("usage: ") + findCommand("decode")->usage);
  }
  const bool keepPieces = a.flags.count("--keep-pieces") > 0;
  if (!endsWith(lowered(a.options.at("-o")), ".pvd"))
  {
    throw UsageError("The output of 'twc decode' is a .pvd collection: name it OUT.pvd, not '" +
      a.options.at("-o") + "'.");
  }
  twc::DecoderOptions opt;
  if (a.options.count("--level"))
  {
    opt.detailLevels = toInteger(a.options.at("--level"), "level");
    if (opt.detailLevels < 0)
    {
      throw UsageError("The level must be 0 or more.");
    }
  }
  opt.maxMemory = maxMemory(a);
  applyThreads(a);
  twc::outputFolderOf(a.options.at("-o")); // before the work, not after
  const auto t0 = std::chrono::steady_clock::now();
  const twc::FileDecoder file(a.positional[0], opt.maxMemory);
  const std::size_t T = file.header().numFrames;
  std::size_t first = 0, last = T;
  if (a.options.count("--frames"))
  {
    // A:B as Python slices it: A to B-1, either end left open.
    const std::string& f = a.options.at("--frames");
    const std::size_t colon = f.find(':');
    if (colon == std::string::npos)
      throw UsageError("--frames takes A:B (time steps A to B-1), A: or :B, not '" + f + "'.");
    const std::string lo = f.substr(0, colon), hi = f.substr(colon + 1);
    const int A = lo.empty() ? 0 : toInteger(lo, "first time step");
    const int B = hi.empty() ? static_cast<int>(T) : toInteger(hi, "end of the time steps");
    if (A < 0 || (!hi.empty() && B <= A))
      throw UsageError("--frames " + f + " names no time step: give A:B with 0 <= A < B.");
    if (static_cast<std::size_t>(A) >= T)
      throw twc::Error("The file has " + std::to_string(T) + " time steps (0 to " +
        std::to_string(T - 1) + "); --frames " + f + " starts after them.");
    first = static_cast<std::size_t>(A);
    last = std::min(T, static_cast<std::size_t>(B));
  }
  // Segment by segment, as many at a time as there are threads (they are
  // decoded in parallel), each written before the next are decoded: the
  // memory is that of a few segments whatever the length of the file.
  const std::size_t s0 = file.segmentOf(first), s1 = file.segmentOf(last - 1) + 1;
  const std::size_t group = static_cast<std::size_t>(std::max(1, twc::threads()));
  twc::PVDWriter writer(a.options.at("-o"));
  std::size_t frames = 0;
  double decodeTime = 0;
  for (std::size_t k = s0; k < s1; k += group)
  {
    const twc::SegmentSpan& a0 = file.segment(k);
    const twc::SegmentSpan& a1 = file.segment(std::min(s1, k + group) - 1);
    const auto t1 = std::chrono::steady_clock::now();
    const std::size_t from = std::max(first, a0.first), to = std::min(last, a1.first + a1.frames);
    if (keepPieces && file.numPieces() > 1)
    {
      // Each piece as the file holds it, one part of the collection each.
      std::vector<twc::Sequence> pieces;
      for (std::size_t p = 0; p < file.numPieces(); ++p)
        pieces.push_back(file.piece(p).decodeFrames(from, to, opt).sequence);
      decodeTime += seconds(t1);
      writer.add(pieces);
      frames += pieces[0].numFrames;
      continue;
    }
    const twc::DecodeResult d = file.decodeFrames(from, to, opt);
    decodeTime += seconds(t1);
    writer.add(d.sequence);
    frames += d.sequence.numFrames;
  }
  if (frames == 0)
  {
    throw twc::Error("At the frame rate of --level " + a.options.at("--level") +
      " no decoded time step lies in --frames " + a.options.at("--frames") +
      ": ask for a wider range or more levels.");
  }
  writer.commit();
  std::printf("decoded   %s: %zu points, %zu time steps in %.3f s (%.3f s with writing)\n",
    a.positional[0].c_str(), static_cast<std::size_t>(file.header().numPoints), frames, decodeTime,
    seconds(t0));
  std::printf("output    %s\n", a.options.at("-o").c_str());
  return 0;
}

int infoCommand(int argc, char** argv)
{
  const Args a = parseArgs(argc, argv, { "--max-memory" });
  if (a.positional.size() != 1)
  {
    throw UsageError(std::string("usage: ") + findCommand("info")->usage);
  }
  const std::uint64_t limit = maxMemory(a);
  const std::vector<std::uint8_t> bytes = twc::readFileBytes(a.positional[0], limit);
  const twc::FileInfo info = twc::inspect(bytes.data(), bytes.size(), limit);
  const twc::Header& h = info.header;
  const double vt = static_cast<double>(h.numPoints) * static_cast<double>(h.numFrames);
  const twc::SubbandLayout layout(h.numFrames, h.levels);
  // Built in IO/Format (twcInfo), shared with the Python package's twc.info.
  const std::vector<twc::InfoRow> rows = twc::infoRows(info);
  if (a.json)
  {
    std::cout << twc::infoJson(info, a.positional[0]);
    return 0;
  }
  std::printf("file        %s (format %d.%d)\n", a.positional[0].c_str(), info.versionMajor,
    info.versionMinor);
  std::printf("dataset     %s, %s coordinates\n", kindName(h.kind),
    h.scalar == twc::ScalarKind::Float32 ? "float32" : "float64");
  std::printf("size        %llu points, %llu time steps (%g to %g), %zu cells\n",
    static_cast<unsigned long long>(h.numPoints), static_cast<unsigned long long>(h.numFrames),
    info.times.front(), info.times.back(), info.numCells);
  std::printf("wavelet     %s, %d levels\n", twc::schemeInfo(h.scheme).name, h.levels);
  if (info.renumbered)
  {
    std::printf("points      renumbered in traversal order (encoded with --renumber)\n");
  }
  std::printf("mesh        %s\n", info.mesh.c_str());
  if (!info.pointsFrom.empty())
    std::printf("points      rebuilt as the reference coordinates + the array '%s'\n", info.pointsFrom.c_str());
  if (info.pieces.size() > 1)
  {
    std::size_t stored = 0;
    for (const auto& p : info.pieces)
      stored += p.first;
    std::printf("pieces      %zu, each coded on its own, %zu points stored; %s\n", info.pieces.size(), stored,
      info.pieceMap ? "a piece map merges them into the dataset's points and cells"
                    : "without a piece map they follow each other");
  }
  if (info.segments.size() > 1)
  {
    // Each segment has its own steps (in its SEGM section).
    std::printf("segments    %zu of %llu time steps (the last %zu), each decodable on its own\n",
      info.segments.size(), static_cast<unsigned long long>(h.segmentFrames), info.segments.back().frames);
  }
  for (std::size_t b = 0; b < h.quantizers.size(); ++b)
  {
    std::printf("  band %-2zu   %4zu frames, steps x %.4g  y %.4g  z %.4g\n", b, layout.count[b],
      h.quantizers[b][0].step, h.quantizers[b][1].step, h.quantizers[b][2].step);
  }
  std::printf("total       %zu bytes, %.4f bits per vertex per frame\n", info.fileBytes,
    8.0 * info.fileBytes / vt);
  for (const twc::DataArray& d : info.arrays)
  {
    std::printf("array       %s: %s\n", twc::describeArray(d).c_str(), twc::describeCoding(d, info).c_str());
  }
  for (const twc::Block& b : info.blocks)
  {
    std::printf("block       %s: %s, %zu points, %zu cells\n", b.label().c_str(),
      b.kind == twc::DatasetKind::PolyData ? "polydata" : "unstructured grid", b.numPoints, b.numCells);
  }
  std::printf("%-56s %12s %10s\n", "section", "bytes", "bpvf");
  for (const twc::InfoRow& r : rows)
  {
    std::printf("%-56s %12zu %10.4f\n", r.name.c_str(), r.bytes, 8.0 * r.bytes / vt);
  }
  return 0;
}

int compareCommand(int argc, char** argv)
{
  const Args a = parseArgs(argc, argv, { "--animation", "--fps" });
  if (a.positional.size() != 2)
  {
    throw UsageError(std::string("usage: ") + findCommand("compare")->usage);
  }
  const twc::Sequence original = readInput(a.positional[0], a);
  twc::Sequence other;
  std::vector<std::size_t> frames;
  double bpvf = -1;
  if (endsWith(a.positional[1], ".twc"))
  {
    const std::vector<std::uint8_t> bytes = twc::readFileBytes(a.positional[1]);
    twc::DecodeResult d = twc::decode(bytes.data(), bytes.size());
    if (d.renumbered)
    {
      throw twc::Error(a.positional[1] + " was encoded with --renumber: its points are numbered in "
                                         "traversal order and cannot be matched to the original's "
                                         "(twc encode reported its error).");
    }
    other = std::move(d.sequence);
    frames = std::move(d.originalFrames);
    bpvf = twc::bitsPerVertexPerFrame(bytes.size(), other.numPoints, other.numFrames);
  }
  else
  {
    other = readInput(a.positional[1], a); // a partitioned series merged, as the original
    if (other.numFrames != original.numFrames)
    {
      frames = twc::matchFramesByTime(original.times, other.times);
    }
  }
  if (frames.size() == original.numFrames)
  {
    frames.clear(); // every frame, in order
  }
  const twc::ErrorStats e = twc::compareSequences(original, other, frames);
  const std::vector<twc::ArrayError> arrays = twc::compareArrays(original, other, frames);
  const auto list = [](const std::vector<double>& v, const char* sep) {
    std::string s;
    for (std::size_t c = 0; c < v.size(); ++c)
      s += (c ? sep : "") + number(v[c]);
    return s;
  };
  // Points are compared by their index: blocks of other sizes (a file of
  // another reading of the input) would compare unrelated points.
  const auto sizes = [](const twc::Sequence& s) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (const twc::Block& b : s.blocks)
      out.emplace_back(b.numPoints, b.numCells);
    return out;
  };
  const bool sameBlocks = sizes(original) == sizes(other);
  if (!sameBlocks)
  {
    std::fprintf(stderr,
      "twc compare: warning: %s has %zu blocks and %s %zu, or blocks of other sizes: the points "
      "are compared by their index, which may not pair the same points.\n",
      a.positional[0].c_str(), original.blocks.size(), a.positional[1].c_str(), other.blocks.size());
  }
  // The KG error of each block, against its own mean.
  std::vector<std::pair<std::string, double>> blockKG;
  if (sameBlocks && original.blocks.size() > 1)
  {
    for (const twc::Block& b : original.blocks)
    {
      if (b.numPoints > 0)
        blockKG.emplace_back(b.label(), twc::compareSequences(twc::blockPoints(original, b),
                                          twc::blockPoints(other, b), frames).kgError);
    }
  }
  if (a.json)
  {
    std::printf("{\n  \"points\": %zu,\n  \"frames\": %zu,\n  \"kg_error_percent\": %s,\n"
                "  \"rmse\": %s,\n  \"max_error\": %s,\n  \"max_error_relative_to_diagonal\": %s,\n"
                "  \"diagonal\": %s",
      e.points, e.frames, number(e.kgError).c_str(), number(e.rmse).c_str(),
      number(e.maxError).c_str(), number(e.maxErrorRelative()).c_str(), number(e.diagonal).c_str());
    if (bpvf >= 0)
    {
      std::printf(",\n  \"bpvf\": %s", number(bpvf).c_str());
    }
    if (!blockKG.empty())
    {
      std::printf(",\n  \"block_kg_error_percent\": {");
      for (std::size_t i = 0; i < blockKG.size(); ++i)
        std::printf("%s\"%s\": %s", i ? ", " : "", jsonEscaped(blockKG[i].first).c_str(), number(blockKG[i].second).c_str());
      std::printf("}");
    }
    std::printf(",\n  \"arrays\": [");
    for (std::size_t i = 0; i < arrays.size(); ++i)
    {
      const twc::ArrayError& x = arrays[i];
      std::printf("%s\n    {\"name\": \"%s\", \"association\": \"%s\", \"max_error\": [%s], \"rms_error\": [%s]}",
        i ? "," : "", jsonEscaped(x.name).c_str(),
        x.association == twc::DataArray::Association::Point ? "point" : "cell",
        list(x.maxError, ", ").c_str(), list(x.rmsError, ", ").c_str());
    }
    std::printf("%s]\n}\n", arrays.empty() ? "" : "\n  ");
    return 0;
  }
  std::printf("compared    %zu points x %zu time steps\n", e.points, e.frames);
  std::printf("KG error    %.4f %%\n", e.kgError);
  std::printf("RMSE        %.6g\n", e.rmse);
  std::printf("max error   %.6g (%.3g of the bounding-box diagonal %.6g)\n", e.maxError,
    e.maxErrorRelative(), e.diagonal);
  if (bpvf >= 0)
  {
    std::printf("rate        %.4f bits per vertex per frame (whole file)\n", bpvf);
  }
  for (const twc::ArrayError& x : arrays)
  {
    std::printf("array       %s (%s): max error %s, RMS error %s\n", x.name.c_str(),
      x.association == twc::DataArray::Association::Point ? "point" : "cell",
      list(x.maxError, " ").c_str(), list(x.rmsError, " ").c_str());
  }
  for (const auto& [label, kg] : blockKG)
  {
    std::printf("block KG    %.4f %%  %s\n", kg, label.c_str());
  }
  return 0;
}

int checkCommand(int argc, char** argv)
{
  const Args a = parseArgs(argc, argv, { "--animation", "--fps" });
  if (a.positional.size() != 1)
  {
    throw UsageError(std::string("usage: ") + findCommand("check")->usage);
  }
  const twc::Sequence seq = readInput(a.positional[0], a);
  std::vector<double> first(seq.valuesPerFrame());
  for (std::size_t v = 0; v < seq.numPoints; ++v)
    for (int c = 0; c < 3; ++c)
      first[3 * v + c] = seq.coordinate(0, v, c);
  const twc::MeshReport r = twc::checkMesh(
    seq.cells, seq.numPoints, first.data(), a.flags.count("--self-intersections") > 0);
  std::printf("input     %s: %zu points, %zu time steps, %zu cells (%s)\n", a.positional[0].c_str(),
    seq.numPoints, seq.numFrames, seq.cells.numCells(), kindName(seq.kind));
  std::fputs(r.describe().c_str(), stdout);
  std::vector<std::uint8_t> conn;
  const twc::ConnectivityChoice c = twc::encodeConnectivity(seq.cells, seq.numPoints, conn);
  const double perVertex = 8.0 / static_cast<double>(seq.numPoints);
  std::printf("Connectivity size: %s, %.3f bits per vertex (valence %s, general %.3f, zstd %.3f).\n",
    twc::connectivityCoderName(c.coder), c.bytes * perVertex,
    c.valenceBytes ? twc::formatNumber(c.valenceBytes * perVertex).c_str() : "does not apply",
    c.cellBytes * perVertex, c.zstdBytes * perVertex);
  return 0;
}

} // namespace

/// The overview, with every command's options.
void printOverview(std::FILE* out)
{
  std::fputs(Overview, out);
  for (const CommandHelp& c : Commands)
  {
    std::fprintf(out, "\n%s: %s", c.name, c.options);
  }
}

int main(int argc, char** argv)
{
  const std::string first = argc < 2 ? "" : argv[1];
  if (argc < 2 || first == "--help" || first == "-h" || first == "help")
  {
    printOverview(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (first == "--version" || first == "-V")
  {
    std::printf("twc %s (.twc format %d.%d)\n", TWC_VERSION, twc::format::VersionMajor,
      twc::format::VersionMinor);
    return 0;
  }
  const std::string command = argv[1];
  installSignalHandlers();
  try
  {
    int status = 2;
    if (command == "encode")
      status = encodeCommand(argc, argv);
    else if (command == "decode")
      status = decodeCommand(argc, argv);
    else if (command == "info")
      status = infoCommand(argc, argv);
    else if (command == "compare")
      status = compareCommand(argc, argv);
    else if (command == "check")
      status = checkCommand(argc, argv);
    else
    {
      std::fprintf(stderr, "twc: unknown command '%s' (see 'twc --help').\n", command.c_str());
      return 2;
    }
    // A signal that came while an output was being completed was held:
    // the output is whole, and the program now ends as the signal asks.
    if (const int signal = twc::interruptRequested())
    {
      std::fflush(stdout);
      std::signal(signal, SIG_DFL);
      std::raise(signal);
    }
    // The report is output too: `twc info x.twc --json > full-disk/info.json`
    // must not end with exit code 0.
    std::cout.flush();
    if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout)
    {
      std::fprintf(stderr, "twc %s: cannot write the report to standard output: %s.\n",
        command.c_str(), std::strerror(errno));
      return 1;
    }
    return status;
  }
  catch (const HelpRequested&)
  {
    const CommandHelp* c = findCommand(command);
    std::printf("usage: %s\n\n%s", c->usage, c->options);
    return 0;
  }
  catch (const UsageError& e)
  {
    std::fprintf(stderr, "twc %s: %s\n", command.c_str(), e.what());
    return 2;
  }
  catch (const twc::Interrupted& e)
  {
    // Cleaned up; now end as the signal would have, so that the shell and
    // scripts see an interrupted program (exit status 128 + signal).
    std::fprintf(stderr, "twc %s: %s\n", command.c_str(), e.what());
    std::signal(e.signal(), SIG_DFL);
    std::raise(e.signal());
    return 128 + e.signal();
  }
  catch (const std::bad_alloc&)
  {
    std::fprintf(stderr, "twc %s: out of memory.\n", command.c_str());
    return 1;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "twc %s: %s\n", command.c_str(), e.what());
    return 1;
  }
}
