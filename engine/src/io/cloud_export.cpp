#include "persona/io/cloud_export.h"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "persona/core/error.h"

namespace persona {

CloudExportStats exportCloud(const BntGrid& grid, const RgbImage* image,
                             const std::filesystem::path& out) {
  const std::string ext = out.extension().string();
  if (ext != ".pcd" && ext != ".ply")
    throw InvalidArgument("point cloud format must be .pcd or .ply", out);
  CloudExportStats stats;
  stats.colored = image && !image->empty();
  pcl::PointCloud<pcl::PointXYZRGB> cloud(static_cast<std::uint32_t>(grid.cols),
                                          static_cast<std::uint32_t>(grid.rows));
  cloud.is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t i = grid.index(r, c);
      pcl::PointXYZRGB& p = cloud.at(c, r);
      if (grid.isHole(i)) {
        p.x = p.y = p.z = nan;
        ++stats.holes;
        continue;
      }
      p.x = static_cast<float>(grid.x[i]);
      p.y = static_cast<float>(grid.y[i]);
      p.z = static_cast<float>(grid.z[i]);
      p.r = p.g = p.b = 200;
      if (stats.colored) {
        const int px = std::clamp(static_cast<int>(grid.u[i] * image->width), 0, image->width - 1);
        const int py =
            std::clamp(static_cast<int>(grid.v[i] * image->height), 0, image->height - 1);
        const std::uint8_t* rgb = image->pixel(px, py);
        p.r = rgb[0];
        p.g = rgb[1];
        p.b = rgb[2];
      }
      ++stats.points;
    }
  const std::filesystem::path tmp = out.string() + ".tmp." + std::to_string(::getpid()) + ext;
  int rc = 0;
  if (ext == ".pcd") {
    rc = pcl::io::savePCDFileBinary(tmp.string(), cloud);
  } else {
    pcl::PointCloud<pcl::PointXYZRGB> measured;
    measured.reserve(stats.points);
    for (const auto& p : cloud.points)
      if (std::isfinite(p.x)) measured.push_back(p);
    rc = pcl::io::savePLYFileBinary(tmp.string(), measured);
  }
  std::error_code ec;
  if (rc != 0) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot write point cloud", out);
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot replace file: " + ec.message(), out);
  }
  return stats;
}

}  // namespace persona
