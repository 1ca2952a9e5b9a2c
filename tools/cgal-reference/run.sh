#!/bin/sh
# Builds and runs the CGAL reference on the cases of `cargo bench --bench
# delaunay` (CGAL 5.5 from Debian: header only, needs GMP and MPFR).
# Usage: tools/cgal-reference/run.sh [N]   (N: cube and torus size, 1000000)
# The data folder is ../shared/data/meshes or $BALLCOVER_DATA.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
n=${1:-1000000}
data=${BALLCOVER_DATA:-$here/../../../shared/data/meshes}
if [ ! -f /usr/include/CGAL/Delaunay_triangulation_3.h ]; then
  apt-get install -y --no-install-recommends libcgal-dev libgmp-dev libmpfr-dev libboost-dev >/dev/null
fi
bin=${TMPDIR:-/tmp}/ballcover-cgal-delaunay
g++ -O3 -DNDEBUG -march=native -o "$bin" "$here/delaunay.cpp" -lgmp -lmpfr
echo "| case             |    points | build s |   points/s |    finite | fin/pt | B/pt peak RSS |"
echo "|------------------|-----------|---------|------------|-----------|--------|-----------|"
"$bin" cube "$n"
"$bin" torus "$n"
"$bin" obj "$data/organic/bunny_closed_34834v.obj"
"$bin" obj "$data/organic/dragon_closed_50000v.obj"
"$bin" grid 40
