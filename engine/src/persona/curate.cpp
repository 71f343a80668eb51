#include "persona/persona/curate.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "core/json_fields.h"
#include "persona/core/error.h"

namespace persona {

using nlohmann::json;

namespace {
struct OpName {
  CurationEdit::Op op;
  const char* name;
};
constexpr OpName kOps[] = {
    {CurationEdit::Op::DeleteMask, "delete-mask"}, {CurationEdit::Op::MoveMask, "move-mask"},
    {CurationEdit::Op::MergeClasses, "merge"},     {CurationEdit::Op::SplitClass, "split"},
    {CurationEdit::Op::MarkPreferred, "prefer"},   {CurationEdit::Op::Prune, "prune"}};

std::string names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& n : v) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

PersonaComponent& componentOf(Persona& p, const std::string& name) {
  for (auto& c : p.components)
    if (c.component == name) return c;
  std::vector<std::string> all;
  for (const auto& c : p.components) all.push_back(c.component);
  throw InvalidArgument(
      "no component '" + name + "' in the Persona (its components: " + names(all) + ")", {}, -1,
      "component");
}

PersonaClass* findClass(PersonaComponent& c, const std::string& label) {
  for (auto& k : c.classes)
    if (k.label == label) return &k;
  return nullptr;
}

PersonaClass& classOf(PersonaComponent& c, const std::string& label, const char* field) {
  if (PersonaClass* k = findClass(c, label)) return *k;
  std::vector<std::string> all;
  for (const auto& k : c.classes) all.push_back(k.label);
  throw InvalidArgument("no class '" + label + "' in component '" + c.component +
                            "' (its classes: " + names(all) + ")",
                        {}, -1, field);
}

void checkMask(const PersonaComponent& c, const PersonaClass& k, int index) {
  const int n = static_cast<int>(k.masks.size());
  if (index < 0 || index >= n)
    throw InvalidArgument("no mask " + std::to_string(index) + " in class '" + k.label +
                              "' of component '" + c.component + "' (it has " + std::to_string(n) +
                              " masks: 0-" + std::to_string(n - 1) + ")",
                          {}, -1, "mask");
}

int oneMask(const CurationEdit& e) {
  if (e.masks.size() != 1)
    throw InvalidArgument(std::string(toString(e.op)) + " takes one mask index, given " +
                              std::to_string(e.masks.size()),
                          {}, -1, "mask");
  return e.masks.front();
}

void checkNewLabel(const PersonaComponent& c, const std::string& label) {
  if (label.empty()) throw InvalidArgument("empty class label", {}, -1, "to");
  for (unsigned char ch : label)
    if (std::isspace(ch) || std::iscntrl(ch))
      throw InvalidArgument("class label '" + label + "' holds white space", {}, -1, "to");
  for (const auto& k : c.classes)
    if (k.label == label)
      throw InvalidArgument("component '" + c.component + "' already has a class '" + label +
                                "' (move masks to it, or merge into it)",
                            {}, -1, "to");
}

std::string maskName(const PersonaComponent& c, const PersonaClass& k, int i) {
  return c.component + " " + k.label + " mask " + std::to_string(i) + " (frame " +
         std::to_string(k.masks[static_cast<std::size_t>(i)].source.frame) + ")";
}

// The preferred mask's source frame (frames are unique within a component), or -1.
int preferredFrame(const PersonaClass& k) {
  return k.preferred >= 0 && k.preferred < static_cast<int>(k.masks.size())
             ? k.masks[static_cast<std::size_t>(k.preferred)].source.frame
             : -1;
}
void setPreferredByFrame(PersonaClass& k, int frame) {
  k.preferred = -1;
  for (std::size_t i = 0; i < k.masks.size(); ++i)
    if (frame >= 0 && k.masks[i].source.frame == frame) k.preferred = static_cast<int>(i);
}

void sortMasks(PersonaClass& k) {
  const int frame = preferredFrame(k);
  std::stable_sort(k.masks.begin(), k.masks.end(), [](const PersonaMask& a, const PersonaMask& b) {
    return a.source.frame < b.source.frame;
  });
  setPreferredByFrame(k, frame);
}

// Removes mask i of k (keeping the preferred mark on the same mask) and returns it.
PersonaMask takeMask(PersonaClass& k, int i) {
  const int frame = preferredFrame(k);
  PersonaMask m = std::move(k.masks[static_cast<std::size_t>(i)]);
  k.masks.erase(k.masks.begin() + i);
  setPreferredByFrame(k, frame);
  return m;
}

void removeEmptyClasses(PersonaComponent& c) {
  c.classes.erase(std::remove_if(c.classes.begin(), c.classes.end(),
                                 [](const PersonaClass& k) { return k.masks.empty(); }),
                  c.classes.end());
}

void sortClasses(PersonaComponent& c) {
  std::sort(c.classes.begin(), c.classes.end(),
            [](const PersonaClass& a, const PersonaClass& b) { return a.label < b.label; });
}

// Validates the edit against p and returns the components it touches.
std::vector<std::string> touched(Persona& p, const CurationEdit& e) {
  using Op = CurationEdit::Op;
  if (e.op == Op::Prune) {
    if (!(e.l3Fraction > 0))
      throw InvalidArgument("l3 fraction must be greater than 0", {}, -1, "l3");
    std::vector<std::string> all;
    for (const auto& c : p.components) all.push_back(c.component);
    return all;
  }
  PersonaComponent& c = componentOf(p, e.component);
  PersonaClass& k = classOf(c, e.label, "class");
  switch (e.op) {
    case Op::DeleteMask:
      checkMask(c, k, oneMask(e));
      break;
    case Op::MoveMask:
      checkMask(c, k, oneMask(e));
      classOf(c, e.target, "to");
      if (e.target == e.label)
        throw InvalidArgument("mask is already in class '" + e.label + "'", {}, -1, "to");
      break;
    case Op::MergeClasses:
      classOf(c, e.target, "to");
      if (e.target == e.label)
        throw InvalidArgument("cannot merge class '" + e.label + "' into itself", {}, -1, "to");
      break;
    case Op::SplitClass: {
      checkNewLabel(c, e.target);
      if (e.masks.empty()) throw InvalidArgument("split takes mask indices", {}, -1, "mask");
      std::set<int> seen;
      for (int i : e.masks) {
        checkMask(c, k, i);
        if (!seen.insert(i).second)
          throw InvalidArgument("mask " + std::to_string(i) + " given twice", {}, -1, "mask");
      }
      if (seen.size() == k.masks.size())
        throw InvalidArgument(
            "split would move every mask of class '" + k.label + "' (a split leaves at least one)",
            {}, -1, "mask");
      break;
    }
    case Op::MarkPreferred:
      if (!e.masks.empty()) checkMask(c, k, oneMask(e));
      break;
    case Op::Prune:
      break;
  }
  return {e.component};
}
}  // namespace

