// The quarter of the square plate of section 6.3 (50 x 50 mm) as an in-plane mesh of
// triangles: a structured core 0 <= x, y <= c under the load, each square cell cut along
// a diagonal so that cell edges run along x and y there (crack insertion needs facets
// along the fibres of 0 and 90 degree plies: doc/theory.md §8d), and an unstructured
// rim graded from the core's size h0 to h1 at the far edges.
// The .msh file beside it (ASCII, format 2.2) comes from
//   gmsh -2 -format msh22 square_plate.geo -o square_plate.msh
DefineConstant[ L = 0.05, c = 0.012, n = 30, h1 = 1.5e-3 ];
h0 = c / n;
Point(1) = {0, 0, 0, h0};
Point(2) = {c, 0, 0, h0};
Point(3) = {c, c, 0, h0};
Point(4) = {0, c, 0, h0};
Point(5) = {L, 0, 0, h1};
Point(6) = {L, L, 0, h1};
Point(7) = {0, L, 0, h1};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Line(5) = {2, 5};
Line(6) = {5, 6};
Line(7) = {6, 7};
Line(8) = {7, 4};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 2, 3, 4} = n + 1;
Transfinite Surface{1};
Curve Loop(2) = {5, 6, 7, 8, -3, -2};
Plane Surface(2) = {2};
Physical Surface(1) = {1, 2};
Mesh.Algorithm = 6;
