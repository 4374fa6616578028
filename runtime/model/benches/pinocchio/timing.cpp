// Times Pinocchio's algorithms on a URDF and on states read from a file, with the same batching
// as `sotc model bench`: the median over samples of the mean time per call in a batch of 64
// calls cycling through the states. Prints one JSON object of median nanoseconds.
//
// Built and run by compare.py against the headers and libraries of the PyPI wheel `pin`.

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

namespace pin = pinocchio;

static const int kBatch = 64;

struct State {
  Eigen::VectorXd q, v, a, tau;
};

template <typename F>
double median_ns(int samples, const std::vector<State>& states, F&& f) {
  std::vector<double> per_call;
  per_call.reserve(samples);
  for (int s = 0; s < samples; ++s) {
    auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < kBatch; ++k) f(states[k % states.size()]);
    auto end = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(end - start).count() / kBatch);
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[per_call.size() / 2];
}

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: timing URDF fixed|free-flyer STATES FRAME SAMPLES\n";
    return 2;
  }
  const std::string urdf = argv[1], base = argv[2], states_path = argv[3], frame = argv[4];
  const int samples = std::stoi(argv[5]);
  pin::Model model;
  if (base == "free-flyer")
    pin::urdf::buildModel(urdf, pin::JointModelFreeFlyer(), model);
  else
    pin::urdf::buildModel(urdf, model);
  pin::Data data(model);

  // States file: "count nq nv", then per state the q, v, a and tau entries.
  std::ifstream in(states_path);
  int count = 0, nq = 0, nv = 0;
  in >> count >> nq >> nv;
  if (!in || nq != model.nq || nv != model.nv) {
    std::cerr << "the states do not match the model (nq " << model.nq << ", nv " << model.nv << ")\n";
    return 1;
  }
  std::vector<State> states(count);
  for (auto& s : states) {
    s.q.resize(nq), s.v.resize(nv), s.a.resize(nv), s.tau.resize(nv);
    for (int i = 0; i < nq; ++i) in >> s.q[i];
    for (int i = 0; i < nv; ++i) in >> s.v[i];
    for (int i = 0; i < nv; ++i) in >> s.a[i];
    for (int i = 0; i < nv; ++i) in >> s.tau[i];
  }
  const pin::FrameIndex fid = model.getFrameId(frame, pin::BODY);
  pin::Data::Matrix6x J(6, model.nv);
  J.setZero();

  std::vector<std::pair<std::string, double>> out;
  out.emplace_back("forward_kinematics_with_frames", median_ns(samples, states, [&](const State& s) {
    pin::forwardKinematics(model, data, s.q);
    pin::updateFramePlacements(model, data);
  }));
  out.emplace_back("joint_jacobians", median_ns(samples, states, [&](const State& s) {
    pin::computeJointJacobians(model, data, s.q);
  }));
  out.emplace_back("frame_jacobian", median_ns(samples, states, [&](const State& s) {
    pin::computeJointJacobians(model, data, s.q);
    pin::getFrameJacobian(model, data, fid, pin::LOCAL_WORLD_ALIGNED, J);
  }));
  out.emplace_back("rnea", median_ns(samples, states, [&](const State& s) {
    pin::rnea(model, data, s.q, s.v, s.a);
  }));
  out.emplace_back("crba_local", median_ns(samples, states, [&](const State& s) {
    pin::crba(model, data, s.q, pin::Convention::LOCAL);
  }));
  out.emplace_back("crba_world", median_ns(samples, states, [&](const State& s) {
    pin::crba(model, data, s.q, pin::Convention::WORLD);
  }));
  out.emplace_back("aba_local", median_ns(samples, states, [&](const State& s) {
    pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::LOCAL);
  }));
  out.emplace_back("aba_world", median_ns(samples, states, [&](const State& s) {
    pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::WORLD);
  }));
  Eigen::VectorXd x(model.nv);
  out.emplace_back("crba_factor_solve", median_ns(samples, states, [&](const State& s) {
    pin::crba(model, data, s.q, pin::Convention::WORLD);
    pin::cholesky::decompose(model, data);
    x = s.tau;
    pin::cholesky::solve(model, data, x);
  }));
  out.emplace_back("com_jacobian", median_ns(samples, states, [&](const State& s) {
    pin::jacobianCenterOfMass(model, data, s.q);
  }));
  out.emplace_back("centroidal_map", median_ns(samples, states, [&](const State& s) {
    pin::computeCentroidalMap(model, data, s.q);
  }));

  std::cout << "{";
  for (size_t i = 0; i < out.size(); ++i)
    std::cout << (i ? ", " : "") << "\"" << out[i].first << "\": " << out[i].second;
  std::cout << "}" << std::endl;
  return 0;
}
