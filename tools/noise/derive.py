#!/usr/bin/env python3
"""Derive POV-Ray's lattice-noise value table by measuring the installed `povray`.

POV-Ray's noise_generator 1 and 2 (and the vector noise DNoise) sum, over the 8 corners of the
unit cell around p, a smoothstep weight times a linear term

    0.5 * R[k] + R[k+1] * dx + R[k+2] * dy + R[k+3] * dz     (DNoise component a: k + 4a)

where (dx, dy, dz) is p minus the corner and k = hash(corner) & 0xFF indexes a table R of 267
numbers. The hash is a permutation of 0..4095 shuffled by POV's linear congruential generator
(the same generator `rand` is built on); R is what this script measures. Everything is linear in
R, so the probes' outputs give one linear equation per sample, solved by least squares. The
hypothesis for the hash is confirmed when the fit leaves no residual.

Usage: tools/noise/derive.py [--out render/noise_table.inc]
Runs the probe scenes in tools/noise/probes/ with `povray` in a temporary folder, prints the fit
statistics and writes the table as a C++ initializer list with a header saying how it was made.
It also checks, against povray, the parts that need no measured data: noise_generator 3 (tables
from the same LCG) and the pattern random numbers that cells and crackle use (MT19937).
"""

import argparse
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import povnoise  # noqa: E402

VALUE_COUNT = 267
DNOISE_AMOUNT = 0.125  # turbulence amount in probes/cells.pov


def run_probe(name, workdir):
    """Runs probes/NAME.pov with povray in workdir and returns the rows of NAME.txt as floats."""
    scene = os.path.join(HERE, "probes", name + ".pov")
    subprocess.run(["povray", "-D", "+W1", "+H1", "-GA", "+I" + scene, "+O" + os.path.join(workdir, "x.png")],
                   cwd=workdir, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(workdir, name + ".txt")) as f:
        return [[float(v) for v in line.split()] for line in f if line.strip()]


def frac(v):
    return v - povnoise.math.floor(v)


def wrapped(d):
    """d modulo 1 taken into [-0.5, 0.5)."""
    return d - povnoise.math.floor(d + 0.5)


def lattice_rows(p, component=0):
    """Coefficients of R (as {index: coefficient}) in the raw lattice sum at p (DNoise component)."""
    row = {}
    for weight, k, d in povnoise.lattice_corners(p):
        m = k + 4 * component
        for j, c in ((m, 0.5 * weight), (m + 1, weight * d[0]), (m + 2, weight * d[1]), (m + 3, weight * d[2])):
            row[j] = row.get(j, 0.0) + c
    return row


