# Writes blob16.df3: a 6x5x4 16-bit big-endian df3 volume (a smooth blob with one bright corner
# column, to tell POV-Ray's three interpolations apart). Run: python3 make_blob16.py
import math
import struct

nx, ny, nz = 6, 5, 4
out = struct.pack('>HHH', nx, ny, nz)
for z in range(nz):
    for y in range(ny):
        for x in range(nx):
            d = math.exp(-((x - 2.5) ** 2 / 3 + (y - 2) ** 2 / 2 + (z - 1.5) ** 2 / 1.5))
            if x == 5 and y == 0:
                d = 1.0
            out += struct.pack('>H', int(round(d * 65535)))
open('blob16.df3', 'wb').write(out)
