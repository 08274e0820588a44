#!/usr/bin/env python3
# How good the progress line's ETA was: run a render on a terminal under `script`, e.g.
#   script -qc "build/solidray render examples/glass_and_mirrors.scene --width 480 --height 360 --aa 0.05 --threads 2 -o /tmp/g.png" /tmp/ts
#   python3 tools/eta_check.py /tmp/ts label
# It reads the typescript of a solidray render with its progress line and prints, at each
# 10 % of the elapsed time, the predicted total (elapsed + eta) against the real total.
import re, sys
text = open(sys.argv[1], 'rb').read().decode('utf8', 'replace')
rows = [(int(p), float(e), float(t)) for p, e, t in re.findall(r'rendering +(\d+)%  elapsed ([\d.]+) s  eta ([\d.]+) s', text)]
total = rows[-1][1]
print(f'{sys.argv[2]}: {len(rows)} lines, last elapsed {total:.1f} s')
for frac in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8):
    r = min(rows, key=lambda r: abs(r[1] - frac * total))
    print(f'  at {r[1]:5.1f} s: shows {r[0]:3d}%  predicts total {r[1] + r[2]:5.1f} s')
