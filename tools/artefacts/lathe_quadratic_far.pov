// A quadratic lathe seen from afar: POV-Ray solves its quartic per segment with its closed-form
// quartic solver unless `sturm` is given (-D STURM=1), and loses roots there.
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <0, 40, -100> look_at <0, 1, 0> angle 6 }
light_source { <-50, 80, -60> rgb 1 }
background { rgb <0.3,0.4,0.6> }
lathe { quadratic_spline 9, <2, 0>, <3, 0>, <3.5, 1.5>, <3, 3>, <3.2, 5>, <2.8, 5.2>, <2.5, 3>, <2, 0.2>, <2, 0>
#ifdef (STURM) sturm #end
  pigment { rgb <0.9,0.6,0.3> } finish { phong 0.5 } scale 0.8 rotate <20, 0, 10> }
