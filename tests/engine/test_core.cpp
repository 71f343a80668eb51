#include <QtTest>

#include "persona/core/error.h"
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
};

QTEST_APPLESS_MAIN(TestCore)
#include "test_core.moc"
