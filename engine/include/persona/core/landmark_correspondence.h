#pragma once
// Where the two landmark schemes of persona/core/landmarks.h mark the same place on the face.
namespace persona::bosphorus {

// The iBUG point at the place of Bosphorus landmark 'index' (file order), or -1 for the two
// nose saddle points (the 68 have none there); docs/formats.md has the table. Throws
// InvalidArgument for an index outside 0..21.
int ibugCounterpart(int index);

}  // namespace persona::bosphorus
