#pragma once
// Curation of a Persona by hand (README "Persona curation"): deleting a mask, moving it to
// another class of its component, merging two classes, splitting a class, marking a class's
// preferred mask, and pruning again with another l3. Each edit is a value (CurationEdit) and
// applying it is a pure function of the Persona and the edit, so the studio, the CLI
// (`persona curate`) and the workspace's replay of stored edits give the same Persona.
//
// Masks are named by their index in the class's mask list (frame order) as the file holds
// it before the edit. Within a component a mask's source frame is unique (a frame has one
// class per component), which is how the preferred mark follows masks that move.
#include <string>
#include <string_view>
#include <vector>

#include "persona/persona/build.h"
#include "persona/persona/persona.h"

namespace persona {

struct CurationEdit {
  enum class Op {
    DeleteMask,     // masks[0] of class 'label' is removed
    MoveMask,       // masks[0] of 'label' goes to the existing class 'target'
    MergeClasses,   // every mask of 'label' goes to 'target'; 'label' disappears
    SplitClass,     // masks (indices of 'label') go to the new class 'target'
    MarkPreferred,  // masks[0] becomes 'label''s preferred mask; masks empty: no preferred mask
    Prune,          // prunePersona(l3Fraction) again (drops, does not merge); every component
  };
  Op op = Op::DeleteMask;
  std::string component;  // Prune: unused
  std::string label;      // the class edited
  std::vector<int> masks;
  std::string target;
  double l3Fraction = 0.0;  // Prune
};

std::string_view toString(CurationEdit::Op op);  // "delete-mask", "move-mask", "merge", ...
// InvalidArgument naming the text and the valid names.
CurationEdit::Op curationOpFromString(std::string_view text);

struct CurationResult {
  std::string description;            // one line: "deleted mouth LFAU_12 mask 2 (frame 41)"
  std::vector<PruneRemoval> removed;  // Prune: what it removed
};

// Applies the edit to p. InvalidArgument (one line, p unchanged) naming the component, class
// or mask that does not exist, a target class that exists or not as the operation needs, an
// edit that would empty a class other than by deleting or moving its last mask (a class
// left without masks is removed: the file holds no empty class).
// Statistics follow the masks: a moved mask takes one classified frame with it, a merge sums
// frames and pruned counts, a split's new class has as many frames as masks; a deleted
// mask's frame stays counted (it was classified so).
CurationResult applyCuration(Persona& p, const CurationEdit& edit);

// The classes the edit replaces, as JSON text in the Persona file's class form
// ({"component", "classes": [...]} per component touched): what a store of edits keeps
// beside the edit (enough to undo it without replaying). Validates like applyCuration.
std::string curationReplaced(const Persona& p, const CurationEdit& edit);

// The edit's arguments as one JSON object and back (a store of edits; `persona curate
// --json`). FormatError naming 'fileForErrors' for malformed text.
std::string serializeCurationEdit(const CurationEdit& edit);
CurationEdit parseCurationEdit(const std::string& json, const std::string& fileForErrors);

// The Persona after the edits, in order (each validated against the Persona it meets).
Persona curatedPersona(Persona original, const std::vector<CurationEdit>& edits);

}  // namespace persona
