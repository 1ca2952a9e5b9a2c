// Reference timing of CGAL's 3D Delaunay triangulation on the cases of
// `cargo bench --bench delaunay`, on the same machine, so that the figures
// of our `delaunay` module can be read against a known implementation.
// Not part of the library or its tests; see run.sh.
//
// Usage: delaunay cube N | torus N | grid M | obj PATH
// Prints one table row: case, points, build seconds, points/s, finite
// cells, finite cells per point, and the growth of the peak resident set
// during the build per point (bytes).

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Delaunay_triangulation_3<K> Triangulation;
typedef K::Point_3 Point;

static long peak_rss_bytes() {
  struct rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss * 1024L;
}

// Uniform in the unit cube (same law as the Rust bench, another generator).
static std::vector<Point> cube(int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> pts;
  pts.reserve(n);
  for (int i = 0; i < n; i++) {
    double x = u(rng), y = u(rng), z = u(rng);
    pts.emplace_back(x, y, z);
  }
  return pts;
}

// Area-uniform on the torus of radii 1 and 0.35 (rejection sampling).
static std::vector<Point> torus(int n) {
  const double big = 1.0, small = 0.35;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point> pts;
  pts.reserve(n);
  while ((int)pts.size() < n) {
    double a = u(rng) * 2 * M_PI, b = u(rng) * 2 * M_PI;
    if (u(rng) * (big + small) > big + small * std::cos(b)) continue;
    double r = big + small * std::cos(b);
    pts.emplace_back(r * std::cos(a), r * std::sin(a), small * std::sin(b));
  }
  return pts;
}

static std::vector<Point> grid(int m) {
  std::vector<Point> pts;
  for (int x = 0; x < m; x++)
    for (int y = 0; y < m; y++)
      for (int z = 0; z < m; z++) pts.emplace_back(x, y, z);
  return pts;
}

// The `v x y z` lines of an OBJ file.
static std::vector<Point> obj(const char* path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path);
    std::exit(1);
  }
  std::vector<Point> pts;
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line[0] == 'v' && line[1] == ' ') {
      std::istringstream s(line.substr(2));
      double x, y, z;
      s >> x >> y >> z;
      pts.emplace_back(x, y, z);
    }
  }
  return pts;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s cube N | torus N | grid M | obj PATH\n", argv[0]);
    return 2;
  }
  std::string kind = argv[1];
  std::vector<Point> pts = kind == "cube"    ? cube(std::atoi(argv[2]))
                           : kind == "torus" ? torus(std::atoi(argv[2]))
                           : kind == "grid"  ? grid(std::atoi(argv[2]))
                                             : obj(argv[2]);
  long rss0 = peak_rss_bytes();
  auto t0 = std::chrono::steady_clock::now();
  // The range constructor sorts the points (BRIO + Hilbert) first.
  Triangulation dt(pts.begin(), pts.end());
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  long grown = peak_rss_bytes() - rss0;
  size_t n = pts.size();
  std::string name = kind == "obj" ? std::string(argv[2]) : kind;
  name = name.substr(name.find_last_of('/') + 1).substr(0, 11);
  std::printf("| CGAL %-11s | %9zu | %7.3f | %10.0f | %9zu | %6.2f | %9.0f |\n", name.c_str(),
              n, secs, n / secs,
              dt.number_of_finite_cells(), (double)dt.number_of_finite_cells() / n,
              (double)grown / n);
  return dt.is_valid() ? 0 : 1;
}
