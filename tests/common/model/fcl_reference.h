// FCL as the independent reference for box overlap: fcl::collide on two
// fcl::Box objects (FCL 0.7's box-box narrowphase).
#ifndef CTAB_TESTS_COMMON_MODEL_FCL_REFERENCE_H_
#define CTAB_TESTS_COMMON_MODEL_FCL_REFERENCE_H_

#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBB.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <memory>

#include "common/model/obb.h"

namespace ctab::testing {

// Two reusable fcl::CollisionObjects (no allocation per query).
class FclBoxes {
 public:
  FclBoxes()
      : a_(std::make_shared<fcl::Box<double>>(1, 1, 1)),
        b_(std::make_shared<fcl::Box<double>>(1, 1, 1)),
        oa_(a_),
        ob_(b_) {}

  // fcl::collide on a and b, with b grown by `grow_b` on every half
  // extent (clamped at 0): moving b's faces by grow_b changes the gap
  // between the boxes by between |grow_b| and sqrt(3) |grow_b|.
  bool Collide(const Obb& a, const Obb& b, double grow_b = 0.0) {
    Set(a, 0.0, a_, &oa_);
    Set(b, grow_b, b_, &ob_);
    fcl::CollisionRequest<double> request;
    fcl::CollisionResult<double> result;
    fcl::collide(&oa_, &ob_, request, result);
    return result.isCollision();
  }

 private:
  static void Set(const Obb& box, double grow, const std::shared_ptr<fcl::Box<double>>& shape,
                  fcl::CollisionObject<double>* object) {
    shape->side = 2.0 * (box.half.array() + grow).max(0.0).matrix();
    shape->computeLocalAABB();
    fcl::Transform3<double> X = fcl::Transform3<double>::Identity();
    X.linear() = box.axes;
    X.translation() = box.center;
    object->setTransform(X);
    object->computeAABB();
  }

  std::shared_ptr<fcl::Box<double>> a_, b_;
  fcl::CollisionObject<double> oa_, ob_;
};

// fcl::OBB<double>::overlap (Gottschalk's test, epsilon 1e-6), b grown by
// `grow`.
inline bool FclObbOverlap(const Obb& a, const Obb& b, double grow = 0.0) {
  fcl::OBB<double> fa, fb;
  fa.axis = a.axes;
  fa.To = a.center;
  fa.extent = a.half;
  fb.axis = b.axes;
  fb.To = b.center;
  fb.extent = (b.half.array() + grow).max(0.0).matrix();
  return fa.overlap(fb);
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_COMMON_MODEL_FCL_REFERENCE_H_
