#!/usr/bin/env python3
"""Writes the binary reproducers of tests/hostile_scene_test.cpp (committed; rerun to refresh).

huge_12000_png.bin: a valid 1-bit greyscale PNG of 12000 x 12000 pixels (about 18 KB) that an
8-bit decoder expands to 144 MB; the loader must refuse it from its header. (Not named .png: the
repository ignores *.png; the test copies it to huge_12000.png.)
"""
import struct
import zlib


def chunk(kind, data):
    c = struct.pack(">I", len(data)) + kind + data
    return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(width, height, bit_depth, colour_type, row_bytes):
    raw = b"".join(b"\0" + bytes(row_bytes) for _ in range(height))
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) +
            chunk(b"IEND", b""))


with open("huge_12000_png.bin", "wb") as f:
    f.write(png(12000, 12000, 1, 0, 1500))
