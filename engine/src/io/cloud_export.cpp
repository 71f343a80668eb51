#include "persona/io/cloud_export.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "io/cloud_module.h"
#include "persona/core/error.h"
#include "persona/core/module.h"

namespace persona {

CloudExportStats exportCloud(const BntGrid& grid, const RgbImage* image,
                             const std::filesystem::path& out) {
  const std::string ext = out.extension().string();
  if (ext != ".pcd" && ext != ".ply")
    throw InvalidArgument("point cloud format must be .pcd or .ply", out);
  CloudExportStats stats;
  stats.colored = image && !image->empty();
  // Row-major like PCL's organised clouds: point (c, r) is r * cols + c.
  const std::size_t n = static_cast<std::size_t>(grid.rows) * grid.cols;
  std::vector<float> xyz(3 * n);
  std::vector<std::uint8_t> rgb(3 * n, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t i = grid.index(r, c);
      const std::size_t k = static_cast<std::size_t>(r) * grid.cols + c;
      float* p = &xyz[3 * k];
      std::uint8_t* q = &rgb[3 * k];
      if (grid.isHole(i)) {
        p[0] = p[1] = p[2] = nan;
        ++stats.holes;
        continue;
      }
      p[0] = static_cast<float>(grid.x[i]);
      p[1] = static_cast<float>(grid.y[i]);
      p[2] = static_cast<float>(grid.z[i]);
      q[0] = q[1] = q[2] = 200;
      if (stats.colored) {
        const int px = std::clamp(static_cast<int>(grid.u[i] * image->width), 0, image->width - 1);
        const int py =
            std::clamp(static_cast<int>(grid.v[i] * image->height), 0, image->height - 1);
        std::copy_n(image->pixel(px, py), 3, q);
      }
      ++stats.points;
    }
  // PCL's writers (and VTK behind them) live in a module loaded now, not at every start.
  static const auto write =
      detail::moduleFunction<PersonaCloudWrite>("cloud", "persona_cloud_write");
  const std::filesystem::path tmp = out.string() + ".tmp." + std::to_string(::getpid()) + ext;
  const int rc = write(xyz.data(), rgb.data(), static_cast<std::uint32_t>(grid.cols),
                       static_cast<std::uint32_t>(grid.rows), ext == ".ply" ? 1 : 0, tmp.c_str());
  std::error_code ec;
  if (rc != 0) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot write point cloud", out);
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot replace file: " + why, out);
  }
  return stats;
}

}  // namespace persona
