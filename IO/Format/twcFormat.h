// SPDX-License-Identifier: BSD-3-Clause
// Every number the .twc format writes is defined here, once (as draco keeps
// its in compression_shared.h). docs/FORMAT.md describes the layout in words.
#ifndef twcFormat_h
#define twcFormat_h

#include <cstddef>
#include <cstdint>

namespace twc
{
namespace format
{

/// 8 bytes, PNG-style: a high byte to catch 7-bit transfers, the name, CR LF
/// to catch line-ending conversion, ^Z to stop DOS `type`, LF.
constexpr std::uint8_t Magic[8] = { 0x89, 'T', 'W', 'C', 0x0D, 0x0A, 0x1A, 0x0A };
/// The newest version this code writes and reads. Files of one time segment
/// are written as 1.0, byte for byte as before segments existed, so that
/// older readers keep reading them; files of several segments are 2.0.
constexpr std::uint16_t VersionMajor = 5; ///< a reader refuses majors it does not know; 3: lossy arrays, 4: pieces, 5: grouped bands
constexpr std::uint16_t VersionMinor = 0; ///< additions a 2.x reader may skip
constexpr std::uint16_t OldestMajor = 1;  ///< still read: one segment, quantizers in HEAD

/// Sections follow the 16-byte preamble (magic, major u16, minor u16, CRC-32
/// of those 12 bytes): each is tag (u32), payload size (u64), CRC-32 of the
/// payload (u32), payload. All integers little-endian.
constexpr std::size_t PreambleSize = 16;
constexpr std::size_t SectionHeaderSize = 16;

constexpr std::uint32_t makeTag(char a, char b, char c, char d)
{
  return std::uint32_t(std::uint8_t(a)) | std::uint32_t(std::uint8_t(b)) << 8 |
    std::uint32_t(std::uint8_t(c)) << 16 | std::uint32_t(std::uint8_t(d)) << 24;
}
constexpr std::uint32_t TagHeader = makeTag('H', 'E', 'A', 'D');       ///< first, once
constexpr std::uint32_t TagTimes = makeTag('T', 'I', 'M', 'E');        ///< once
constexpr std::uint32_t TagConnectivity = makeTag('C', 'O', 'N', 'N'); ///< once
constexpr std::uint32_t TagBand = makeTag('B', 'A', 'N', 'D');         ///< one per subband, coarse to fine
constexpr std::uint32_t TagArray = makeTag('A', 'R', 'R', 'Y');        ///< one per data array, after the bands
constexpr std::uint32_t TagEnd = makeTag('T', 'E', 'N', 'D');          ///< last; 2.x: the INDX offset
constexpr std::uint32_t TagSegment = makeTag('S', 'E', 'G', 'M'); ///< 2.x: one per time segment
constexpr std::uint32_t TagIndex = makeTag('I', 'N', 'D', 'X');   ///< 2.x: where the segments are
constexpr std::uint32_t TagDisplacement = makeTag('D', 'I', 'S', 'P'); ///< 3.x: points = reference + an array
constexpr std::uint32_t TagBlocks = makeTag('B', 'L', 'K', 'S');  ///< 3.x: the block table of a composite input, after CONN
/// 4.x, a file of several spatial pieces (twcPieces.h): one PIEC section per
/// piece (its payload a complete 1.x-3.x file), the piece map, the table.
constexpr std::uint16_t PiecesMajor = 4;
constexpr std::uint32_t TagPiece = makeTag('P', 'I', 'E', 'C');
constexpr std::uint32_t TagPieceMap = makeTag('P', 'M', 'A', 'P');
constexpr std::uint32_t TagPieceTable = makeTag('P', 'T', 'A', 'B');

/// HEAD payload size: kind u8, scalar u8, scheme u8, levels u8, points u64,
/// frames u64, then per band and coordinate a step (f64) and an offset (f64).
constexpr std::size_t HeaderFixedSize = 4 + 8 + 8;
constexpr std::size_t HeaderPerQuantizer = 16;
/// 2.x HEAD: kind, scalar, scheme, levels (of a full segment), points u64,
/// frames u64, segment length u64; the quantizers live in each segment.
constexpr std::size_t HeaderSegmentedSize = HeaderFixedSize + 8;
/// 2.x TEND payload: the offset of the INDX section's header (u64).
constexpr std::size_t EndPayloadSize = 8;
/// 2.x INDX payload: varint segments, then per segment its section's offset,
/// payload size, first frame and frames (u64 each); then the TIME section's offset.
constexpr std::size_t IndexEntrySize = 32;

/// Limits a decoder checks before allocating anything.
constexpr std::uint64_t MaxPoints = std::uint64_t(1) << 32;
constexpr std::uint64_t MaxFrames = std::uint64_t(1) << 24;
constexpr std::uint64_t MaxValues = std::uint64_t(1) << 36; ///< 3 V T coordinates
constexpr int MaxLevels = 24;

/// CONN payload: coder id (u8), then that coder's data.
enum class ConnectivityCoder : std::uint8_t
{
  Zstd = 0,    ///< delta + varint streams, zstd (docs/FORMAT.md)
  Valence = 1, ///< Touma-Gotsman valence coder with repairs (docs/CONNECTIVITY.md)
  Cells = 2,   ///< general cell coder, any cell types (docs/CONNECTIVITY.md)
};

/// BAND payload: band index (u8), coding (u8), a u8 per coordinate (1 = coded,
/// 0 = all indices zero), then one arithmetic-coded stream to the end.
enum class BandCoding : std::uint8_t
{
  Contextual = 0, ///< the paper's: point order, vertex differences for band 0, contexts
  Mesh = 1,       ///< mesh coding order, predictions and contexts from mesh neighbours
  /// 2.x: as 0 and 1, every model learning as a count at first (BitModel::warm)
  ContextualCounted = 2,
  MeshCounted = 3,
  /// 5.x: mesh coding order and predictors, the residuals coded in groups
  /// with multi-symbol models, a stream per coordinate (twcGroupCoder.h)
  Grouped = 4,
};
/// 5.x, a file of the 2.x/3.x layout whose geometry bands may use
/// BandCoding::Grouped (written for every mesh-coded geometry, however many
/// segments: a one-segment file is a 5.0 file of one segment).
constexpr std::uint16_t GroupedMajor = 5;
/// The coding's bits: 1 mesh, 2 counted models.
constexpr std::uint8_t BandCodingMeshBit = 1;
constexpr std::uint8_t BandCodingCountedBit = 2;
constexpr std::size_t BandPreambleSize = 5;

} // namespace format
} // namespace twc

#endif
