// Probe: POV-Ray's scalar noise (noise_generator 1) at integer lattice points.
// At a lattice point only the cell's own corner counts, with weight 1 and offset 0, so the
// value is 0.5 + 0.5 * R[k], with k the corner's hashed table index (derive.py solves for R).
// Writes lattice.txt: one line "x y z noise" per point.
#version 3.7;
#include "functions.inc"
#fopen Out "lattice.txt" write
// Every cell along the x axis (the hash has period 4096), then random cells, negative ones too.
#declare I = 0;
#while (I < 4096)
  #write (Out, I, " 0 0 ", str(f_noise_generator(I, 0, 0, 1), 0, 15), "\n")
  #declare I = I + 1;
#end
#declare S = seed(1234);
#declare I = 0;
#while (I < 2000)
  #declare X = floor(rand(S) * 20000) - 10000;
  #declare Y = floor(rand(S) * 20000) - 10000;
  #declare Z = floor(rand(S) * 20000) - 10000;
  #write (Out, X, " ", Y, " ", Z, " ", str(f_noise_generator(X, Y, Z, 1), 0, 15), "\n")
  #declare I = I + 1;
#end
#fclose Out
