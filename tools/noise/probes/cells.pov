// Probe: points inside lattice cells, for the corner gradients and the vector noise.
// Points are multiples of 1/1024 (exact in binary and in the decimals written below).
// Columns: x y z, scalar noise for noise_generator 1, 2, 3, then the vector noise DNoise read
// through a turbulence warp of one octave: a gradient pattern along an axis returns the
// fraction of p + 0.125 * DNoise(p) on that axis (frequency 0 keeps POV's 1.00001 modulus out).
// Writes cells.txt.
#version 3.7;
#include "functions.inc"
#declare Amount = 0.125;
#declare WX = function { pattern { gradient x warp { turbulence Amount octaves 1 } frequency 0 } }
#declare WY = function { pattern { gradient y warp { turbulence Amount octaves 1 } frequency 0 } }
#declare WZ = function { pattern { gradient z warp { turbulence Amount octaves 1 } frequency 0 } }
#macro Put(X, Y, Z)
  #write (Out, str(X, 0, 10), " ", str(Y, 0, 10), " ", str(Z, 0, 10), " ",
          str(f_noise_generator(X, Y, Z, 1), 0, 15), " ", str(f_noise_generator(X, Y, Z, 2), 0, 15), " ",
          str(f_noise_generator(X, Y, Z, 3), 0, 15), " ",
          str(WX(X, Y, Z), 0, 15), " ", str(WY(X, Y, Z), 0, 15), " ", str(WZ(X, Y, Z), 0, 15), "\n")
#end
#fopen Out "cells.txt" write
// Points on the x axis cells (covers every hashed index), then anywhere in [-4096, 4096)^3.
#declare S = seed(5678);
#declare I = 0;
#while (I < 8192)
  Put(floor(rand(S) * 4194304) / 1024, floor(rand(S) * 1024) / 1024, floor(rand(S) * 1024) / 1024)
  #declare I = I + 1;
#end
#declare I = 0;
#while (I < 4000)
  Put(floor(rand(S) * 8388608) / 1024 - 4096, floor(rand(S) * 8388608) / 1024 - 4096,
      floor(rand(S) * 8388608) / 1024 - 4096)
  #declare I = I + 1;
#end
#fclose Out
