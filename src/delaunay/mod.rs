//! Stage 2: the 3D Delaunay tetrahedralization of the sample points (the
//! dual of their Voronoi diagram).
