// Probe: POV-Ray's pattern random numbers, read through the cells pattern. Inside the unit cell
// at integer corner c, cells returns the random number numbered Hash3d(c); the cells along the
// x axis have 4096 different hashes, so this lists the first 4096 numbers of the sequence.
// Writes random.txt: one line "x cells-value" per cell.
#version 3.7;
#declare Cells = function { pattern { cells } }
#fopen Out "random.txt" write
#declare I = 0;
#while (I < 4096)
  #write (Out, I, " ", str(Cells(I + 0.5, 0.5, 0.5), 0, 17), "\n")
  #declare I = I + 1;
#end
#fclose Out
