#!/usr/bin/env python3
"""Write the unit-test fixtures in tests/data/noise/ with the installed `povray`.

povray_noise.txt: probes/fixture.pov (POV-Ray's noise, vector noise and turbulence at 10,000
random points; see its header for the columns). Every value taken out of a pattern must lie well
inside the range where that is unambiguous.
povray_patterns.txt: probes/patterns.pov (24 noise-based patterns at 1,000 points, each pattern's
text in the header).
Both get a first line naming the povray version.
Usage: tools/noise/make_fixture.py [--out-dir tests/data/noise]
"""

import argparse
import os
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
COLUMNS = "x y z n1 n2 n3 dx dy dz t1 t2 t3 ux uy uz"
# Undo() in fixture.pov returns values modulo 1/0.0625 = 16: in [-8, 8) for the warps and in
# [-4.8, 11.2) for marble. Values near those ends could have been wrapped; none may come close.
SAFE = {"d": (-6.0, 6.0), "u": (-6.0, 6.0), "t": (-3.0, 9.0)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out-dir", default=os.path.join(HERE, "..", "..", "tests", "data", "noise"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        for probe in ("fixture", "patterns"):
            scene = os.path.join(HERE, "probes", probe + ".pov")
            subprocess.run(["povray", "-D", "+W1", "+H1", "-GA", "+I" + scene, "+O" + os.path.join(work, "x.png")],
                           cwd=work, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(os.path.join(work, "povray_noise.txt")) as f:
            rows = [line.split() for line in f if line.strip()]
        with open(os.path.join(work, "povray_patterns.txt")) as f:
            pattern_lines = [line for line in f if line.strip()]
    names = COLUMNS.split()
    for row in rows:
        if len(row) != len(names):
            raise SystemExit("bad row: %s" % " ".join(row))
        for name, value in zip(names, row):
            low, high = SAFE.get(name[0], (-1e300, 1e300))
            if not low < float(value) < high:
                raise SystemExit("%s = %s is too close to the end of its decodable range" % (name, value))
    version = subprocess.run(["povray", "--version"], capture_output=True, text=True).stderr.splitlines()
    version = next((line for line in version if line.startswith("POV-Ray")), "POV-Ray (unknown version)")
    os.makedirs(args.out_dir, exist_ok=True)
    out = os.path.join(args.out_dir, "povray_noise.txt")
    with open(out, "w") as f:
        f.write("# Written by %s running tools/noise/probes/fixture.pov (tools/noise/make_fixture.py).\n"
                % version)
        f.write("# Turbulence settings: t1 noise_generator 1 octaves 6 omega 0.5 lambda 2; t2 generator 2\n")
        f.write("# octaves 3 omega 0.7 lambda 2.5; t3 generator 3 octaves 8 omega 0.4 lambda 1.9; u (vector)\n")
        f.write("# octaves 4 omega 0.6 lambda 2.2.\n")
        f.write("# " + COLUMNS + "\n")
        for row in rows:
            f.write(" ".join(row) + "\n")
    print("wrote %d points to %s" % (len(rows), os.path.normpath(out)))
    out = os.path.join(args.out_dir, "povray_patterns.txt")
    with open(out, "w") as f:
        f.write("# Written by %s running tools/noise/probes/patterns.pov (tools/noise/make_fixture.py).\n"
                % version)
        f.write("# Columns: x y z, then the value of each pattern below in order.\n")
        f.writelines(pattern_lines)
    print("wrote %d patterns at %d points to %s" % (
        sum(line.startswith("#") for line in pattern_lines), sum(not line.startswith("#") for line in pattern_lines),
        os.path.normpath(out)))


if __name__ == "__main__":
    main()
