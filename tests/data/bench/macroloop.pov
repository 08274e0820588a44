// Parse benchmark: 100,000 #for iterations calling macros (one returns a vector, one places a sphere).
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <0,0,-30> look_at 0 }
light_source { <10,20,-30> rgb 1 }
#macro Jitter(P, Amount, Stream)
  (P + Amount * <rand(Stream) - 0.5, rand(Stream) - 0.5, rand(Stream) - 0.5>)
#end
#macro Ball(Center, Radius, Col)
  sphere { Center, Radius pigment { rgb Col } }
#end
#declare R = seed(3);
#declare Acc = <0, 0, 0>;
#for (I, 1, 100000)
  #local Q = Jitter(<mod(I, 100), div(I, 100), 0>, 0.3, R);
  #declare Acc = Acc + Q;
  #if (mod(I, 10) = 0)
    Ball(Q, 0.2, <1, 0.5, 0.2>)
  #end
#end
#debug concat(str(Acc.x, 0, 3), " ", str(Acc.y, 0, 3))
