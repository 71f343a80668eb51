// Curation of a Persona (persona/curate.h): each operation on a small hand-made Persona,
// argument checks naming what is missing, the preferred mask following its mask, pruning
// again as its preview said, and edits as JSON.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "persona/persona/curate.h"
#include "support/curation_persona.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::curationPersona;
using persona::test::expectError;

namespace {
using persona::test::curationEdit;

std::vector<int> frames(const Persona& p, const std::string& component, const std::string& label) {
  std::vector<int> out;
  const PersonaClass* k = p.find(component)->find(label);
  if (!k) return {-1};
  for (const auto& m : k->masks) out.push_back(m.source.frame);
  return out;
}

using Op = CurationEdit::Op;
}  // namespace

class TestCurate : public QObject {
  Q_OBJECT
 private slots:
  void deleteMask() {
    Persona p = curationPersona();
    const auto r = applyCuration(p, curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {1}));
    QCOMPARE(frames(p, "mouth", "LFAU_12"), (std::vector<int>{0, 4, 6}));
    QCOMPARE(p.maskCount(), curationPersona().maskCount() - 1);
    QVERIFY2(r.description.find("frame 2") != std::string::npos, r.description.c_str());
    // A deleted mask's frame stays counted as classified.
    QCOMPARE(p.find("mouth")->find("LFAU_12")->framesClassified, 4);
    // The last mask of a class: the class goes (the file holds no empty class).
    applyCuration(p, curationEdit(Op::DeleteMask, "left_eye", "N", {0}));
    applyCuration(p, curationEdit(Op::DeleteMask, "left_eye", "N", {0}));
    QVERIFY(p.find("left_eye")->classes.empty());
    QVERIFY(parsePersona(serializePersona(p), "x").find("left_eye")->classes.empty());
  }

  void argumentsAreChecked() {
    Persona p = curationPersona();
    const std::string before = serializePersona(p);
    expectError([&] { applyCuration(p, curationEdit(Op::DeleteMask, "nose", "N", {0})); },
                "no component 'nose'", "mouth, left_eye");
    expectError([&] { applyCuration(p, curationEdit(Op::DeleteMask, "mouth", "LFAU_99", {0})); },
                "no class 'LFAU_99' in component 'mouth'", "LFAU_12, LFAU_25, N");
    expectError([&] { applyCuration(p, curationEdit(Op::DeleteMask, "mouth", "LFAU_25", {2})); },
                "no mask 2 in class 'LFAU_25'", "it has 2 masks");
    expectError(
        [&] {
          applyCuration(p, curationEdit(Op::DeleteMask, "mouth", "LFAU_25", {0, 1}));
        },
        "one mask index");
    expectError(
        [&] { applyCuration(p, curationEdit(Op::MoveMask, "mouth", "LFAU_25", {0}, "LFAU_7")); },
        "no class 'LFAU_7'");
    expectError([&] { applyCuration(p, curationEdit(Op::MoveMask, "mouth", "N", {0}, "N")); },
                "already in class 'N'");
    expectError([&] { applyCuration(p, curationEdit(Op::MergeClasses, "mouth", "N", {}, "N")); },
                "into itself");
    expectError(
        [&] { applyCuration(p, curationEdit(Op::SplitClass, "mouth", "N", {0}, "LFAU_12")); },
        "already has a class 'LFAU_12'");
    expectError(
        [&] {
          applyCuration(p, curationEdit(Op::SplitClass, "mouth", "N", {0, 1}, "X"));
        },
        "every mask of class 'N'");
    expectError(
        [&] {
          applyCuration(p, curationEdit(Op::SplitClass, "mouth", "LFAU_12", {1, 1}, "X"));
        },
        "given twice");
    expectError(
        [&] { applyCuration(p, curationEdit(Op::SplitClass, "mouth", "LFAU_12", {1}, "a b")); },
        "white space");
    CurationEdit prune;
    prune.op = Op::Prune;
    expectError([&] { applyCuration(p, prune); }, "l3");
    expectError([&] { curationOpFromString("rename"); }, "unknown curation operation 'rename'",
                "delete-mask");
    // A refused edit changes nothing.
    QVERIFY(serializePersona(p) == before);
  }

  void moveMask() {
    Persona p = curationPersona();
    applyCuration(p, curationEdit(Op::MoveMask, "mouth", "LFAU_12", {1}, "LFAU_25"));
    QCOMPARE(frames(p, "mouth", "LFAU_12"), (std::vector<int>{0, 4, 6}));
    QCOMPARE(frames(p, "mouth", "LFAU_25"), (std::vector<int>{1, 2, 3}));
    QCOMPARE(p.find("mouth")->find("LFAU_12")->framesClassified, 3);
    QCOMPARE(p.find("mouth")->find("LFAU_25")->framesClassified, 3);
    // The mask moved as it was.
    const Persona o = curationPersona();
    QVERIFY(p.find("mouth")->find("LFAU_25")->masks[1].vertices ==
            o.find("mouth")->find("LFAU_12")->masks[1].vertices);
  }

  void mergeAndSplit() {
    Persona p = curationPersona();
    applyCuration(p, curationEdit(Op::MergeClasses, "mouth", "N", {}, "LFAU_25"));
    QCOMPARE(frames(p, "mouth", "LFAU_25"), (std::vector<int>{1, 3, 5, 7}));
    QVERIFY(!p.find("mouth")->find("N"));
    QCOMPARE(p.find("mouth")->find("LFAU_25")->framesClassified, 4);

    applyCuration(p, curationEdit(Op::SplitClass, "mouth", "LFAU_12", {3, 2}, "LFAU_12+"));
    QCOMPARE(frames(p, "mouth", "LFAU_12"), (std::vector<int>{0, 2}));
    QCOMPARE(frames(p, "mouth", "LFAU_12+"), (std::vector<int>{4, 6}));
    // Classes stay sorted by label, as the file requires.
    const auto& cl = p.find("mouth")->classes;
    for (std::size_t i = 1; i < cl.size(); ++i) QVERIFY(cl[i - 1].label < cl[i].label);
    QCOMPARE(p.find("mouth")->find("LFAU_12+")->framesClassified, 2);
    QVERIFY(parsePersona(serializePersona(p), "x").find("mouth")->find("LFAU_12+"));
  }

  void preferredFollowsItsMask() {
    Persona p = curationPersona();
    // Uncurated files have no "preferred" key: their bytes and identity stay as they were.
    QVERIFY(serializePersona(p).find("preferred") == std::string::npos);
    applyCuration(p, curationEdit(Op::MarkPreferred, "mouth", "LFAU_12", {2}));  // frame 4
    QCOMPARE(p.find("mouth")->find("LFAU_12")->preferred, 2);
    applyCuration(p, curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {0}));
    QCOMPARE(p.find("mouth")->find("LFAU_12")->preferred, 1);
    applyCuration(p,
                  curationEdit(Op::MoveMask, "mouth", "LFAU_25", {0}, "LFAU_12"));  // frame 1 first
    QCOMPARE(p.find("mouth")->find("LFAU_12")->preferred, 2);
    const std::string text = serializePersona(p);
    const auto j = nlohmann::json::parse(text);
    QCOMPARE(j["components"][0]["classes"][0]["preferred"].get<int>(), 2);
    QCOMPARE(parsePersona(text, "x").find("mouth")->find("LFAU_12")->preferred, 2);
    // Deleting the preferred mask clears the mark; prefer with no mask clears it too.
    Persona q = p;
    applyCuration(q, curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {2}));
    QCOMPARE(q.find("mouth")->find("LFAU_12")->preferred, -1);
    applyCuration(p, curationEdit(Op::MarkPreferred, "mouth", "LFAU_12", {}));
    QCOMPARE(p.find("mouth")->find("LFAU_12")->preferred, -1);
    // A preferred index beyond the class is refused when reading, naming the field.
    auto bad = j;
    bad["components"][0]["classes"][0]["preferred"] = 9;
    expectError([&] { parsePersona(bad.dump(), "bad.json"); }, "bad.json",
                "components[0].classes[0].preferred");
  }

  void pruneAsPreviewed() {
    Persona p = curationPersona();
    applyCuration(p, curationEdit(Op::MarkPreferred, "mouth", "LFAU_12", {3}));  // frame 6
    // The preview (dry run) names what pruning would remove and changes nothing.
    Persona preview = p;
    const auto would = prunePersona(preview, 0.02, true);
    QVERIFY(serializePersona(preview) == serializePersona(p));
    CurationEdit e;
    e.op = Op::Prune;
    e.l3Fraction = 0.02;  // mouth l3 0.8 mm, eye 0.6 mm
    const auto r = applyCuration(p, e);
    QCOMPARE(r.removed.size(), would.size());
    for (std::size_t i = 0; i < would.size(); ++i)
      QCOMPARE(r.removed[i].source.frame, would[i].source.frame);
    // Shifts 0, 0.5, 3.0, 3.2: frames 2 and 6 go; N 0.1/0.2 keeps frame 5; eye keeps frame 0.
    QCOMPARE(frames(p, "mouth", "LFAU_12"), (std::vector<int>{0, 4}));
    QCOMPARE(frames(p, "mouth", "LFAU_25"), (std::vector<int>{1, 3}));
    QCOMPARE(frames(p, "mouth", "N"), (std::vector<int>{5}));
    QCOMPARE(frames(p, "left_eye", "N"), (std::vector<int>{0}));
    QCOMPARE(p.find("mouth")->find("LFAU_12")->preferred, -1);  // its mask was pruned
    QCOMPARE(p.find("mouth")->find("LFAU_12")->pruned, 2);
    QVERIFY(p.prune.applied);
  }

  void editsAsJsonAndReplay() {
    const std::vector<CurationEdit> edits = {
        curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {1}),
        curationEdit(Op::MoveMask, "mouth", "N", {0}, "LFAU_25"),
        curationEdit(Op::SplitClass, "mouth", "LFAU_25", {2}, "LFAU_25b"),
        curationEdit(Op::MarkPreferred, "left_eye", "N", {1}),
    };
    Persona step = curationPersona();
    for (const auto& e : edits) {
      const CurationEdit back = parseCurationEdit(serializeCurationEdit(e), "edits");
      QVERIFY(serializeCurationEdit(back) == serializeCurationEdit(e));
      applyCuration(step, back);
    }
    QVERIFY(serializePersona(curatedPersona(curationPersona(), edits)) == serializePersona(step));
    expectError([] { parseCurationEdit(R"({"op": "delete-mask", "class": "N"})", "ws"); }, "ws",
                "component");
    expectError([] { parseCurationEdit(R"({"op": "fly"})", "ws"); }, "unknown curation operation");
    // What an edit replaced: the touched component's classes as they were.
    const auto replaced = nlohmann::json::parse(curationReplaced(curationPersona(), edits[0]));
    QCOMPARE(replaced.size(), std::size_t(1));
    QCOMPARE(replaced[0]["component"].get<std::string>(), std::string("mouth"));
    QCOMPARE(replaced[0]["classes"][0]["masks"].size(), std::size_t(4));
  }
};

QTEST_APPLESS_MAIN(TestCurate)
#include "test_curate.moc"
