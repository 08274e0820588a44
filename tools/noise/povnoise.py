"""A plain-Python model of POV-Ray 3.7's noise, used by derive.py to check what it measured.

The structure follows POV-Ray's design (read, not copied): a 4096-entry permutation shuffled by
its linear congruential generator, a cell per integer lattice point with a smoothstep weight per
corner, and Perlin's gradient noise for noise_generator 3 with tables from the same generator.
The value table R of the lattice noise is the measured part; it is passed in.
"""

import math

EPSILON = 1e-10
LATTICE_OFFSET = 10000  # POV shifts lattice indices by this before keeping 12 bits
ROLLOVER = 10000000.023157213  # POV's offset for noise_generator 3
PERLIN_ENTRIES = 2048


class Lcg:
    """POV-Ray's table generator: 32-bit state, 15-bit outputs."""

    def __init__(self, seed):
        self.state = seed & 0xFFFFFFFF

    def next(self):
        self.state = (self.state * 1812433253 + 12345) & 0xFFFFFFFF
        return (self.state >> 16) & 0x7FFF


def _hash_table():
    table = list(range(4096))
    lcg = Lcg(0)
    for i in range(4095, -1, -1):
        j = lcg.next() % 4096
        table[i], table[j] = table[j], table[i]
    return table + table


HASH = _hash_table()


def _axis(v):
    """Cell index (12 bits) and offset inside the cell along one axis, as POV computes them."""
    tmp = int(v) if v >= 0 else int(v - (1 - EPSILON))
    return (tmp + LATTICE_OFFSET) & 0xFFF, v - tmp


def scurve(a):
    return a * a * (3.0 - 2.0 * a)


def lattice_corners(p):
    """The 8 corners of p's cell as (weight, table index k, offset p - corner)."""
    axes = [_axis(v) for v in p]
    s = [scurve(f) for _, f in axes]
    corners = []
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                h = HASH[HASH[HASH[axes[0][0] + dx] ^ (axes[1][0] + dy)] ^ (axes[2][0] + dz)] & 0xFF
                w = ((s[0] if dx else 1 - s[0]) * (s[1] if dy else 1 - s[1]) * (s[2] if dz else 1 - s[2]))
                d = (axes[0][1] - dx, axes[1][1] - dy, axes[2][1] - dz)
                corners.append((w, h, d))
    return corners


def lattice_sum(p, table, component=0):
    """Raw lattice sum at p; component a of DNoise reads the table 4a entries further on."""
    total = 0.0
    for w, k, d in lattice_corners(p):
        m = k + 4 * component
        total += w * (0.5 * table[m] + table[m + 1] * d[0] + table[m + 2] * d[1] + table[m + 3] * d[2])
    return total


def _perlin_tables():
    n = PERLIN_ENTRIES
    lcg = Lcg(1)
    grads = []
    for _ in range(n):
        while True:
            v = [((lcg.next() % (2 * n)) - n) / n for _ in range(3)]
            s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
            if 1.0e-5 <= s <= 1.0:
                break
        s = 1.0 / math.sqrt(s)
        grads.append([c * s for c in v])
    perm = list(range(n)) + [0] * (n + 2)
    grads += [None] * (n + 2)
    for i in range(n, 0, -2):
        k = perm[i]
        j = lcg.next() % n
        perm[i] = perm[j]
        perm[j] = k
    for i in range(n + 2):
        perm[n + i] = perm[i]
        grads[n + i] = grads[i]
    return perm, grads


PERM, GRADS = _perlin_tables()


def solid_noise(p):
    """Perlin's gradient noise (noise_generator 3 before its rescaling)."""
    b0, b1, r0, r1 = [], [], [], []
    for v in p:
        t = v + ROLLOVER
        it = math.floor(t)
        b0.append(it & (PERLIN_ENTRIES - 1))
        b1.append((b0[-1] + 1) & (PERLIN_ENTRIES - 1))
        r0.append(t - it)
        r1.append(r0[-1] - 1.0)
    i, j = PERM[b0[0]], PERM[b1[0]]
    b00, b10, b01, b11 = PERM[i + b0[1]], PERM[j + b0[1]], PERM[i + b1[1]], PERM[j + b1[1]]
    sx, sy, sz = scurve(r0[0]), scurve(r0[1]), scurve(r0[2])

    def at(b, rx, ry, rz):
        g = GRADS[b]
        return rx * g[0] + ry * g[1] + rz * g[2]

    def lerp(t, a, b):
        return a + t * (b - a)

    c = lerp(sy, lerp(sx, at(b00 + b0[2], r0[0], r0[1], r0[2]), at(b10 + b0[2], r1[0], r0[1], r0[2])),
             lerp(sx, at(b01 + b0[2], r0[0], r1[1], r0[2]), at(b11 + b0[2], r1[0], r1[1], r0[2])))
    d = lerp(sy, lerp(sx, at(b00 + b1[2], r0[0], r0[1], r1[2]), at(b10 + b1[2], r1[0], r0[1], r1[2])),
             lerp(sx, at(b01 + b1[2], r0[0], r1[1], r1[2]), at(b11 + b1[2], r1[0], r1[1], r1[2])))
    return lerp(sz, c, d)


def noise(p, generator, table):
    """Scalar noise in [0, 1] for noise_generator 1, 2 or 3."""
    if generator == 3:
        v = 0.5 * (1.59 * solid_noise(p) + 0.985)
    elif generator == 2:
        v = (lattice_sum(p, table) + 1.05242) * 0.48985582
    else:
        v = lattice_sum(p, table) + 0.5
    return min(max(v, 0.0), 1.0)


def mt19937_outputs(count, seed=5489):
    """The first count 32-bit outputs of the Mersenne Twister MT19937 (5489: its default seed)."""
    n, m = 624, 397
    state = [seed & 0xFFFFFFFF]
    for i in range(1, n):
        state.append((1812433253 * (state[-1] ^ (state[-1] >> 30)) + i) & 0xFFFFFFFF)
    out, index = [], n
    while len(out) < count:
        if index == n:
            for i in range(n):
                y = (state[i] & 0x80000000) | (state[(i + 1) % n] & 0x7FFFFFFF)
                state[i] = state[(i + m) % n] ^ (y >> 1) ^ (0x9908B0DF if y & 1 else 0)
            index = 0
        y = state[index]
        index += 1
        y ^= y >> 11
        y ^= (y << 7) & 0x9D2C5680
        y ^= (y << 15) & 0xEFC60000
        y ^= y >> 18
        out.append(y)
    return out


def hash3d(x, y, z):
    """POV's 12-bit hash of an integer cell, each coordinate taken modulo 4096."""
    return HASH[HASH[HASH[x & 0xFFF] ^ (y & 0xFFF)] ^ (z & 0xFFF)]