std::string_view toString(CurationEdit::Op op) {
  for (const auto& o : kOps)
    if (o.op == op) return o.name;
  return "delete-mask";
}

CurationEdit::Op curationOpFromString(std::string_view text) {
  std::vector<std::string> all;
  for (const auto& o : kOps) {
    if (text == o.name) return o.op;
    all.push_back(o.name);
  }
  throw InvalidArgument(
      "unknown curation operation '" + std::string(text) + "' (one of: " + names(all) + ")", {}, -1,
      "op");
}

CurationResult applyCuration(Persona& p, const CurationEdit& e) {
  using Op = CurationEdit::Op;
  touched(p, e);  // validates; nothing below throws for a validated edit
  CurationResult r;
  if (e.op == Op::Prune) {
    std::vector<std::vector<int>> frames;  // per component and class: the preferred frame
    for (const auto& c : p.components) {
      frames.emplace_back();
      for (const auto& k : c.classes) frames.back().push_back(preferredFrame(k));
    }
    r.removed = prunePersona(p, e.l3Fraction, false, false);
    for (std::size_t ci = 0; ci < p.components.size(); ++ci)
      for (std::size_t ki = 0; ki < p.components[ci].classes.size(); ++ki)
        setPreferredByFrame(p.components[ci].classes[ki], frames[ci][ki]);
    char l3[32];
    std::snprintf(l3, sizeof l3, "%g", e.l3Fraction);
    r.description = std::string("pruned again with l3 = ") + l3 + ": removed " +
                    std::to_string(r.removed.size()) + " masks";
    return r;
  }
  PersonaComponent& c = componentOf(p, e.component);
  PersonaClass& k = classOf(c, e.label, "class");
  switch (e.op) {
    case Op::DeleteMask: {
      const int i = e.masks.front();
      r.description = "deleted " + maskName(c, k, i);
      takeMask(k, i);
      break;
    }
    case Op::MoveMask: {
      const int i = e.masks.front();
      r.description = "moved " + maskName(c, k, i) + " to " + e.target;
      PersonaMask m = takeMask(k, i);
      k.framesClassified = std::max(0, k.framesClassified - 1);
      PersonaClass& t = classOf(c, e.target, "to");
      t.masks.push_back(std::move(m));
      t.framesClassified += 1;
      sortMasks(t);
      break;
    }
    case Op::MergeClasses: {
      r.description = "merged " + c.component + " " + k.label + " (" +
                      std::to_string(k.masks.size()) + " masks) into " + e.target;
      PersonaClass& t = classOf(c, e.target, "to");
      for (auto& m : k.masks) t.masks.push_back(std::move(m));
      k.masks.clear();
      t.framesClassified += k.framesClassified;
      t.pruned += k.pruned;
      if (t.depthSubject != k.depthSubject) t.depthSubject = "mixed";
      sortMasks(t);
      break;
    }
    case Op::SplitClass: {
      std::vector<int> idx = e.masks;
      std::sort(idx.begin(), idx.end());
      r.description = "split " + std::to_string(idx.size()) + " masks of " + c.component + " " +
                      k.label + " into the new class " + e.target;
      PersonaClass n;
      n.label = e.target;
      n.depthSubject = k.depthSubject;
      for (auto it = idx.rbegin(); it != idx.rend(); ++it) n.masks.push_back(takeMask(k, *it));
      n.framesClassified = static_cast<int>(n.masks.size());
      k.framesClassified = std::max(0, k.framesClassified - n.framesClassified);
      sortMasks(n);
      c.classes.push_back(std::move(n));
      break;
    }
    case Op::MarkPreferred:
      if (e.masks.empty()) {
        r.description = "cleared the preferred mask of " + c.component + " " + k.label;
        k.preferred = -1;
      } else {
        r.description = "marked " + maskName(c, k, e.masks.front()) + " as preferred";
        k.preferred = e.masks.front();
      }
      break;
    case Op::Prune:
      break;
  }
  removeEmptyClasses(c);
  sortClasses(c);
  return r;
}

