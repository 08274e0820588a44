// Probe for the pattern fixture (tools/noise/make_fixture.py runs it): the value of each pattern
// below, as function { pattern { BODY } } returns it, at 1,000 random points, multiples of 1/256
// in [-16, 16)^3. The fixture's header repeats every BODY, and the unit test parses the same text
// with solidray's own parser, so both sides evaluate the same pattern.
// Writes povray_patterns.txt: "# pattern K: BODY" lines, then one line "x y z v0 v1 ..." per point.
#version 3.7;
#include "strings.inc"
#declare Bodies = array[24] {
  "bozo scale 0.7",
  "bozo noise_generator 1 turbulence 0.4",
  "bozo noise_generator 3 warp { turbulence <0.3, 0.6, 0.2> octaves 3 omega 0.6 lambda 2.2 }",
  "spotted",
  "granite",
  "granite noise_generator 1",
  "granite noise_generator 3 scale 3",
  "wrinkles",
  "wrinkles noise_generator 1",
  "dents",
  "agate",
  "agate agate_turb 0.3 noise_generator 3",
  "marble turbulence 0.7 octaves 4 omega 0.65 lambda 2.4",
  "wood turbulence <0.1, 0.05, 0> scale 0.3",
  "spiral1 3 turbulence 0.2",
  "crackle",
  "crackle form <-1, 1, 0> metric 1 offset 0.1",
  "crackle metric 3",
  "crackle solid",
  "cells scale 0.5",
  "leopard turbulence 0.5 scale 0.2",
  "onion turbulence 0.3 octaves 2",
  "ripples frequency 2",
  "waves frequency 2 phase 0.4"
}
#declare N = dimension_size(Bodies, 1);
#declare F = array[N];
#declare K = 0;
#while (K < N)
  Parse_String(concat("#declare F[K] = function { pattern { ", Bodies[K], " } }"))
  #declare K = K + 1;
#end
#fopen Out "povray_patterns.txt" write
#declare K = 0;
#while (K < N)
  #write (Out, "# pattern ", str(K, 0, 0), ": ", Bodies[K], "\n")
  #declare K = K + 1;
#end
#declare S = seed(77);
#declare I = 0;
#while (I < 1000)
  #declare X = floor(rand(S) * 8192) / 256 - 16;
  #declare Y = floor(rand(S) * 8192) / 256 - 16;
  #declare Z = floor(rand(S) * 8192) / 256 - 16;
  #write (Out, str(X, 0, 8), " ", str(Y, 0, 8), " ", str(Z, 0, 8))
  #declare K = 0;
  #while (K < N)
    #declare G = F[K];
    #write (Out, " ", str(G(X, Y, Z), 0, 10))
    #undef G
    #declare K = K + 1;
  #end
  #write (Out, "\n")
  #declare I = I + 1;
#end
#fclose Out
