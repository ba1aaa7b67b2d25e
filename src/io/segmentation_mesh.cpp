// mesh_segmentation(): one hex per voxel (or per k^3 block), shared vertices.
// (Written here rather than on make_grid() of hexflow_mesh: the io module must
// not depend on the mesh module, and this version counts and checks memory
// before allocating, numbers vertices in grid order and downsamples.)

#include <hexflow/mesh_segmentation.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <new>
#include <unordered_map>

namespace hexflow {

Segmentation_mesh_report mesh_segmentation(const Label_image& image, Hex_mesh_data& mesh,
                                           const Segmentation_mesh_parameters& p) {
  mesh.clear();
  Segmentation_mesh_report r;
  auto refuse = [&](const std::string& m) {
    r.status = Status::invalid_input;
    r.message = m;
    return r;
  };
  if (image.nx < 1 || image.ny < 1 || image.nz < 1) return refuse("the image is empty");
  if (image.labels.size() != image.size())
    return refuse("the image has " + std::to_string(image.labels.size()) + " labels for " + std::to_string(image.nx) +
                  " x " + std::to_string(image.ny) + " x " + std::to_string(image.nz) + " voxels");
  if (p.downsample < 1) return refuse("the downsampling factor must be >= 1");
  Point_3d h = image.voxel_size, o = image.origin;
  if (p.voxel_size[0] != 0 || p.voxel_size[1] != 0 || p.voxel_size[2] != 0) h = p.voxel_size;
  if (p.override_origin) o = p.origin;
  for (int a = 0; a < 3; ++a)
    if (!(h[a] > 0) || !std::isfinite(h[a])) return refuse("voxel sizes must be positive and finite");
  const Index k = p.downsample;
  const Index nx = (image.nx + k - 1) / k, ny = (image.ny + k - 1) / k, nz = (image.nz + k - 1) / k;
  r.voxels = static_cast<Index>(image.size());
  std::vector<int> removed = p.remove;
  std::sort(removed.begin(), removed.end());

  // 1. The material of each (block) cell.
  std::vector<int> coarse;
  const std::vector<int>* cells = &image.labels;
  if (k > 1) {
    coarse.resize(static_cast<std::size_t>(nx * ny * nz));
    std::vector<int> block;
    block.reserve(static_cast<std::size_t>(k * k * k));
    for (Index K = 0; K < nz; ++K)
      for (Index J = 0; J < ny; ++J)
        for (Index I = 0; I < nx; ++I) {
          block.clear();
          for (Index kk = K * k; kk < std::min(image.nz, (K + 1) * k); ++kk)
            for (Index jj = J * k; jj < std::min(image.ny, (J + 1) * k); ++jj)
              for (Index ii = I * k; ii < std::min(image.nx, (I + 1) * k); ++ii) block.push_back(image.at(ii, jj, kk));
          std::sort(block.begin(), block.end());
          int best = block[0];
          std::size_t best_n = 0;
          for (std::size_t b = 0; b < block.size();) {
            std::size_t e = b;
            while (e < block.size() && block[e] == block[b]) ++e;
            if (e - b > best_n) { best_n = e - b; best = block[b]; }
            b = e;
          }
          coarse[static_cast<std::size_t>(I + nx * (J + ny * K))] = best;
        }
    cells = &coarse;
  }
  // 2. Count kept cells, mark used grid points.
  const Index px = nx + 1, py = ny + 1, pz = nz + 1;
  const std::uint64_t grid_points = static_cast<std::uint64_t>(px) * static_cast<std::uint64_t>(py) * static_cast<std::uint64_t>(pz);
  int last_label = 0;
  bool last_removed = false, have_last = false;
  auto is_removed = [&](int m) {
    if (!have_last || m != last_label) {
      last_label = m;
      last_removed = std::binary_search(removed.begin(), removed.end(), m);
      have_last = true;
    }
    return last_removed;
  };
  Index kept = 0;
  for (int m : *cells) kept += !is_removed(m);
  r.removed_voxels = static_cast<Index>(cells->size()) - kept;
  const std::uint64_t estimate = static_cast<std::uint64_t>(kept) * (sizeof(Hex) + sizeof(int)) +
                                 grid_points * (sizeof(Index) + sizeof(Point_3d));
  if (estimate > p.max_bytes)
    return refuse("the mesh would need about " + std::to_string(estimate >> 20) + " MiB (" + std::to_string(kept) +
                  " hexes), more than the limit of " + std::to_string(p.max_bytes >> 20) + " MiB");
  try {
    std::vector<Index> id(static_cast<std::size_t>(grid_points), -1);
    auto pid = [&](Index i, Index j, Index kk) { return static_cast<std::size_t>(i + px * (j + py * kk)); };
    std::size_t c = 0;
    for (Index K = 0; K < nz; ++K)
      for (Index J = 0; J < ny; ++J)
        for (Index I = 0; I < nx; ++I, ++c) {
          if (is_removed((*cells)[c])) continue;
          id[pid(I, J, K)] = id[pid(I + 1, J, K)] = id[pid(I, J + 1, K)] = id[pid(I + 1, J + 1, K)] = 0;
          id[pid(I, J, K + 1)] = id[pid(I + 1, J, K + 1)] = id[pid(I, J + 1, K + 1)] = id[pid(I + 1, J + 1, K + 1)] = 0;
        }
    // 3. Vertices in grid order (x fastest).
    Index nv = 0;
    for (Index& v : id)
      if (v == 0) v = nv++;
      else v = -1;
    mesh.points.resize(static_cast<std::size_t>(nv));
    std::size_t g = 0;
    for (Index K = 0; K < pz; ++K)
      for (Index J = 0; J < py; ++J)
        for (Index I = 0; I < px; ++I, ++g)
          if (id[g] >= 0)
            mesh.points[static_cast<std::size_t>(id[g])] = {{o[0] + static_cast<double>(I * k) * h[0],
                                                              o[1] + static_cast<double>(J * k) * h[1],
                                                              o[2] + static_cast<double>(K * k) * h[2]}};
    // 4. Hexes in cell order.
    mesh.hexes.resize(static_cast<std::size_t>(kept));
    mesh.materials.resize(static_cast<std::size_t>(kept));
    std::unordered_map<int, Index> counts;
    std::size_t hx = 0;
    c = 0;
    for (Index K = 0; K < nz; ++K)
      for (Index J = 0; J < ny; ++J)
        for (Index I = 0; I < nx; ++I, ++c) {
          const int m = (*cells)[c];
          if (is_removed(m)) continue;
          mesh.hexes[hx] = {{id[pid(I, J, K)], id[pid(I + 1, J, K)], id[pid(I + 1, J + 1, K)], id[pid(I, J + 1, K)],
                             id[pid(I, J, K + 1)], id[pid(I + 1, J, K + 1)], id[pid(I + 1, J + 1, K + 1)],
                             id[pid(I, J + 1, K + 1)]}};
          mesh.materials[hx++] = m;
        }
    // material counts (runs of equal labels make this cheap)
    for (std::size_t i = 0; i < mesh.materials.size();) {
      std::size_t e = i;
      while (e < mesh.materials.size() && mesh.materials[e] == mesh.materials[i]) ++e;
      counts[mesh.materials[i]] += static_cast<Index>(e - i);
      i = e;
    }
    r.materials.assign(counts.begin(), counts.end());
    std::sort(r.materials.begin(), r.materials.end());
    r.hexes = kept;
    r.vertices = nv;
  } catch (const std::bad_alloc&) {
    mesh.clear();
    return refuse("out of memory while building the mesh (" + std::to_string(kept) + " hexes)");
  }
  return r;
}

} // namespace hexflow