std::string curationReplaced(const Persona& p, const CurationEdit& e) {
  Persona copy = p;
  const std::vector<std::string> comps = touched(copy, e);
  const json file = json::parse(serializePersona(p));
  json out = json::array();
  for (const auto& c : file.at("components"))
    if (std::find(comps.begin(), comps.end(), c.at("name").get<std::string>()) != comps.end())
      out.push_back({{"component", c.at("name")}, {"classes", c.at("classes")}});
  return out.dump();
}

std::string serializeCurationEdit(const CurationEdit& e) {
  json j = {{"op", std::string(toString(e.op))}};
  if (e.op == CurationEdit::Op::Prune) {
    j["l3_fraction"] = e.l3Fraction;
  } else {
    j["component"] = e.component;
    j["class"] = e.label;
    j["masks"] = e.masks;
    if (!e.target.empty()) j["target"] = e.target;
  }
  return j.dump();
}

CurationEdit parseCurationEdit(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& ex) {
    throw FormatError(std::string("not a curation edit (") + ex.what() + ")", file);
  }
  const detail::JsonFields r{file};
  if (!j.is_object()) r.fail("", "not a curation edit (not an object)");
  CurationEdit e;
  const std::string op = r.string(r.at(j, "op", ""), "op");
  try {
    e.op = curationOpFromString(op);
  } catch (const InvalidArgument& ex) {
    r.fail("op", ex.message());
  }
  if (e.op == CurationEdit::Op::Prune) {
    e.l3Fraction = r.number(r.at(j, "l3_fraction", ""), "l3_fraction");
    return e;
  }
  e.component = r.string(r.at(j, "component", ""), "component");
  e.label = r.string(r.at(j, "class", ""), "class");
  const json& masks = r.at(j, "masks", "");
  if (!masks.is_array()) r.fail("masks", "not a list");
  for (std::size_t i = 0; i < masks.size(); ++i)
    e.masks.push_back(r.wholeNumber(masks[i], "masks[" + std::to_string(i) + "]", 0));
  if (j.contains("target")) e.target = r.string(j["target"], "target");
  return e;
}

Persona curatedPersona(Persona p, const std::vector<CurationEdit>& edits) {
  for (const auto& e : edits) applyCuration(p, e);
  return p;
}

}  // namespace persona
