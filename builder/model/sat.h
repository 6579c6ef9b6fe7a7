// The separating axis test for two oriented boxes (Gottschalk, Lin and
// Manocha, "OBBTree", SIGGRAPH 1996): 15 candidate axes, 3 + 3 face normals
// and 9 edge cross products. Boxes are closed: touching is overlap.
#ifndef CTAB_BUILDER_MODEL_SAT_H_
#define CTAB_BUILDER_MODEL_SAT_H_

#include "builder/model/obb.h"

namespace ctab {

// True if the closed boxes a and b (same frame) share a point.
bool ObbOverlap(const Obb& a, const Obb& b) noexcept;

}  // namespace ctab

#endif  // CTAB_BUILDER_MODEL_SAT_H_
