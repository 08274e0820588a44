// objects/sor1.pov's fifth glass, open, with a reflective finish: rays reflected from its inner wall
// meet the same wall again. There POV-Ray's cubic solver draws an arc near the rim and its Sturm
// sequences (-D STURM=1) scatter speckles over the wall; the two disagree with each other.
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <40, 40, -80> right x*image_width/image_height angle 10 look_at <0, 5, 0> }
light_source { <40, 40, -80> rgb 1 }
background { rgb <0.3,0.4,0.6> }
sor { 13, <0.148225, 0.000000> <0.189979, 0.000000> <0.154489, 0.096033> <0.075157, 0.123173>
  <0.070981, 0.164927> <0.129436, 0.223382> <0.070981, 0.281837> <0.108559, 0.354906>
  <0.075157, 0.436326> <0.175365, 0.536534> <0.240084, 0.672234> <0.327766, 1.000000>
  <0.290188, 1.000000> open
#ifdef (STURM) sturm #end
  pigment { rgb <0.9,0.6,0.3> } finish { reflection 0.5 } scale 10 }
