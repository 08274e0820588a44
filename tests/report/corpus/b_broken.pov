// A scene with an error: the corpus lists it as "error" (report test corpus).
#version 3.7;
camera { location <0, 1, -4> look_at <0, 0.5, 0> }
sphere { <0, 0.8, 0>, 0.8 pigment { rgb <0.9, 0.3, 0.2> }
