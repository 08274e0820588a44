#!/usr/bin/env python3
"""Measure POV-Ray 3.7's spectral hue integral (the colour its dispersion gives each wavelength band).

With `dispersion`, POV-Ray splits a refracted ray into `dispersion_samples` bands of equal width over
380-730 nm; band i is traced with its own index of refraction and its colour is weighed by the
band's hue, the difference of a cumulative hue curve H(wavelength) over the band's two edges times
the number of bands. This script measures H at every 5 nm (the bands of 70 samples) from the
installed `povray`, without reading anything from POV-Ray's source but the band layout:

  A 1x1 camera ray enters a glass half-space at 40 degrees (ior 1.5, dispersion 1.2, 70 samples);
  each band refracts to its own point of a plane behind, which is black left of a step and white
  right of it. With the step between bands k-1 and k, the pixel is (sum of the hues of bands >= k)
  / 70 = H(730) - H(380 + 5k). One render per k, 16-bit linear PNG.

Usage: tools/dispersion/measure_hue.py [--out render/spectral_hue.inc]
Prints the table and writes it as a C++ initializer list (71 rows of r, g, b, H(380) = 0).
"""

import argparse
import math
import os
import struct
import subprocess
import sys
import tempfile
import zlib

BANDS = 70
IOR = 1.5
DISPERSION = 1.2
ANGLE = math.radians(40.0)
TARGET_Z = 20.0


def f32(x):
    return struct.unpack("f", struct.pack("f", x))[0]


def band_ior(i):
    # POV-Ray's band layout: wavelength and width kept in single precision.
    wavelength = f32(380.0 + 350.0 * ((i + 0.5) / BANDS))
    ratio = 1.0 / IOR
    return ratio * (1.0 / DISPERSION) ** (-(wavelength - 555.0) / 350.0)


def band_x(i):
    # Refraction of the ray (0, 0, 1) at the plane through the origin with normal n (toward the camera).
    n = (-math.sin(ANGLE), 0.0, -math.cos(ANGLE))
    d = (0.0, 0.0, 1.0)
    eta = band_ior(i)
    c = -sum(a * b for a, b in zip(d, n))
    k = 1.0 + eta * eta * (c * c - 1.0)
    t = eta * c - math.sqrt(k)
    r = [eta * d[j] + t * n[j] for j in range(3)]
    return r[0] / r[2] * TARGET_Z


def scene(step_x, white_right):
    return f"""#version 3.7;
global_settings {{ assumed_gamma 1.0 max_trace_level 5 }}
camera {{ location <0, 0, -1> direction z up y right x look_at <0, 0, 0> }}
plane {{ <{-math.sin(ANGLE)!r}, 0, {-math.cos(ANGLE)!r}>, 0
  pigment {{ rgbf 1 }} finish {{ ambient 0 diffuse 0 }}
  interior {{ ior {IOR} dispersion {DISPERSION} dispersion_samples {BANDS} }} }}
plane {{ z, {TARGET_Z} pigment {{ object {{ box {{ <{step_x!r}, -1e4, {TARGET_Z - 1}>, <1e4, 1e4, {TARGET_Z + 1}> }}
  color rgb {0 if white_right else 1} color rgb {1 if white_right else 0} }} }} finish {{ ambient 1 diffuse 0 }} }}
"""


def read_png16(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, depth, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, _, depth, ctype = struct.unpack(">IIBB", body[:10])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    assert width == 1 and depth == 16 and ctype in (2, 6), (width, depth, ctype)
    raw = zlib.decompress(idat)
    assert raw[0] == 0, "unexpected PNG filter"
    return [v / 65535.0 for v in struct.unpack(">HHH", raw[1:7])]


def render(step_x, white_right, tmp):
    pov = os.path.join(tmp, "hue.pov")
    png = os.path.join(tmp, "hue.png")
    with open(pov, "w") as f:
        f.write(scene(step_x, white_right))
    subprocess.run(["povray", "+I" + pov, "+O" + png, "+W1", "+H1", "-A", "-D", "+FN16", "File_Gamma=1.0",
                    "-GA"], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp)
    return read_png16(png)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    xs = [band_x(i) for i in range(BANDS)]
    assert all(b > a for a, b in zip(xs, xs[1:])) or all(b < a for a, b in zip(xs, xs[1:]))
    increasing = xs[1] > xs[0]
    sign = 1.0 if increasing else -1.0
    with tempfile.TemporaryDirectory() as tmp:
        # The step between bands k-1 and k, white on the side of bands k and up.
        values = []
        for k in range(BANDS + 1):
            if k == 0:
                step = xs[0] - sign
            elif k == BANDS:
                step = xs[-1] + sign
            else:
                step = (xs[k - 1] + xs[k]) / 2
            values.append(render(step, increasing, tmp))
    total = values[0]
    table = [[total[c] - values[k][c] for c in range(3)] for k in range(BANDS + 1)]
    for k, row in enumerate(table):
        print(f"{380 + 5 * k} nm: {row[0]:.5f} {row[1]:.5f} {row[2]:.5f}")
    if args.out:
        with open(args.out, "w") as f:
            f.write("// POV-Ray 3.7's cumulative spectral hue H(380 + 5k nm) - H(380), k = 0..70, measured from\n")
            f.write("// the installed povray by tools/dispersion/measure_hue.py (16-bit renders: +-1/65535).\n")
            for row in table:
                f.write("    {%.5f, %.5f, %.5f},\n" % tuple(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
