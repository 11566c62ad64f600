// Pinocchio's side of `wbc bench-scale`: the kinematics one controller step
// needs, on any URDF file, with the foot and body frames named on the command
// line: forward kinematics, frame placements, the Jacobians of the two feet
// and of the body (LOCAL_WORLD_ALIGNED) and the Jacobian of the centre of mass.
//
// As benches/pinocchio/fk_bench.cpp, the three ways of
// benches/pinocchio/kinematics_ways.hpp are timed and the fastest is the
// figure. The median is over batches of calls (the mean
// of each; up to 100 calls, fewer for the larger models, so that a batch lasts
// about 20 us and is seldom cut by the scheduler on a loaded machine, as in
// `wbc bench-scale`); the p99 over single calls of the fastest way, each timed
// with one clock read. Both on the fixed-base model and the free-flyer model.
// The posture is the neutral one; URDF mimic tags are ignored (Pinocchio's
// default), so mimicking joints are independent, as in wbc's run.
//
// Usage: fk_scale URDF LEFT_FOOT RIGHT_FOOT BODY [ITERATIONS]; prints one
// JSON object.

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "../pinocchio/kinematics_ways.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace pin = pinocchio;

namespace {

using Clock = std::chrono::steady_clock;

double since_ns(Clock::time_point start) {
  return std::chrono::duration<double, std::nano>(Clock::now() - start)
      .count();
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Nearest-rank 99th percentile.
double p99(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(0.99 * v.size()));
  return v[std::max<size_t>(rank, 1) - 1];
}

constexpr int kPerBatch = 100;    // the most calls in a batch
constexpr double kBatchNs = 20e3;  // the time a batch aims at

template <typename F>
double batch_median_ns(F&& f, long calls, int per_batch) {
  const long batches = std::max(1L, calls / per_batch);
  std::vector<double> t(batches);
  for (long b = 0; b < batches; ++b) {
    const auto start = Clock::now();
    for (int i = 0; i < per_batch; ++i) f(static_cast<int>(b * per_batch + i));
    t[b] = since_ns(start) / per_batch;
  }
  return median(t);
}

template <typename F>
std::vector<double> single_calls_ns(F&& f, long calls) {
  std::vector<double> t(calls);
  for (long i = 0; i < calls; ++i) {
    const auto start = Clock::now();
    f(static_cast<int>(i));
    t[i] = since_ns(start);
  }
  return t;
}

// Calls per batch so that a batch lasts about kBatchNs, for calls of call_ns.
int per_batch(double call_ns) {
  const double n = std::floor(kBatchNs / std::max(call_ns, 1.0));
  return static_cast<int>(std::clamp(n, 1.0, static_cast<double>(kPerBatch)));
}

struct Timings {
  int nq = 0, nv = 0, batch = 0;
  double separate = 0.0, shared = 0.0, lean = 0.0, p99 = 0.0;
  double best() const { return std::min({separate, shared, lean}); }
};

Timings time_model(const pin::Model& model, const char* const names[3],
                   long calls, double& sink) {
  pin::FrameIndex ids[3];
  for (int k = 0; k < 3; ++k) {
    if (!model.existFrame(names[k])) {
      std::fprintf(stderr, "fk_scale: no frame '%s' in the model\n", names[k]);
      std::exit(3);
    }
    ids[k] = model.getFrameId(names[k]);
  }
  const pin::FrameIndex lf = ids[0], rf = ids[1], body = ids[2];
  pin::Data data(model);
  const Eigen::VectorXd q = pin::neutral(model);
  Eigen::VectorXd qi = q;
  // The last coordinate (a joint's, never the free flyer's), nudged in the
  // loops so that nothing can be hoisted out of them.
  const int k = model.nq - 1;
  kinematics_ways::Frames f(model, lf, rf, body);
  const double off = kinematics_ways::disagreement(model, q, f);
  if (!(off < 1e-12)) {
    std::fprintf(stderr, "fk_scale: the three ways disagree by %g\n", off);
    std::exit(4);
  }

  const auto separate = [&](int i) {
    if (k >= 0) qi[k] = q[k] + 1e-9 * (i & 7);
    sink += kinematics_ways::separate(model, data, qi, f);
  };
  const auto shared = [&](int i) {
    if (k >= 0) qi[k] = q[k] + 1e-9 * (i & 7);
    sink += kinematics_ways::shared(model, data, qi, f);
  };
  const auto lean = [&](int i) {
    if (k >= 0) qi[k] = q[k] + 1e-9 * (i & 7);
    sink += kinematics_ways::lean(model, data, qi, f);
  };

  const long warm = std::min(calls, 10000L);
  const int batch = per_batch(std::min({median(single_calls_ns(separate, warm)),
                                        median(single_calls_ns(shared, warm)),
                                        median(single_calls_ns(lean, warm))}));
  Timings t;
  t.nq = model.nq;
  t.nv = model.nv;
  t.batch = batch;
  t.separate = batch_median_ns(separate, calls, batch);
  t.shared = batch_median_ns(shared, calls, batch);
  t.lean = batch_median_ns(lean, calls, batch);
  const double best = t.best();
  t.p99 = best == t.lean     ? p99(single_calls_ns(lean, calls))
          : best == t.shared ? p99(single_calls_ns(shared, calls))
                             : p99(single_calls_ns(separate, calls));
  return t;
}

void print_timings(const char* key, const Timings& t) {
  std::printf(
      "\"%s\":{\"nq\":%d,\"nv\":%d,\"kinematics_separate_ns\":%.1f,"
      "\"kinematics_shared_ns\":%.1f,\"kinematics_lean_ns\":%.1f,"
      "\"kinematics_ns\":%.1f,\"kinematics_p99_ns\":%.1f,"
      "\"kinematics_batch\":%d}",
      key, t.nq, t.nv, t.separate, t.shared, t.lean, t.best(), t.p99, t.batch);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: %s URDF LEFT_FOOT RIGHT_FOOT BODY [ITERATIONS]\n",
                 argv[0]);
    return 2;
  }
  long calls = 20000;
  if (argc > 5) {
    char* end = nullptr;
    calls = std::strtol(argv[5], &end, 10);
    if (*end != '\0' || calls < kPerBatch) {
      std::fprintf(stderr, "fk_scale: ITERATIONS must be an integer >= %d\n",
                   kPerBatch);
      return 2;
    }
  }
  const char* const frames[3] = {argv[2], argv[3], argv[4]};
  pin::Model fixed, flyer;
  try {
    pin::urdf::buildModel(argv[1], fixed);
    pin::urdf::buildModel(argv[1], pin::JointModelFreeFlyer(), flyer);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fk_scale: cannot load %s: %s\n", argv[1], e.what());
    return 3;
  }
  double sink = 0.0;
  const Timings f = time_model(fixed, frames, calls, sink);
  const Timings ff = time_model(flyer, frames, calls, sink);
  std::printf("{\"library\":\"pinocchio %s\",\"iterations\":%ld,",
              PINOCCHIO_VERSION, calls);
  print_timings("fixed", f);
  std::printf(",");
  print_timings("free_flyer", ff);
  std::printf(",\"mass\":%.6f,\"sink\":%g}\n", pin::computeTotalMass(fixed),
              sink * 0.0);
  return 0;
}
