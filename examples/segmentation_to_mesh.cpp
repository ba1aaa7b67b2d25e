// From a segmentation to a simulation-ready mesh: a labelled image (two
// grains and a spherical pore) is written as NumPy .npy, read back, meshed
// one hex per voxel with the pore removed, and written as Abaqus, VTK XML
// and Exodus II. Checks its own result. With an argument, writes the
// before/after SVG cross-sections of the tutorial into that folder.

#include <hexflow/IO/read_segmentation.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/mesh_segmentation.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

using namespace hexflow;

namespace {

/// A 24 x 16 x 8 image: label 1 for x < 12, 2 otherwise, 0 in a ball (the pore).
void write_example_npy(const std::string& file) {
  const int nx = 24, ny = 16, nz = 8;
  std::string header = "{'descr': '|u1', 'fortran_order': True, 'shape': (24, 16, 8), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::ofstream out(file, std::ios::binary);
  out << "\x93NUMPY" << '\1' << '\0' << static_cast<char>(header.size() & 0xff) << static_cast<char>(header.size() >> 8)
      << header;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double dx = i + 0.5 - 12, dy = j + 0.5 - 8, dz = k + 0.5 - 4;
        const char label = dx * dx + dy * dy + dz * dz < 16 ? 0 : (i < 12 ? 1 : 2);
        out.put(label);
      }
}

const char* colour(int label) {
  static const char* c[] = {"#ffffff", "#4e79a7", "#f28e2b", "#59a14f", "#e15759"};
  return c[label >= 0 && label < 5 ? label : 4];
}

/// The z = k layer of the image: one square per voxel.
void write_image_svg(const Label_image& im, Index k, const std::string& file) {
  const int s = 12;
  std::ofstream out(file);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << im.nx * s << "\" height=\"" << im.ny * s << "\">\n";
  for (Index j = 0; j < im.ny; ++j)
    for (Index i = 0; i < im.nx; ++i)
      out << "<rect x=\"" << i * s << "\" y=\"" << (im.ny - 1 - j) * s << "\" width=\"" << s << "\" height=\"" << s
          << "\" fill=\"" << colour(im.at(i, j, k)) << "\"/>\n";
  out << "</svg>\n";
}

/// The hexes whose bottom face lies on z = z0: their bottom quads, outlined.
void write_mesh_svg(const Hex_mesh_data& m, double z0, double width, double height, const std::string& file) {
  const double s = 12;
  std::ofstream out(file);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width * s << "\" height=\"" << height * s << "\">\n";
  for (std::size_t h = 0; h < m.hexes.size(); ++h) {
    const Point_3d& p0 = m.points[static_cast<std::size_t>(m.hexes[h][0])];
    if (std::fabs(p0[2] - z0) > 1e-9) continue;
    out << "<polygon fill=\"" << colour(m.materials[h]) << "\" stroke=\"#333\" stroke-width=\"0.6\" points=\"";
    for (int c = 0; c < 4; ++c) {
      const Point_3d& p = m.points[static_cast<std::size_t>(m.hexes[h][static_cast<std::size_t>(c)])];
      out << p[0] * s << "," << (height - p[1]) * s << (c < 3 ? " " : "");
    }
    out << "\"/>\n";
  }
  out << "</svg>\n";
}

} // namespace

int main(int argc, char** argv) {
  write_example_npy("segmentation_example.npy");

  // [snippet:segmentation]
  Label_image image;
  IO_report read = read_segmentation("segmentation_example.npy", image);
  if (!read.ok()) { std::cerr << read.message << "\n"; return 1; }

  Segmentation_mesh_parameters parameters;
  parameters.remove = {0};                  // label 0 is the pore: no hexes there
  parameters.voxel_size = {{0.5, 0.5, 0.5}};  // e.g. micrometres per voxel
  Hex_mesh_data mesh;
  Segmentation_mesh_report report = mesh_segmentation(image, mesh, parameters);
  if (!report.ok()) { std::cerr << report.message << "\n"; return 1; }
  std::cout << report.hexes << " hexes, " << report.vertices << " vertices\n";
  for (const auto& [label, count] : report.materials) std::cout << "  material " << label << ": " << count << " hexes\n";

  for (const char* file : {"segmentation_example.inp", "segmentation_example.vtu", "segmentation_example.exo"}) {
    IO_report written = write_hex_mesh(file, mesh);
    if (!written.ok()) std::cerr << written.message << "\n";
  }
  // [/snippet]

  // Checks: counts, pore removed, and the files read back unchanged.
  bool ok = image.nx == 24 && image.ny == 16 && image.nz == 8 && report.hexes + report.removed_voxels == 24 * 16 * 8 &&
            report.removed_voxels > 0 && report.materials.size() == 2 && report.materials[0].first == 1 &&
            report.materials[0].second == report.materials[1].second;
  for (const char* file : {"segmentation_example.inp", "segmentation_example.vtu", "segmentation_example.exo"}) {
    Hex_mesh_data back;
    const IO_report r = read_hex_mesh(file, back);
    if (!r.ok() && r.message.find("not built in") != std::string::npos) continue;
    const bool same = r.ok() && back.points == mesh.points && back.hexes == mesh.hexes && back.materials == mesh.materials;
    std::cout << file << (same ? ": read back unchanged\n" : ": DIFFERS\n");
    ok = ok && same;
  }
  if (argc > 1) {
    const std::string folder = argv[1];
    write_image_svg(image, 4, folder + "/06_segmentation_before.svg");
    write_mesh_svg(mesh, 4 * 0.5, 12, 8, folder + "/06_segmentation_after.svg");
  }
  std::cout << (ok ? "OK\n" : "FAILED\n");
  return ok ? 0 : 1;
}
