// The three ways Pinocchio can compute what one wbc step reads (the forward
// kinematics, the placements and LOCAL_WORLD_ALIGNED Jacobians of the two
// feet and the body, and the Jacobian of the centre of mass), shared by
// fk_bench.cpp (HOAP-3 against wbc) and ../scale/fk_scale.cpp (any URDF):
//   separate: forwardKinematics + updateFramePlacements + computeFrameJacobian
//             x3 + jacobianCenterOfMass(q)  (each call on its own)
//   shared:   computeJointJacobians + updateFramePlacements + getFrameJacobian
//             x3 + jacobianCenterOfMass(data)  (one pass, then read-outs)
//   lean:     computeJointJacobians + getFrameJacobian x3 +
//             jacobianCenterOfMass(data): what a controller that reads those
//             three frames needs (getFrameJacobian places its frame, in
//             data.oMf, from the joints' placements; no other frame is placed)
// The figure to compare with is the fastest. Each returns a sum of entries of
// what it computed, which the caller keeps, so that nothing is left out.
#pragma once

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>

namespace kinematics_ways {

namespace pin = pinocchio;

// The three frames and their Jacobians' storage.
struct Frames {
  pin::FrameIndex left, right, body;
  pin::Data::Matrix6x jl, jr, jb;
  Frames(const pin::Model& model, pin::FrameIndex l, pin::FrameIndex r, pin::FrameIndex b)
      : left(l), right(r), body(b), jl(pin::Data::Matrix6x::Zero(6, model.nv)), jr(jl), jb(jl) {}
  double read(const pin::Data::Matrix3x& jc) const {
    return jl(0, 0) + jr(1, 0) + jb(2, 0) + jc(0, 0);
  }
};

inline double separate(const pin::Model& model, pin::Data& data, const Eigen::VectorXd& q,
                       Frames& f) {
  pin::forwardKinematics(model, data, q);
  pin::updateFramePlacements(model, data);
  pin::computeFrameJacobian(model, data, q, f.left, pin::LOCAL_WORLD_ALIGNED, f.jl);
  pin::computeFrameJacobian(model, data, q, f.right, pin::LOCAL_WORLD_ALIGNED, f.jr);
  pin::computeFrameJacobian(model, data, q, f.body, pin::LOCAL_WORLD_ALIGNED, f.jb);
  return f.read(pin::jacobianCenterOfMass(model, data, q, false));
}

inline double shared(const pin::Model& model, pin::Data& data, const Eigen::VectorXd& q,
                     Frames& f) {
  pin::computeJointJacobians(model, data, q);
  pin::updateFramePlacements(model, data);
  pin::getFrameJacobian(model, data, f.left, pin::LOCAL_WORLD_ALIGNED, f.jl);
  pin::getFrameJacobian(model, data, f.right, pin::LOCAL_WORLD_ALIGNED, f.jr);
  pin::getFrameJacobian(model, data, f.body, pin::LOCAL_WORLD_ALIGNED, f.jb);
  return f.read(pin::jacobianCenterOfMass(model, data, false));
}

inline double lean(const pin::Model& model, pin::Data& data, const Eigen::VectorXd& q,
                   Frames& f) {
  pin::computeJointJacobians(model, data, q);
  pin::getFrameJacobian(model, data, f.left, pin::LOCAL_WORLD_ALIGNED, f.jl);
  pin::getFrameJacobian(model, data, f.right, pin::LOCAL_WORLD_ALIGNED, f.jr);
  pin::getFrameJacobian(model, data, f.body, pin::LOCAL_WORLD_ALIGNED, f.jb);
  return f.read(pin::jacobianCenterOfMass(model, data, false)) +
         data.oMf[f.left].translation()[0];
}

// The largest difference between what the three ways compute at q (the
// Jacobians and the three frames' placements): they must agree, or the
// timing would compare different work.
inline double disagreement(const pin::Model& model, const Eigen::VectorXd& q, Frames f) {
  pin::Data data(model);
  // What a way computes: the three Jacobians side by side, the three
  // placements side by side, the CoM Jacobian.
  struct Out {
    Eigen::MatrixXd jacobians, placements, com;
  };
  const auto run = [&](auto&& way) {
    way(model, data, q, f);
    Out out{Eigen::MatrixXd(6, 3 * model.nv), Eigen::MatrixXd(4, 12), data.Jcom};
    out.jacobians << f.jl, f.jr, f.jb;
    out.placements << data.oMf[f.left].toHomogeneousMatrix(),
        data.oMf[f.right].toHomogeneousMatrix(), data.oMf[f.body].toHomogeneousMatrix();
    return out;
  };
  const Out a = run(separate), b = run(shared), c = run(lean);
  double worst = 0.0;
  for (const Out* o : {&a, &c}) {
    worst = std::max({worst, (o->jacobians - b.jacobians).cwiseAbs().maxCoeff(),
                      (o->placements - b.placements).cwiseAbs().maxCoeff(),
                      (o->com - b.com).cwiseAbs().maxCoeff()});
  }
  return worst;
}

}  // namespace kinematics_ways
