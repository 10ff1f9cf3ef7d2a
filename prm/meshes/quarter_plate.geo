// The quick-start quarter plate (25 x 25 mm) as an unstructured in-plane mesh of
// triangles, finer near the load at the origin: h = h0 there, h1 at the far corner.
// The .msh files beside it (ASCII, format 2.2) come from
//   gmsh -2 -format msh22 -setnumber h0 0.5e-3 -setnumber h1 2e-3 quarter_plate.geo -o quarter_plate_fine.msh
//   gmsh -2 -format msh22 -setnumber h0 1e-3 -setnumber h1 3.5e-3 quarter_plate.geo -o quarter_plate_coarse.msh
//   gmsh -2 -format msh22 -setnumber quads 1 -setnumber h0 1e-3 -setnumber h1 3.5e-3 quarter_plate.geo -o quarter_plate_quads.msh
// (quads = 1: quadrilaterals by recombination, for hexahedral plies).
DefineConstant[ h0 = 0.8e-3, h1 = 2.5e-3, L = 0.025, quads = 0 ];
Point(1) = {0, 0, 0, h0};
Point(2) = {L, 0, 0, h1};
Point(3) = {L, L, 0, h1};
Point(4) = {0, L, 0, h1};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Surface(1) = {1};
Mesh.Algorithm = 6;
If (quads)
  Recombine Surface{1};
  Mesh.RecombinationAlgorithm = 1;
  Mesh.SubdivisionAlgorithm = 1;
EndIf
