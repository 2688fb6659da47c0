// Pinocchio's C++ API timed on the human model, for `assist-models bench --pinocchio-cpp-json`
// (same run, same operations as ours and as bench_pin.py): FK, FK + both hand Jacobians
// (LOCAL_WORLD_ALIGNED), FK + gravity torques, over 64 random configurations cycled, CALLS calls
// per repeat, median [min-max] µs per call over REPEATS repeats. Built by build_cpp.sh against the
// Pinocchio of the venv's `pin` wheel.
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/joint.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

namespace pin = pinocchio;

static const int CALLS = 100000;
static const int REPEATS = 9;

template <class F> static void time_us(F f, double out[3]) {
  std::vector<double> runs;
  for (int r = 0; r < REPEATS; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < CALLS; ++i) f(i);
    auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / CALLS);
  }
  std::sort(runs.begin(), runs.end());
  out[0] = runs[REPEATS / 2];
  out[1] = runs.front();
  out[2] = runs.back();
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: bench_pin_cpp URDF OUT_JSON\n");
    return 2;
  }
  pin::JointModelComposite root;
  root.addJoint(pin::JointModelPX());
  root.addJoint(pin::JointModelPY());
  root.addJoint(pin::JointModelPZ());
  root.addJoint(pin::JointModelRZ());
  root.addJoint(pin::JointModelRY());
  root.addJoint(pin::JointModelRX());
  pin::Model model;
  pin::urdf::buildModel(argv[1], root, model);
  pin::Data data(model);
  std::srand(7);
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 64; ++k)
    qs.push_back(pin::randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq)));
  const auto fr = model.getFrameId("r_power_grasp"), fl = model.getFrameId("l_power_grasp");
  pin::Data::Matrix6x jr = pin::Data::Matrix6x::Zero(6, model.nv), jl = jr;
  double sink = 0.0;
  double fk[3], fk_jac[3], fk_jac_chain[3], fk_jac_ff[3], fk_grav[3];
  time_us([&](int i) {
    pin::forwardKinematics(model, data, qs[i % 64]);
    sink += data.oMi.back().translation()[0];
  }, fk);
  // FK + both hand Jacobians the usual way: every joint's Jacobian, then the two frames'.
  // Built once per model (the Jacobian buffers allocated here, not in the timed call).
  auto hand_jacobians = [](const pin::Model& m, pin::Data& d) {
    const auto r = m.getFrameId("r_power_grasp"), l = m.getFrameId("l_power_grasp");
    pin::Data::Matrix6x a = pin::Data::Matrix6x::Zero(6, m.nv), b = a;
    return [&m, &d, r, l, a, b](const Eigen::VectorXd& q) mutable {
      pin::computeJointJacobians(m, d, q);
      pin::updateFramePlacements(m, d);
      pin::getFrameJacobian(m, d, r, pin::LOCAL_WORLD_ALIGNED, a);
      pin::getFrameJacobian(m, d, l, pin::LOCAL_WORLD_ALIGNED, b);
      return a(0, 0) + b(0, 0);
    };
  };
  auto jacobians = hand_jacobians(model, data);
  time_us([&](int i) { sink += jacobians(qs[i % 64]); }, fk_jac);
  // The same result by the per-frame API: each call runs the kinematics of the frame's chain only.
  time_us([&](int i) {
    pin::forwardKinematics(model, data, qs[i % 64]);
    pin::computeFrameJacobian(model, data, qs[i % 64], fr, pin::LOCAL_WORLD_ALIGNED, jr);
    pin::computeFrameJacobian(model, data, qs[i % 64], fl, pin::LOCAL_WORLD_ALIGNED, jl);
    sink += jr(0, 0) + jl(0, 0);
  }, fk_jac_chain);
  // Pinocchio's usual floating base (a free flyer, quaternion) instead of the composite of six
  // 1-DoF joints that matches our model's coordinates: the same kinematic work otherwise.
  pin::Model model_ff;
  pin::urdf::buildModel(argv[1], pin::JointModelFreeFlyer(), model_ff);
  pin::Data data_ff(model_ff);
  std::vector<Eigen::VectorXd> qs_ff;
  for (int k = 0; k < 64; ++k)
    qs_ff.push_back(pin::randomConfiguration(model_ff, -Eigen::VectorXd::Ones(model_ff.nq), Eigen::VectorXd::Ones(model_ff.nq)));
  auto jacobians_ff = hand_jacobians(model_ff, data_ff);
  time_us([&](int i) { sink += jacobians_ff(qs_ff[i % 64]); }, fk_jac_ff);
  time_us([&](int i) {
    sink += pin::computeGeneralizedGravity(model, data, qs[i % 64])[0];
  }, fk_grav);
  FILE* f = std::fopen(argv[2], "w");
  if (!f) {
    std::perror(argv[2]);
    return 1;
  }
  std::fprintf(f,
               "{\n  \"api\": \"C++\",\n  \"dof\": %d,\n  \"calls\": %d,\n  \"repeats\": %d,\n"
               "  \"fk\": {\"median\": %.4f, \"min\": %.4f, \"max\": %.4f},\n"
               "  \"fk_two_hand_jacobians\": {\"median\": %.4f, \"min\": %.4f, \"max\": %.4f},\n"
               "  \"fk_two_hand_jacobians_per_frame_api\": {\"median\": %.4f, \"min\": %.4f, \"max\": %.4f},\n"
               "  \"fk_two_hand_jacobians_free_flyer\": {\"median\": %.4f, \"min\": %.4f, \"max\": %.4f},\n"
               "  \"fk_gravity\": {\"median\": %.4f, \"min\": %.4f, \"max\": %.4f},\n  \"sink\": %g\n}\n",
               model.nv, CALLS, REPEATS, fk[0], fk[1], fk[2], fk_jac[0], fk_jac[1], fk_jac[2], fk_jac_chain[0], fk_jac_chain[1], fk_jac_chain[2], fk_jac_ff[0], fk_jac_ff[1], fk_jac_ff[2], fk_grav[0], fk_grav[1],
               fk_grav[2], sink);
  std::fclose(f);
  std::printf("Pinocchio C++: fk %.2f us, fk + 2 Jacobians %.2f us (per-frame API %.2f us, free flyer %.2f us), gravity %.2f us "
              "(medians)\n", fk[0], fk_jac[0], fk_jac_chain[0], fk_jac_ff[0], fk_grav[0]);
  return 0;
}