def solve(normal, rhs):
    """Solves the dense symmetric system by Gaussian elimination with partial pivoting."""
    n = len(rhs)
    a = [normal[i][:] + [rhs[i]] for i in range(n)]
    for col in range(n):
        piv = max(range(col, n), key=lambda r: abs(a[r][col]))
        a[col], a[piv] = a[piv], a[col]
        if abs(a[col][col]) < 1e-12:
            raise SystemExit("table entry %d is not determined by the probes" % col)
        pivot_row = a[col]
        inv = 1.0 / pivot_row[col]
        for r in range(col + 1, n):
            f = a[r][col] * inv
            if f != 0.0:
                row = a[r]
                for c in range(col, n + 1):
                    row[c] -= f * pivot_row[c]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        s = a[r][n] - sum(a[r][c] * x[c] for c in range(r + 1, n))
        x[r] = s / a[r][r]
    return x


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(HERE, "..", "..", "render", "noise_table.inc"))
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as work:
        lattice = run_probe("lattice", work)
        cells = run_probe("cells", work)
        randoms = run_probe("random", work)

    # 1. Lattice points: the value is 0.5 + 0.5 R[k]. Points sharing a hashed index must agree.
    by_index = {}
    for x, y, z, v in lattice:
        (weight, k, _), = [c for c in povnoise.lattice_corners((x, y, z)) if c[0] != 0.0]
        by_index.setdefault(k, []).append(2.0 * v - 1.0)
    spread = max(max(vs) - min(vs) for vs in by_index.values())
    print("lattice: %d points, %d distinct indices, largest spread within one index %.3g"
          % (len(lattice), len(by_index), spread))

    # 2. Least squares over every equation: lattice points, generator-1 noise inside cells and the
    #    three DNoise components (read through the warp as p + amount * DNoise(p), modulo 1).
    equations = []
    for x, y, z, v in lattice:
        equations.append((lattice_rows((x, y, z)), v - 0.5))
    for x, y, z, n1, _n2, _n3, wx, wy, wz in cells:
        p = (x, y, z)
        if 0.0 < n1 < 1.0:  # unclamped
            equations.append((lattice_rows(p), n1 - 0.5))
        for a, w in enumerate((wx, wy, wz)):
            equations.append((lattice_rows(p, a), wrapped(w - frac(p[a])) / DNOISE_AMOUNT))
    normal = [[0.0] * VALUE_COUNT for _ in range(VALUE_COUNT)]
    rhs = [0.0] * VALUE_COUNT
    for row, b in equations:
        items = list(row.items())
        for i, ci in items:
            rhs[i] += ci * b
            ni = normal[i]
            for j, cj in items:
                ni[j] += ci * cj
    fitted = solve(normal, rhs)

    # 3. The table holds decimals of 6 significant digits: rounding must move no entry by more
    #    than the fit's own error, and the rounded table must reproduce every sample.
    rounded = [float("%.6g" % v) for v in fitted]
    moved = max(abs(a - b) for a, b in zip(fitted, rounded))
    table = rounded if moved < 1e-9 else fitted
    print("fit: %d equations, rounding to 6 significant digits moves an entry by at most %.3g (%s)"
          % (len(equations), moved, "rounded table kept" if table is rounded else "fitted table kept"))

    def residual(rows):
        return max(abs(sum(c * table[j] for j, c in row.items()) - b) for row, b in rows)

    print("largest residual over all equations: %.3g" % residual(equations))

    # 4. Independent checks: generator 2 (same sum, rescaled and clamped) and 3 (Perlin's noise,
    #    whose tables come from the same LCG alone, nothing measured).
    worst2 = worst3 = 0.0
    for x, y, z, _n1, n2, n3, _wx, _wy, _wz in cells:
        worst2 = max(worst2, abs(povnoise.noise((x, y, z), 2, table) - n2))
        worst3 = max(worst3, abs(povnoise.noise((x, y, z), 3, table) - n3))
    print("generator 2 prediction vs povray: max |diff| %.3g; generator 3: %.3g" % (worst2, worst3))
    # 5. The pattern random numbers (cells, crackle): MT19937 from its default seed, each 32-bit
    #    output u read as u / 2^32, numbered by the same hash.
    mt = povnoise.mt19937_outputs(4096)
    worst_random = max(abs(mt[povnoise.hash3d(int(x), 0, 0)] / 2.0**32 - v) for x, v in randoms)
    print("pattern random numbers (cells) vs MT19937 u/2^32: max |diff| %.3g over %d cells"
          % (worst_random, len(randoms)))
    if residual(equations) > 1e-9 or worst2 > 1e-9 or worst3 > 1e-9 or worst_random > 1e-15:
        raise SystemExit("the model does not reproduce povray: table not written")

    version = subprocess.run(["povray", "--version"], capture_output=True, text=True).stderr.splitlines()
    version = next((line for line in version if line.startswith("POV-Ray")), "POV-Ray (unknown version)")
    with open(args.out, "w") as f:
        f.write("// Generated by tools/noise/derive.py: do not edit. Measured from the installed `povray`\n")
        f.write("// (%s) with the probe scenes in tools/noise/probes/, solved by least squares\n" % version)
        f.write("// (largest residual %.1e) and rounded to the 6 significant digits the values carry.\n"
                % residual(equations))
        f.write("// The 267 lattice-noise coefficients R[k]; see render/noise.cpp for how they are used.\n")
        for i in range(0, VALUE_COUNT, 6):
            f.write("  " + " ".join(repr(v) + "," for v in table[i:i + 6]) + "\n")
    print("wrote", os.path.normpath(args.out))


if __name__ == "__main__":
    main()
