// A transparent b_spline sphere sweep casting its shadow on a white floor. POV-Ray intersects
// each root of a cubic segment's envelope by both crossings of that root's sphere, so some
// shadow rays meet surfaces inside the sweep and are filtered twice more. With -D SPHERES=1 the
// sweep is instead a merge of 1202 spheres along the same spline, POV-Ray's own picture of the
// true union (a merge shows no inner surfaces).
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 6, -12> look_at <0, 0, 0> angle 55 }
light_source { <-6, 12, -9>, rgb 1 }
plane { y, -2 pigment { rgb 1 } }
#declare P = array[5] { <-1, 0, 0>, <0, 1, 0>, <1, 0, 0>, <2, 1, 0>, <3, 0, 0> };
#declare R = array[5] { 0.3, 0.4, 0.3, 0.4, 0.3 };
#ifdef (SPHERES)
merge {
  #for (S, 0, 1)
    #for (I, 0, 600)
      // The uniform cubic B-spline's weights at U.
      #declare U = I / 600;
      #declare B0 = (1 - U) * (1 - U) * (1 - U) / 6;
      #declare B1 = (3 * U * U * U - 6 * U * U + 4) / 6;
      #declare B2 = (-3 * U * U * U + 3 * U * U + 3 * U + 1) / 6;
      #declare B3 = U * U * U / 6;
      sphere { B0 * P[S] + B1 * P[S+1] + B2 * P[S+2] + B3 * P[S+3], B0 * R[S] + B1 * R[S+1] + B2 * R[S+2] + B3 * R[S+3] }
    #end
  #end
#else
sphere_sweep {
  b_spline 5, P[0], R[0], P[1], R[1], P[2], R[2], P[3], R[3], P[4], R[4]
#end
  pigment { rgb <0.95, 0.8, 0.3> filter 0.5 }
  translate <-1.5, 1.2, -2.5>
}
