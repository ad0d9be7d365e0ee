// SPDX-License-Identifier: BSD-3-Clause
// What `twc info --json` prints, built from twc::inspect's FileInfo: one
// implementation for the command-line tool and the Python package
// (twc.info), so that the two cannot drift apart.
#ifndef twcInfo_h
#define twcInfo_h

#include "twcCodec.h"

#include <cstddef>
#include <string>
#include <vector>

namespace twc
{

/// One row of the section table: the sections grouped as users think of them
/// (bands named by level, the connectivity by its coder, arrays described).
struct InfoRow
{
  std::string name;
  std::size_t bytes = 0;
};

/// The section rows, the container's own bytes (preamble and section
/// headers) last as "container framing", so that the rows add up to the file.
std::vector<InfoRow> infoRows(const FileInfo& info);

/// "name (point, 3 x float32, time-varying)".
std::string describeArray(const DataArray& array);
/// How the file holds it: "exact, 1234 bytes, 2.5 bits per value" or
/// "within abs 0.01 (max error 0.0099), ...".
std::string describeCoding(const DataArray& array, const FileInfo& info);
/// Values the array holds in the file (tuples x components x frames).
double storedValues(const DataArray& array, const FileInfo& info);

/// The JSON object `twc info --json` prints (with a final newline). `file`
/// is the "file" member; it is left out when empty (bytes in memory).
std::string infoJson(const FileInfo& info, const std::string& file = {});

} // namespace twc

#endif
