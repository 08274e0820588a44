#!/usr/bin/env python3
"""Writes the small test images of tests/scenes/images/ (run from the repository root):
PNGs of each kind POV-Ray decodes differently (8-bit RGB, RGBA, 8- and 16-bit grey, a palette
with transparent entries, 16-bit RGB, gAMA-tagged), plus copies in other formats made with
oiiotool. Pure Python for the PNGs so that every byte is known."""
import struct
import subprocess
import zlib

OUT = "tests/scenes/images/"


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(path, width, height, bit_depth, colour_type, rows, extra=b""):
    raw = b"".join(b"\0" + r for r in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    with open(OUT + path, "wb") as f:
        f.write(data)


W, H = 8, 6


def rgb(x, y):
    return (x * 255 // (W - 1), y * 255 // (H - 1), ((x + y) % 3) * 120)


png("rgb8.png", W, H, 8, 2, [bytes(c for x in range(W) for c in rgb(x, y)) for y in range(H)])
png("rgba8.png", W, H, 8, 6,
    [bytes(c for x in range(W) for c in rgb(x, y) + ((x * 36) % 256,)) for y in range(H)])
png("gray8.png", W, H, 8, 0, [bytes((x * 32 + y * 8) % 256 for x in range(W)) for y in range(H)])
png("gray16.png", W, H, 16, 0,
    [b"".join(struct.pack(">H", (x * 8191 + y * 1234) % 65536) for x in range(W)) for y in range(H)])
png("rgb16.png", W, H, 16, 2,
    [b"".join(struct.pack(">HHH", *(min(65535, v * 257 + x) for v in rgb(x, y))) for x in range(W)) for y in range(H)])
palette = bytes([255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 0, 20, 20, 20, 200, 100, 50])
trns = bytes([255, 128, 255, 0])
png("palette.png", W, H, 8, 3, [bytes((x + y) % 6 for x in range(W)) for y in range(H)],
    chunk(b"PLTE", palette) + chunk(b"tRNS", trns))
png("gamma22.png", W, H, 8, 2, [bytes(c for x in range(W) for c in rgb(x, y)) for y in range(H)],
    chunk(b"gAMA", struct.pack(">I", 45455)))
# A height field: a 16-bit grey dome, and the same heights in an 8-bit RGB file (red high byte,
# green low byte, POV-Ray's rule for 8-bit colour height fields).
HW, HH = 17, 13
heights = [[int(65535 * max(0.0, 1.0 - ((x - 8) ** 2 / 64.0 + (y - 6) ** 2 / 36.0))) for x in range(HW)]
           for y in range(HH)]
png("dome16.png", HW, HH, 16, 0, [b"".join(struct.pack(">H", h) for h in row) for row in heights])
png("dome_rg.png", HW, HH, 8, 2, [bytes(c for h in row for c in (h >> 8, h & 255, 0)) for row in heights])


def gif(path, width, height, pixels):
    """A GIF with a global palette of the distinct colours; LZW codes all 9 bits wide (a clear
    code starts the stream and the table never grows past 512)."""
    colours = sorted(set(pixels))
    index = {c: i for i, c in enumerate(colours)}
    table = b"".join(bytes(c) for c in colours) + bytes(3 * (256 - len(colours)))
    codes = [256] + [index[p] for p in pixels] + [257]
    bits, nbits, out = 0, 0, bytearray()
    for c in codes:
        bits |= c << nbits
        nbits += 9
        while nbits >= 8:
            out.append(bits & 255)
            bits >>= 8
            nbits -= 8
    if nbits:
        out.append(bits & 255)
    blocks = b"".join(bytes([len(out[i:i + 255])]) + bytes(out[i:i + 255]) for i in range(0, len(out), 255))
    data = (b"GIF87a" + struct.pack("<HHBBB", width, height, 0xF7, 0, 0) + table +
            b"," + struct.pack("<HHHHB", 0, 0, width, height, 0) + bytes([8]) + blocks + b"\0;")
    with open(OUT + path, "wb") as f:
        f.write(data)


gif("rgb8.gif", W, H, [rgb(x, y) for y in range(H) for x in range(W)])
for ext in ["jpg", "tga", "ppm", "tif", "exr", "hdr"]:
    subprocess.run(["oiiotool", OUT + "rgb8.png", "-o", OUT + "rgb8." + ext], check=True)
subprocess.run(["oiiotool", OUT + "gray8.png", "-o", OUT + "gray8.pgm"], check=True)
