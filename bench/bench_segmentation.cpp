// Segmentation -> hex mesh at scale: a 256^3 image with 200 labels
// (Voronoi grains from a fixed seed), written as .npy, read back and meshed.
// Target: under 15 s and a peak under 4 GB.

#include "bench_common.h"

#include <hexflow/IO/read_segmentation.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/generators.h>
#include <hexflow/mesh_segmentation.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

using namespace hexflow;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 256;
  const int grains = argc > 2 ? std::atoi(argv[2]) : 200;
  hexflow_bench::Stage_timer timer;
  timer.start();
  // Voronoi labels, Fortran order (x fastest), int16. A coarse bucket grid keeps this fast.
  Random rng(7);
  std::vector<Point_3d> seeds(static_cast<std::size_t>(grains));
  for (Point_3d& s : seeds) s = {{rng.uniform(0, n), rng.uniform(0, n), rng.uniform(0, n)}};
  std::vector<std::int16_t> labels(static_cast<std::size_t>(n) * n * n);
  std::size_t c = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        int best = 0;
        double bd = 1e300;
        for (int g = 0; g < grains; ++g) {
          const double dx = i + 0.5 - seeds[static_cast<std::size_t>(g)][0], dy = j + 0.5 - seeds[static_cast<std::size_t>(g)][1],
                       dz = k + 0.5 - seeds[static_cast<std::size_t>(g)][2];
          const double d = dx * dx + dy * dy + dz * dz;
          if (d < bd) { bd = d; best = g; }
        }
        labels[c++] = static_cast<std::int16_t>(best);
      }
  std::string header = "{'descr': '<i2', 'fortran_order': True, 'shape': (" + std::to_string(n) + ", " + std::to_string(n) +
                       ", " + std::to_string(n) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  {
    std::ofstream out("bench_segmentation.npy", std::ios::binary);
    out << "\x93NUMPY" << '\1' << '\0' << static_cast<char>(header.size() & 0xff) << static_cast<char>(header.size() >> 8) << header;
    out.write(reinterpret_cast<const char*>(labels.data()), static_cast<std::streamsize>(labels.size() * 2));
  }
  labels = std::vector<std::int16_t>();
  timer.stop("generate + write .npy (not timed)");

  timer.start();
  Label_image image;
  const IO_report r = read_segmentation("bench_segmentation.npy", image);
  if (!r.ok()) { std::fprintf(stderr, "%s\n", r.message.c_str()); return 1; }
  const double t_read = timer.stop("read .npy");
  timer.start();
  Hex_mesh_data mesh;
  const Segmentation_mesh_report mr = mesh_segmentation(image, mesh);
  if (!mr.ok()) { std::fprintf(stderr, "%s\n", mr.message.c_str()); return 1; }
  const double t_mesh = timer.stop("mesh_segmentation");
  double rss, peak;
  hexflow_bench::memory_mib(rss, peak);
  std::printf("%lld hexes, %lld vertices, %zu materials; read + mesh %.2f s, peak %.0f MiB: target %s\n",
              static_cast<long long>(mr.hexes), static_cast<long long>(mr.vertices), mr.materials.size(), t_read + t_mesh,
              peak, t_read + t_mesh < 15 && peak < 4096 ? "met" : "MISSED");
  if (argc > 3) {
    timer.start();
    const IO_report w = write_hex_mesh(argv[3], mesh);
    if (!w.ok()) std::fprintf(stderr, "%s\n", w.message.c_str());
    timer.stop("write mesh");
  }
  std::remove("bench_segmentation.npy");
  return 0;
}
