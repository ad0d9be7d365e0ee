// SPDX-License-Identifier: BSD-3-Clause
#include "twcInfo.h"

#include "twcConnectivityCoder.h"
#include "twcContainer.h"
#include "twcLifting.h"

#include <cstdio>
#include <cmath>
#include <sstream>

namespace twc
{
namespace
{

std::string jsonString(const std::string& s)
{
  std::string o = "\"";
  for (char c : s)
  {
    if (c == '"' || c == '\\')
    {
      o += '\\';
      o += c;
    }
    else if (static_cast<unsigned char>(c) < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    }
    else
    {
      o += c;
    }
  }
  return o + "\"";
}

std::string number(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

const char* kindName(DatasetKind k)
{
  return k == DatasetKind::PolyData ? "polydata" : "unstructured grid";
}

const char* typeName(int vtkType)
{
  switch (vtkType)
  {
    case 2: return "char";
    case 3: return "uint8";
    case 15: return "int8";
    case 4: return "int16";
    case 5: return "uint16";
    case 6: return "int32";
    case 7: return "uint32";
    case 10: return "float32";
    case 11: return "float64";
    case 12: return "id";
    case 8: case 16: return "int64";
    case 9: case 17: return "uint64";
    default: return "?";
  }
}

} // namespace

std::string describeArray(const DataArray& d)
{
  return d.name + " (" + (d.association == DataArray::Association::Point ? "point" : "cell") +
    ", " + std::to_string(d.components) + " x " + typeName(d.vtkType) +
    (d.timeVarying ? ", time-varying)" : ")");
}

double storedValues(const DataArray& d, const FileInfo& info)
{
  const double tuples = static_cast<double>(
    d.association == DataArray::Association::Point ? info.header.numPoints : info.numCells);
  return tuples * d.components * (d.timeVarying ? static_cast<double>(info.header.numFrames) : 1.0);
}

std::string describeCoding(const DataArray& d, const FileInfo& info)
{
  const double values = storedValues(d, info);
  char rate[64];
  std::snprintf(rate, sizeof rate, "%.4g bits per value", values > 0 ? 8.0 * d.coding.bytes / values : 0.0);
  std::string s = (d.coding.lossy ? "lossy" : "exact") + std::string(", ") +
    std::to_string(d.coding.bytes) + " bytes, " + rate;
  if (d.coding.lossy)
  {
    std::string bound, reached;
    for (std::size_t c = 0; c < d.coding.bound.size(); ++c)
    {
      bound += (c ? " " : "") + formatNumber(d.coding.bound[c]);
      reached += (c ? " " : "") + formatNumber(d.coding.maxError[c]);
    }
    s += "; bound " + bound + ", max error " + reached;
  }
  return s;
}

std::vector<InfoRow> infoRows(const FileInfo& info)
{
  const Header& h = info.header;
  const SubbandLayout layout(h.numFrames, h.levels);
  std::vector<InfoRow> rows;
  std::size_t payload = 0;
  int band = 0;
  std::size_t array = 0, segment = 0;
  for (const Section& s : info.sections)
  {
    std::string name = tagName(s.tag);
    if (name == "ARRY" && array < info.arrays.size())
    {
      name = "ARRY " + describeArray(info.arrays[array++]);
    }
    if (name == "BLKS")
    {
      name = "BLKS (" + std::to_string(info.blocks.size()) + " blocks)";
    }
    if (name == "DISP")
    {
      name = "DISP (points = reference + " + info.pointsFrom + ")";
    }
    if (name == "CONN")
    {
      name = std::string("CONN (") + connectivityCoderName(connectivityCoderOf(s.data, s.size)) + ")";
    }
    if (name == "BAND")
    {
      name = band == 0 ? "BAND 0 (approximation, level " + std::to_string(h.levels) + ")"
                       : "BAND " + std::to_string(band) + " (detail, level " +
          std::to_string(layout.levelOfBand(band)) + ")";
      ++band;
    }
    if (name == "SEGM" && segment < info.segments.size())
    {
      const SegmentSpan& g = info.segments[segment++];
      name = "SEGM " + std::to_string(segment - 1) + " (time steps " + std::to_string(g.first) +
        " to " + std::to_string(g.first + g.frames - 1) + ", " + std::to_string(g.levels) + " levels)";
    }
    rows.push_back({ name, s.size });
    payload += s.size;
  }
  rows.push_back({ "container framing", info.fileBytes - payload });
  return rows;
}

std::string infoJson(const FileInfo& info, const std::string& file)
{
  const Header& h = info.header;
  const double vt = static_cast<double>(h.numPoints) * static_cast<double>(h.numFrames);
  const std::vector<InfoRow> rows = infoRows(info);
  std::ostringstream o;
  o << "{\n  ";
  if (!file.empty())
  {
    o << "\"file\": " << jsonString(file) << ",\n  ";
  }
  o << "\"format\": \"" << info.versionMajor << "." << info.versionMinor
    << "\",\n  \"bytes\": " << info.fileBytes << ",\n  \"bpvf\": " << number(8.0 * info.fileBytes / vt)
    << ",\n  \"dataset\": " << jsonString(kindName(h.kind)) << ",\n  \"precision\": "
    << jsonString(h.scalar == ScalarKind::Float32 ? "float32" : "float64")
    << ",\n  \"points\": " << h.numPoints << ",\n  \"time_steps\": " << h.numFrames
    << ",\n  \"cells\": " << info.numCells
    << ",\n  \"renumbered\": " << (info.renumbered ? "true" : "false")
    << ",\n  \"points_from\": " << (info.pointsFrom.empty() ? std::string("null") : jsonString(info.pointsFrom))
    << ",\n  \"mesh\": " << jsonString(info.mesh)
    << ",\n  \"wavelet\": " << jsonString(schemeInfo(h.scheme).name)
    << ",\n  \"levels\": " << h.levels << ",\n  \"time_range\": [" << number(info.times.front())
    << ", " << number(info.times.back()) << "],\n  \"steps\": [";
  for (std::size_t b = 0; b < h.quantizers.size(); ++b)
  {
    o << (b ? ", " : "") << "[" << number(h.quantizers[b][0].step) << ", "
      << number(h.quantizers[b][1].step) << ", " << number(h.quantizers[b][2].step) << "]";
  }
  o << "],\n  \"segments\": " << info.segments.size()
    << ",\n  \"segment_frames\": " << (h.segmentFrames ? h.segmentFrames : h.numFrames);
  o << ",\n  \"pieces\": [";
  for (std::size_t k = 0; k < info.pieces.size(); ++k)
    o << (k ? ", " : "") << "{\"points\": " << info.pieces[k].first << ", \"cells\": " << info.pieces[k].second << "}";
  o << "],\n  \"piece_map\": " << (info.pieceMap ? "true" : "false");
  o << ",\n  \"arrays\": [";
  for (std::size_t i = 0; i < info.arrays.size(); ++i)
  {
    const DataArray& d = info.arrays[i];
    const double values = storedValues(d, info);
    o << (i ? ",\n" : "\n") << "    {\"name\": " << jsonString(d.name) << ", \"association\": \""
      << (d.association == DataArray::Association::Point ? "point" : "cell") << "\", \"type\": \""
      << typeName(d.vtkType) << "\", \"components\": " << d.components
      << ", \"time_varying\": " << (d.timeVarying ? "true" : "false") << ", \"coding\": \""
      << (d.coding.lossy ? "lossy" : "lossless") << "\", \"bytes\": " << d.coding.bytes
      << ", \"bits_per_value\": " << number(values > 0 ? 8.0 * d.coding.bytes / values : 0.0);
    if (d.coding.lossy)
    {
      o << ", \"bound\": [";
      for (std::size_t c = 0; c < d.coding.bound.size(); ++c)
        o << (c ? ", " : "") << number(d.coding.bound[c]);
      o << "], \"max_error\": [";
      for (std::size_t c = 0; c < d.coding.maxError.size(); ++c)
        o << (c ? ", " : "") << number(d.coding.maxError[c]);
      o << "]";
    }
    o << "}";
  }
  o << (info.arrays.empty() ? "]" : "\n  ]");
  o << ",\n  \"blocks\": [";
  for (std::size_t i = 0; i < info.blocks.size(); ++i)
  {
    const Block& b = info.blocks[i];
    o << (i ? ",\n" : "\n") << "    {\"path\": [";
    for (std::size_t k = 0; k < b.path.size(); ++k)
      o << (k ? ", " : "") << jsonString(b.path[k]);
    o << "], \"piece\": ";
    if (b.piece == Block::NoPiece)
      o << "null";
    else
      o << b.piece;
    o << ", \"kind\": \"" << (b.kind == DatasetKind::PolyData ? "polydata" : "unstructured grid")
      << "\", \"points\": " << b.numPoints << ", \"cells\": " << b.numCells << ", \"arrays\": [";
    for (std::size_t k = 0; k < b.arrays.size(); ++k)
      o << (k ? ", " : "") << "{\"name\": " << jsonString(b.arrays[k].name) << ", \"association\": \""
        << (b.arrays[k].association == 0 ? "point" : "cell") << "\", \"global_ids\": "
        << (b.arrays[k].globalIds ? "true" : "false") << "}";
    o << "]}";
  }
  o << (info.blocks.empty() ? "]" : "\n  ]");
  o << ",\n  \"sections\": [";
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    o << (i ? ",\n" : "\n") << "    {\"name\": " << jsonString(rows[i].name)
      << ", \"bytes\": " << rows[i].bytes << ", \"bpvf\": " << number(8.0 * rows[i].bytes / vt)
      << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

} // namespace twc
