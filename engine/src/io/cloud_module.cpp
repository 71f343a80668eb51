// libpersona_cloud.so: point clouds written through PCL's PCD and PLY writers
// (cloud_module.h). A module of its own, loaded on first use, so that pcl_io and VTK are
// loaded only by the command that exports clouds.
#include "io/cloud_module.h"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

extern "C" __attribute__((visibility("default"))) int persona_cloud_write(
    const float* xyz, const std::uint8_t* rgb, std::uint32_t cols, std::uint32_t rows, int ply,
    const char* path) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud(cols, rows);
  cloud.is_dense = false;
  for (std::size_t i = 0; i < static_cast<std::size_t>(cols) * rows; ++i) {
    pcl::PointXYZRGB& p = cloud.points[i];
    p.x = xyz[3 * i];
    p.y = xyz[3 * i + 1];
    p.z = xyz[3 * i + 2];
    p.r = rgb[3 * i];
    p.g = rgb[3 * i + 1];
    p.b = rgb[3 * i + 2];
  }
  if (!ply) return pcl::io::savePCDFileBinary(path, cloud);
  pcl::PointCloud<pcl::PointXYZRGB> measured;
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x)) measured.push_back(p);
  return pcl::io::savePLYFileBinary(path, measured);
}
