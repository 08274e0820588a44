// POV-Ray keeps the weights of f_ridged_mf from the first call of a declared function: B (the same
// function, other H and lacunarity) differs from C (a fresh declaration, same arguments).
//   povray +Itools/probes/ridged_mf.pov +O/dev/null +W2 +H2 -D -GR -GS -GW 2>&1 | grep "^A "
#include "functions.inc"
#declare A = f_ridged_mf(0.3, 0.2, 0.1, 0.5, 2, 6, 1, 2, 2);
#declare B = f_ridged_mf(0.3, 0.2, 0.1, 0.9, 2.5, 6, 1, 2, 2);
#declare G = function { internal(59) }
#declare C = G(0.3, 0.2, 0.1, 0.9, 2.5, 6, 1, 2, 2);
#debug concat("A ", str(A, 0, 10), " B ", str(B, 0, 10), " C ", str(C, 0, 10), "\n")
