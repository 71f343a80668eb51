#pragma once
// Exports a scan's depth grid as a point cloud for other tools (CloudCompare, MeshLab,
// PCL programs), through PCL's writers: binary PCD keeps the grid organised (width = cols,
// height = rows, NaN at holes); binary PLY holds the measured points only.
#include <filesystem>

#include "persona/core/image.h"
#include "persona/scan/bosphorus.h"

namespace persona {

struct CloudExportStats {
  std::size_t points = 0;  // measured points written
  std::size_t holes = 0;   // cells without a measurement
  bool colored = false;
};

// Format from the extension (.pcd or .ply; InvalidArgument otherwise). With an image, each
// point takes the colour of its pixel (U·width, V·height). Atomic: written to a temporary
// file beside 'out', then renamed.
CloudExportStats exportCloud(const BntGrid& grid, const RgbImage* image,
                             const std::filesystem::path& out);

}  // namespace persona
