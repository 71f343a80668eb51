// Point-cloud export: what PCL reads back is the scan's grid, with the photo's colours.
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <QtTest>
#include <cmath>

#include "persona/io/cloud_export.h"
#include "persona/synth/generator.h"
#include "support/test_support.h"

using namespace persona;

class TestCloudExport : public QObject {
  Q_OBJECT
 private slots:
  void pcdIsOrganisedAndColoured() {
    SynthOptions o;
    o.subjects = 1;
    const SyntheticScan s = generateScan(o, ScanId::parse("bs000_E_HAPPY_0"));
    persona::test::TempDir dir;
    const auto file = dir.path / "scan.pcd";
    const CloudExportStats st = exportCloud(s.grid, &s.image, file);
    QCOMPARE(st.points, s.grid.validCount());
    QCOMPARE(st.holes + st.points, s.grid.size());
    pcl::PointCloud<pcl::PointXYZRGB> back;
    QCOMPARE(pcl::io::loadPCDFile(file.string(), back), 0);
    QCOMPARE(static_cast<int>(back.width), s.grid.cols);
    QCOMPARE(static_cast<int>(back.height), s.grid.rows);
    std::size_t nans = 0, checked = 0;
    for (int r = 0; r < s.grid.rows; ++r)
      for (int c = 0; c < s.grid.cols; ++c) {
        const auto& p = back.at(c, r);
        const std::size_t i = s.grid.index(r, c);
        if (!std::isfinite(p.x)) {
          ++nans;
          QVERIFY(s.grid.isHole(i));
          continue;
        }
        QVERIFY(std::abs(p.z - s.grid.z[i]) < 1e-4);
        QVERIFY(std::abs(p.x - s.grid.x[i]) < 1e-4);
        if ((r * 31 + c) % 97 == 0) {
          const std::uint8_t* px = s.image.pixel(static_cast<int>(s.grid.u[i] * s.image.width),
                                                 static_cast<int>(s.grid.v[i] * s.image.height));
          QCOMPARE(int(p.r), int(px[0]));
          QCOMPARE(int(p.g), int(px[1]));
          QCOMPARE(int(p.b), int(px[2]));
          ++checked;
        }
      }
    QCOMPARE(nans, st.holes);
    QVERIFY(checked > 100);
  }
  void plyHoldsMeasuredPoints() {
    SynthOptions o;
    o.subjects = 1;
    const SyntheticScan s = generateScan(o, ScanId::parse("bs000_N_N_0"));
    persona::test::TempDir dir;
    const auto file = dir.path / "scan.ply";
    const CloudExportStats st = exportCloud(s.grid, nullptr, file);
    QVERIFY(!st.colored);
    pcl::PointCloud<pcl::PointXYZRGB> back;
    QCOMPARE(pcl::io::loadPLYFile(file.string(), back), 0);
    QCOMPARE(back.size(), s.grid.validCount());
    for (const auto& p : back.points) QVERIFY(std::isfinite(p.z));
    // No temporary file is left beside it.
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path))
      files += e.is_regular_file();
    QCOMPARE(files, 1);
  }
  void unknownFormat() {
    BntGrid g;
    persona::test::expectError([&] { exportCloud(g, nullptr, "x.xyz"); }, "x.xyz", ".pcd or .ply");
  }
};

QTEST_APPLESS_MAIN(TestCloudExport)
#include "test_cloud_export.moc"
