#!/usr/bin/env python3
"""Counts the pixels of two PNG files of the same size that differ by more than 8/255 in some
channel (solidray compare's bar). Pure Python, 8-bit RGB(A) or grey PNGs without interlacing.
  pngdiff.py A.png B.png"""
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    pos, idat = 8, b""
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8:
                sys.exit(f"{path}: only 8-bit PNGs are read")
        elif kind == b"IDAT":
            idat += body
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    raw, stride = zlib.decompress(idat), width * channels
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):  # undo the row filter
            a = line[x - channels] if x >= channels else 0
            b, c = prev[x], prev[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + a) & 255
            elif kind == 2:
                line[x] = (line[x] + b) & 255
            elif kind == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * channels:x * channels + min(channels, 3)]) for x in range(width)])
        prev = line
    return rows


def main():
    a, b = read_png(sys.argv[1]), read_png(sys.argv[2])
    if len(a) != len(b) or len(a[0]) != len(b[0]):
        sys.exit("the images differ in size")
    count = sum(1 for ra, rb in zip(a, b) for pa, pb in zip(ra, rb)
                if max(abs(x - y) for x, y in zip(pa, pb)) > 8)
    print(count)


if __name__ == "__main__":
    main()
