// A sphere that both renderers draw alike (report test corpus).
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 1, -4> look_at <0, 0.5, 0> }
light_source { <3, 5, -4> rgb 1 }
plane { y, 0 pigment { checker rgb 1 rgb <0.2, 0.3, 0.6> } }
sphere { <0, 0.8, 0>, 0.8 pigment { rgb <0.9, 0.3, 0.2> } finish { phong 0.6 } }
