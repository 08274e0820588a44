// Parse benchmark: 200,000 iterations of three nested #for loops with rand and built-in functions.
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <0,0,-30> look_at 0 }
light_source { <10,20,-30> rgb 1 }
#declare R = seed(7);
#declare Sum = 0;
#for (I, 0, 99)
  #for (J, 0, 99)
    #for (K, 0, 19)
      #local P = <I, J, K> + <rand(R), rand(R), rand(R)>;
      #declare Sum = Sum + mod(P.x * P.y, 7) + abs(P.z - 10);
    #end
  #end
#end
#debug str(Sum, 0, 3)
sphere { 0, 1 }
