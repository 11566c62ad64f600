// Times the kinematics one wbc step needs, done by Pinocchio on the same URDF:
// forward kinematics, frame placements, the Jacobians of L_FOOT, R_FOOT and
// WAIST (LOCAL_WORLD_ALIGNED) and the Jacobian of the centre of mass.
//
// Three ways are timed and all reported (kinematics_ways.hpp, shared with
// benches/scale/fk_scale.cpp).
// The figure to compare with is the fastest of the three. All are timed on the
// fixed-base model (as wbc's) and on the free-flyer model (a floating root
// joint, Pinocchio's usual humanoid model), reported side by side.
//
// Usage: fk_bench URDF ITERATIONS LEFT_FOOT RIGHT_FOOT BODY [JOINT=VALUE ...]: the
// frames and the posture come from the robot description (run.sh reads them
// from models/hoap3.robot.toml); prints one JSON object.

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "kinematics_ways.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

namespace pin = pinocchio;

namespace {

// The start posture, as `wbc` starts from it, and the frames of the three
// Jacobians: from the command line.
std::vector<std::pair<std::string, double>> kPosture;
std::string kLeftFoot, kRightFoot, kBody;

double now_ns() {
  return std::chrono::duration<double, std::nano>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Median over `batches` of the mean time of `per_batch` calls, in ns.
template <typename F>
double median_ns(F&& f, int batches, int per_batch) {
  std::vector<double> t(batches);
  for (int b = 0; b < batches; ++b) {
    const double start = now_ns();
    for (int i = 0; i < per_batch; ++i) f(i);
    t[b] = (now_ns() - start) / per_batch;
  }
  std::nth_element(t.begin(), t.begin() + batches / 2, t.end());
  return t[batches / 2];
}

// The timings of one model: the fastest of `separate`, `shared` and `lean`, and FK alone.
struct Timings {
  int nq = 0;
  double separate = 0.0, shared = 0.0, lean = 0.0, fk = 0.0;
  double best() const { return std::min({separate, shared, lean}); }
};

Timings time_model(const pin::Model& model, int batches, int per_batch,
                   double& sink) {
  pin::Data data(model);
  Eigen::VectorXd q = pin::neutral(model);
  for (const auto& [name, value] : kPosture) {
    if (model.existJointName(name)) {
      q[model.idx_qs[model.getJointId(name)]] = value;
    }
  }
  const auto frame = [&](const char* name) {
    if (!model.existFrame(name)) {
      std::fprintf(stderr, "no frame %s in the model\n", name);
      std::exit(3);
    }
    return model.getFrameId(name);
  };
  const pin::FrameIndex lf = frame(kLeftFoot.c_str()),
                        rf = frame(kRightFoot.c_str()),
                        waist = frame(kBody.c_str());
  // The last joint's coordinate (never the root's), nudged in the loops.
  const int k = model.nq - 1;

  kinematics_ways::Frames f(model, lf, rf, waist);
  const double off = kinematics_ways::disagreement(model, q, f);
  if (!(off < 1e-12)) {
    std::fprintf(stderr, "the three ways disagree by %g\n", off);
    std::exit(4);
  }

  // Tiny changes of q so that nothing can be hoisted out of the loop.
  Eigen::VectorXd qi = q;
  const auto separate = [&](int i) {
    qi[k] = q[k] + 1e-9 * (i & 7);
    sink += kinematics_ways::separate(model, data, qi, f);
  };
  const auto shared = [&](int i) {
    qi[k] = q[k] + 1e-9 * (i & 7);
    sink += kinematics_ways::shared(model, data, qi, f);
  };
  const auto lean = [&](int i) {
    qi[k] = q[k] + 1e-9 * (i & 7);
    sink += kinematics_ways::lean(model, data, qi, f);
  };
  const auto fk_only = [&](int i) {
    qi[k] = q[k] + 1e-9 * (i & 7);
    pin::forwardKinematics(model, data, qi);
    pin::updateFramePlacements(model, data);
    sink += data.oMf[lf].translation()[0];
  };

  // Warm up, then time.
  median_ns(separate, 100, per_batch);
  median_ns(shared, 100, per_batch);
  median_ns(lean, 100, per_batch);
  Timings t;
  t.nq = model.nq;
  t.separate = median_ns(separate, batches, per_batch);
  t.shared = median_ns(shared, batches, per_batch);
  t.lean = median_ns(lean, batches, per_batch);
  t.fk = median_ns(fk_only, batches, per_batch);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr,
                 "usage: %s URDF ITERATIONS LEFT_FOOT RIGHT_FOOT BODY "
                 "[JOINT=VALUE ...]\n",
                 argv[0]);
    return 2;
  }
  const long iterations = std::atol(argv[2]);
  kLeftFoot = argv[3];
  kRightFoot = argv[4];
  kBody = argv[5];
  for (int i = 6; i < argc; ++i) {
    const std::string pair = argv[i];
    const auto eq = pair.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "not JOINT=VALUE: %s\n", argv[i]);
      return 2;
    }
    kPosture.emplace_back(pair.substr(0, eq), std::atof(pair.c_str() + eq + 1));
  }
  const int per_batch = 100;
  const int batches = static_cast<int>(std::max(1L, iterations / per_batch));

  pin::Model fixed, flyer;
  pin::urdf::buildModel(argv[1], fixed);  // fixed base, as wbc
  pin::urdf::buildModel(argv[1], pin::JointModelFreeFlyer(), flyer);
  double sink = 0.0;
  const Timings f = time_model(fixed, batches, per_batch, sink);
  const Timings ff = time_model(flyer, batches, per_batch, sink);

  // A cross-check of the model: the CoM at the posture, root frame.
  pin::Data data(fixed);
  Eigen::VectorXd q = pin::neutral(fixed);
  for (const auto& [name, value] : kPosture) {
    if (fixed.existJointName(name)) {
      q[fixed.idx_qs[fixed.getJointId(name)]] = value;
    }
  }
  pin::centerOfMass(fixed, data, q);
  const Eigen::Vector3d c = data.com[0];

  std::printf(
      "{\"library\":\"pinocchio %s\",\"nq\":%d,\"iterations\":%ld,"
      "\"fk_frames_ns\":%.1f,\"kinematics_separate_ns\":%.1f,"
      "\"kinematics_shared_ns\":%.1f,\"kinematics_lean_ns\":%.1f,"
      "\"kinematics_ns\":%.1f,"
      "\"free_flyer\":{\"nq\":%d,\"fk_frames_ns\":%.1f,"
      "\"kinematics_separate_ns\":%.1f,\"kinematics_shared_ns\":%.1f,"
      "\"kinematics_lean_ns\":%.1f,\"kinematics_ns\":%.1f},"
      "\"mass\":%.6f,\"com\":[%.9f,%.9f,%.9f],\"sink\":%g}\n",
      PINOCCHIO_VERSION, f.nq, static_cast<long>(batches) * per_batch, f.fk,
      f.separate, f.shared, f.lean, f.best(), ff.nq, ff.fk, ff.separate,
      ff.shared, ff.lean, ff.best(), pin::computeTotalMass(fixed), c[0], c[1], c[2], sink * 0.0);
  return 0;
}
