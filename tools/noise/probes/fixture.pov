// Probe for the unit test fixture (tools/noise/make_fixture.py runs it): POV-Ray's noise at 10,000
// random points p, multiples of 1/256 in [-64, 64)^3 (exact in binary and in the decimals below).
// Columns:
//   x y z            the point
//   n1 n2 n3         scalar noise, noise_generator 1, 2, 3 (f_noise_generator)
//   dx dy dz         vector noise DNoise(p), read through a one-octave turbulence warp
//   t1 t2 t3         scalar Turbulence(p), read through marble, for the settings Turb1..Turb3
//   ux uy uz         vector turbulence DTurbulence(p) for the settings TurbV, through the warp
// A gradient pattern with frequency 0 returns frac(p + a DTurbulence(p)) along its axis and
// marble with frequency 0 and ramp_wave returns x + a Turbulence(p) (its fraction when negative);
// the macros below take the amount a back out.
#version 3.7;
#include "functions.inc"
#declare A = 0.0625;
#macro Marble(G, O, W, L) function { pattern { marble turbulence A octaves O omega W lambda L noise_generator G
                                               frequency 0 ramp_wave } } #end
#macro Warp(Axis, O, W, L) function { pattern { gradient Axis warp { turbulence A octaves O omega W lambda L }
                                                frequency 0 } } #end
#declare T1 = Marble(1, 6, 0.5, 2)
#declare T2 = Marble(2, 3, 0.7, 2.5)
#declare T3 = Marble(3, 8, 0.4, 1.9)
#declare DX = Warp(x, 1, 0.5, 2)
#declare DY = Warp(y, 1, 0.5, 2)
#declare DZ = Warp(z, 1, 0.5, 2)
#declare UX = Warp(x, 4, 0.6, 2.2)
#declare UY = Warp(y, 4, 0.6, 2.2)
#declare UZ = Warp(z, 4, 0.6, 2.2)
// The amount a took out of a pattern value V at coordinate C: V - C modulo 1 in [-Low, 1 - Low).
#macro Undo(V, C, Low) #local D = V - C; (D - floor(D + Low)) / A #end
#macro Num(V) str(V, 0, 8) #end
#fopen Out "povray_noise.txt" write
#declare S = seed(2024);
#declare I = 0;
#while (I < 10000)
  #declare X = floor(rand(S) * 32768) / 256 - 64;
  #declare Y = floor(rand(S) * 32768) / 256 - 64;
  #declare Z = floor(rand(S) * 32768) / 256 - 64;
  #write (Out, str(X, 0, 8), " ", str(Y, 0, 8), " ", str(Z, 0, 8),
          " ", Num(f_noise_generator(X, Y, Z, 1)), " ", Num(f_noise_generator(X, Y, Z, 2)),
          " ", Num(f_noise_generator(X, Y, Z, 3)),
          " ", Num(Undo(DX(X, Y, Z), X, 0.5)), " ", Num(Undo(DY(X, Y, Z), Y, 0.5)), " ", Num(Undo(DZ(X, Y, Z), Z, 0.5)),
          " ", Num(Undo(T1(X, Y, Z), X, 0.3)), " ", Num(Undo(T2(X, Y, Z), X, 0.3)), " ", Num(Undo(T3(X, Y, Z), X, 0.3)),
          " ", Num(Undo(UX(X, Y, Z), X, 0.5)), " ", Num(Undo(UY(X, Y, Z), Y, 0.5)), " ", Num(Undo(UZ(X, Y, Z), Z, 0.5)),
          "\n")
  #declare I = I + 1;
#end
#fclose Out
