#!/usr/bin/env python3
"""Derives the entries of POV-Ray's fractal default colour map from probe_default_map.sh's samples
(stdin: "V R G B" lines at V = 0, 0.001, ... 1): the map is piecewise linear, so an entry sits
wherever the slope between samples changes; a jump (a step within one sample) gives two entries at
the same value. Prints "value R G B" per entry, colours rounded to 3 decimals."""
import sys

rows = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
v = [r[0] for r in rows]
c = [r[1:] for r in rows]
def slope(i):  # colour change from sample i to i + 1
    return tuple(c[i + 1][k] - c[i][k] for k in range(3))
def same(a, b, tol=2e-5):
    return all(abs(x - y) <= tol for x, y in zip(a, b))
entries = [(v[0], c[0])]
i = 0
while i < len(rows) - 1:
    s = slope(i)
    j = i + 1
    while j < len(rows) - 1 and same(slope(j), s):
        j += 1
    # samples i..j lie on one line; the knot where the next segment starts is at j
    if j < len(rows) - 1 and not same(slope(j), slope(j - 1)) and j + 1 < len(rows) - 1 and not same(slope(j + 1), slope(j)):
        # one odd step between two lines: a jump between samples j and j+1; extend both lines
        pass
    entries.append((v[j], c[j]))
    i = j
for value, col in entries:
    print("%.4f %.3f %.3f %.3f" % (value, col[0], col[1], col[2]))
