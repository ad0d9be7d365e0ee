#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Writes the hand-made reproducers of README.md's findings into the
folders beside this script (the fuzzers' own reproducers are kept as they
wrote them). Run with /usr/bin/python3; the files are checked in, this only
says how they were made."""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def varint(v):
    out = bytearray()
    while v >= 0x80:
        out.append((v & 0x7F) | 0x80)
        v >>= 7
    out.append(v)
    return bytes(out)


def section(tag, payload):
    head = tag.encode() + struct.pack("<Q", len(payload))
    return head + struct.pack("<I", zlib.crc32(head + payload)) + payload


def twc_file(points, conn):
    """A file of `points` points, one frame, no levels, the given CONN payload
    and an empty band (docs/FORMAT.md)."""
    pre = b"\x89TWC\r\n\x1a\n" + struct.pack("<HH", 1, 0)
    pre += struct.pack("<I", zlib.crc32(pre))
    head = bytes([0, 0, 2, 0]) + struct.pack("<QQ", points, 1) + struct.pack("<dd", 1.0, 0.0) * 3
    return (pre + section("HEAD", head) + section("TIME", struct.pack("<d", 0.0)) + section("CONN", conn)
            + section("BAND", bytes([0, 0, 0, 0, 0])) + section("TEND", b""))


def write(target, name, data):
    os.makedirs(os.path.join(HERE, target), exist_ok=True)
    with open(os.path.join(HERE, target, name), "wb") as f:
        f.write(data)


# decodeValence: 3 points, 1 cell, 3 vertices, 1e9 faces declared for a
# 100 kB valence stream of zeros (the size checks allow 4 faces a decision,
# 2600 decisions a byte): the traversal reserved 12 GB before decoding.
n = 100000
valence = (bytes([1]) + varint(3) + varint(1) + varint(3) + varint(0) + varint(10 ** 9) + varint(1)
           + varint(n) + varint(0) + varint(0) + bytes(n))
write("fuzz_valence", "valence-faces-reserve", struct.pack("<I", 3) + valence)
write("fuzz_connectivity", "valence-faces-reserve", struct.pack("<I", 3) + bytes([1]) + valence)
write("fuzz_decode", "valence-faces-reserve.twc", twc_file(3, bytes([1]) + valence))
write("fuzz_inspect", "valence-faces-reserve.twc", twc_file(3, bytes([1]) + valence))

# decodeCells: 1 cell with 3e8 point ids declared for a 120 kB stream: the
# cells were allocated (2.4 GB of ids) before decoding.
n = 120000
cells = varint(1) + varint(3 * 10 ** 8) + varint(1) + varint(n) + bytes(n)
write("fuzz_cells", "cells-ids-allocation", struct.pack("<I", 1) + cells)
write("fuzz_connectivity", "cells-ids-allocation", struct.pack("<I", 1) + bytes([2]) + cells)
write("fuzz_decode", "cells-ids-allocation.twc", twc_file(1, bytes([2]) + cells))
write("fuzz_inspect", "cells-ids-allocation.twc", twc_file(1, bytes([2]) + cells))

# analyzeForValence (fuzz_cells' own find, valence-analysis-moved-message):
# cells for which the valence coder's analysis words its refusal from the
# Prepared it has just moved away (argument evaluation order), a null
# access with clang. Reached from twc::inspect of a file with these cells.
with open(os.path.join(HERE, "fuzz_cells", "valence-analysis-moved-message"), "rb") as f:
    found = f.read()
points, = struct.unpack_from("<I", found)
write("fuzz_inspect", "valence-analysis-moved-message.twc", twc_file(points, bytes([2]) + found[4:]))
write("fuzz_connectivity", "valence-analysis-moved-message", found[:4] + bytes([2]) + found[4:])
