// A grid of one triangle per pixel for mesh_camera tests (POV-Ray's meshcam_orthographic macro,
// written again): W x H faces of side S at z = 0, rows from the top, facing +z, starting at
// row R0 and column C0, with columns 0 .. W - 1.
#macro Camera_Grid(W, H, S, R0, C0)
mesh {
  #for (J, R0, H - 1)
    #for (I, C0, W - 1)
      #local P = <(I - W / 2 + 0.5) * S, (H / 2 - J - 0.5) * S, 0>;
      triangle { P + <0, S * 2 / 3, 0>, P + <S / 2, -S / 3, 0>, P + <-S / 2, -S / 3, 0> }
    #end
  #end
}
#end
// The same grid with smooth normals bent outwards and uv_vectors over [0, 1]², two triangles
// per cell, for distribution 3.
#macro Camera_Uv_Grid(N, S, Bend)
mesh {
  #for (J, 0, N - 1)
    #for (I, 0, N - 1)
      #local A = <(I - N / 2) * S, (J - N / 2) * S, 0>;
      #local B = A + <S, 0, 0>; #local C = A + <S, S, 0>; #local D = A + <0, S, 0>;
      #local NA = vnormalize(<A.x * Bend, A.y * Bend, 1>); #local NB = vnormalize(<B.x * Bend, B.y * Bend, 1>);
      #local NC = vnormalize(<C.x * Bend, C.y * Bend, 1>); #local ND = vnormalize(<D.x * Bend, D.y * Bend, 1>);
      #local UA = <I / N, J / N>; #local UB = <(I + 1) / N, J / N>; #local UC = <(I + 1) / N, (J + 1) / N>; #local UD = <I / N, (J + 1) / N>;
      smooth_triangle { A, NA, C, NC, B, NB uv_vectors UA, UC, UB }
      smooth_triangle { A, NA, D, ND, C, NC uv_vectors UA, UD, UC }
    #end
  #end
}
#end
