"""What the example scripts that embed their images share: an 8-bit RGB PNG written without
an imaging library, and a data: URI for embedded bytes."""
import base64, struct, zlib


def png(width, height, rows):
    """An 8-bit RGB PNG; rows: height lists of width (r, g, b)."""
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in rows)
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def uri(mime, data):
    return "data:" + mime + ";base64," + base64.b64encode(data).decode()
