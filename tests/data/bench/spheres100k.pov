// Parse benchmark: 10^5 random spheres from #while and rand.
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <0,0,-30> look_at 0 }
light_source { <10,20,-30> rgb 1 }
#declare R = seed(42);
#declare I = 0;
#while (I < 100000)
  sphere { <rand(R)*20-10, rand(R)*20-10, rand(R)*20-10>, 0.05 + 0.1*rand(R)
    pigment { rgb <rand(R), rand(R), rand(R)> } finish { phong 0.5 } }
  #declare I = I + 1;
#end
