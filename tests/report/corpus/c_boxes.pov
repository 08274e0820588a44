// Two boxes and a CSG difference (report test corpus); its warning is listed for both renderers.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <2, 2, -4> look_at <0, 0.5, 0> }
light_source { <-3, 6, -5> rgb 1 }
background { rgb <0.6, 0.7, 0.9> }
difference {
  box { <-1, 0, -1>, <1, 1.5, 1> }
  sphere { <0, 1.5, 0>, 0.9 }
  pigment { rgb <0.3, 0.8, 0.4> }
}
box { <1.5, 0, -0.5>, <2.5, 0.5, 0.5> pigment { rgb 1 } }
#warning "report test warning"
