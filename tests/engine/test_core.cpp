#include <QtTest>

#include "persona/core/error.h"
#include "persona/core/landmark_correspondence.h"
#include "persona/core/landmarks.h"
#include "persona/core/pts.h"

class TestCore : public QObject {
  Q_OBJECT
 private slots:
  void mirrorIsAnInvolution() {
    for (int i = 0; i < persona::ibug::kCount; ++i)
      QCOMPARE(persona::ibug::mirror(persona::ibug::mirror(i)), i);
    QCOMPARE(persona::ibug::mirror(36), 45);
  }

  void bosphorusCounterpartsMirrorLikeTheirLabels() {
    namespace b = persona::bosphorus;
    QCOMPARE(b::ibugCounterpart(b::NoseTip), persona::ibug::kNoseTip);
    QCOMPARE(b::ibugCounterpart(b::ChinMiddle), 8);
    QCOMPARE(b::ibugCounterpart(b::NoseSaddleLeft), -1);
    // Swapping "left" and "right" in a label gives the mirror-image iBUG point.
    int pairs = 0;
    for (int i = 0; i < b::kCount; ++i) {
      std::string mirrored(b::label(i));
      for (char& c : mirrored) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      using Swap = std::pair<const char*, const char*>;
      for (auto [from, to] : {Swap{"left", "#"}, Swap{"right", "left"}, Swap{"#", "right"}})
        if (auto at = mirrored.find(from); at != std::string::npos)
          mirrored.replace(at, std::string_view(from).size(), to);
      const int j = b::indexOfLabel(mirrored);
      QVERIFY2(j >= 0, mirrored.c_str());
      if (b::ibugCounterpart(i) < 0) {
        QCOMPARE(b::ibugCounterpart(j), -1);
        continue;
      }
      QCOMPARE(persona::ibug::mirror(b::ibugCounterpart(i)), b::ibugCounterpart(j));
      pairs += i != j ? 1 : 0;
    }
    QCOMPARE(pairs, 14);  // 7 left/right pairs with a counterpart
    QVERIFY_EXCEPTION_THROWN(b::ibugCounterpart(22), persona::InvalidArgument);
  }
};

QTEST_APPLESS_MAIN(TestCore)
#include "test_core.moc"
