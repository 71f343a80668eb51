#pragma once
// Private to the engine: the interface of the point-cloud module libpersona_cloud.so (PCL's
// writers, which bring VTK: about 70 shared libraries), loaded through core/module.h only by
// `persona export-cloud`.
#include <cstdint>

extern "C" {
// Writes an organised cloud of cols x rows points: xyz (3 floats per point, NaN at holes) and
// rgb (3 bytes per point). ply != 0: binary PLY of the measured points only; else binary PCD,
// organised. PCL's return code: 0 on success.
using PersonaCloudWrite = int (*)(const float* xyz, const std::uint8_t* rgb, std::uint32_t cols,
                                  std::uint32_t rows, int ply, const char* path);
}
