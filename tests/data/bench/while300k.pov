// Parse benchmark: 300,000 #while iterations with rand, vectors and #if (POV-Ray prints 193426.699).
#version 3.7;
global_settings { assumed_gamma 1 }
#declare S = seed(1);
#declare Sum = 0;
#declare I = 0;
#while (I < 300000)
  #local a = rand(S) * 2 - 1;
  #local V = <a, sin(a), cos(a)> * 2;
  #if (V.x > 0)
    #declare Sum = Sum + vlength(V);
  #else
    #declare Sum = Sum - 1;
  #end
  #declare I = I + 1;
#end
#debug str(Sum, 0, 3)
sphere { 0, 1 }
