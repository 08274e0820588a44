// A cubic_spline sphere sweep in the x-y plane seen square on by an orthographic camera: every
// ray is square to the plane of the spline. POV-Ray's shading shows dark speckles (its shadow
// rays find surfaces inside the sweep, see sweep_transparent.pov).
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { orthographic location <0, 0, -10> look_at <0, 0, 0> right 5 * x up 3.75 * y }
light_source { <-5, 8, -6>, rgb 1 }
light_source { <6, 2, -4>, rgb 0.35 }
background { rgb <0.25, 0.3, 0.4> }
sphere_sweep {
  cubic_spline 6, <-1, -1, 0>, 0.15, <0, 1, 0>, 0.25, <1, -0.5, 0>, 0.3, <2, 1, 0>, 0.2, <2.5, 0, 0>, 0.3,
  <3, 1, 0>, 0.1
  pigment { rgb <0.5, 0.9, 0.45> } finish { phong 0.4 }
  translate <-1, 0, 0>
}
