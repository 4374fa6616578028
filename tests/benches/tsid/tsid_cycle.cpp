// TSID's control cycle on the problem of its Talos demo, timed for the side-by-side comparison
// with sot's (`tests/benches/tsid/compare.py`, `tests/benches/tsid_cycle.rs`): Talos full (v2,
// as example-robot-data publishes it) from its SRDF's `half_sitting`, two 6D sole contacts
// (four corner points of 20 cm x 11 cm each, friction 0.8, normal force 5 to 1200 N), the
// centre of mass swaying ±5 cm sideways over 4 s (ramped in over 1 s), the right hand's
// placement held, the posture held, the joint torques and velocities within the URDF's limits,
// at 5 ms for 10 s. As TSID's demos do, the state is integrated from TSID's own accelerations.
//
// Each cycle times `computeProblemData`, the solve (eiquadprog-fast, TSID's default) and the
// read-out of the accelerations and torques, split into the problem data and the solve.
// Prints one JSON line.
//
// Usage: tsid_cycle URDF SRDF

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/parsers/srdf.hpp>

#include <tsid/contacts/contact-6d.hpp>
#include <tsid/formulations/inverse-dynamics-formulation-acc-force.hpp>
#include <tsid/robots/robot-wrapper.hpp>
#include <tsid/solvers/solver-HQP-base.hpp>
#include <tsid/solvers/solver-HQP-factory.hxx>
#include <tsid/solvers/utils.hpp>
#include <tsid/tasks/task-actuation-bounds.hpp>
#include <tsid/tasks/task-com-equality.hpp>
#include <tsid/tasks/task-joint-bounds.hpp>
#include <tsid/tasks/task-joint-posture.hpp>
#include <tsid/tasks/task-se3-equality.hpp>
#include <tsid/trajectories/trajectory-euclidian.hpp>
#include <tsid/trajectories/trajectory-se3.hpp>

using tsid::math::Vector;
using Clock = std::chrono::steady_clock;

// The piece's parameters (tests/benches/tsid/talos_tsid.sot).
constexpr double DT = 0.005;
constexpr double HORIZON = 10.0;
constexpr double SWAY = 0.05;
constexpr double PERIOD = 4.0;
constexpr double RAMP = 1.0;
constexpr double KP_COM = 30.0;
constexpr double KP_HAND = 30.0;
constexpr double KP_POSTURE = 10.0;
constexpr double KP_CONTACT = 30.0;
constexpr double SOLE_HALF_LENGTH = 0.10;
constexpr double SOLE_HALF_WIDTH = 0.055;
constexpr double FRICTION = 0.8;
constexpr double F_MIN = 5.0;
constexpr double F_MAX = 1200.0;
// TSID's Talos demo weights: tasks 1, the posture 0.1, the force regularisation 1e-5.
constexpr double W_COM = 1.0;
constexpr double W_HAND = 1.0;
constexpr double W_POSTURE = 0.1;
constexpr double W_FORCE_REF = 1e-5;
// The first cycles are left out, as on sot's side.
constexpr std::size_t WARM_UP = 10;

static double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  std::size_t k = static_cast<std::size_t>(std::llround((v.size() - 1) * q));
  return v[k];
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: tsid_cycle URDF SRDF\n";
    return 2;
  }
  const std::string urdf = argv[1];
  const std::string srdf = argv[2];
  tsid::robots::RobotWrapper robot(urdf, std::vector<std::string>(),
                                   pinocchio::JointModelFreeFlyer(), false);
  pinocchio::Model& model = robot.model();
  pinocchio::srdf::loadReferenceConfigurations(model, srdf, false);
  Vector q = model.referenceConfigurations["half_sitting"];
  Vector v = Vector::Zero(robot.nv());
  const int na = robot.na();

  tsid::InverseDynamicsFormulationAccForce formulation("tsid", robot, false);
  formulation.computeProblemData(0.0, q, v);
  pinocchio::Data& data = formulation.data();

  Eigen::Matrix<double, 3, 4> corners;
  corners << SOLE_HALF_LENGTH, SOLE_HALF_LENGTH, -SOLE_HALF_LENGTH, -SOLE_HALF_LENGTH,
      SOLE_HALF_WIDTH, -SOLE_HALF_WIDTH, SOLE_HALF_WIDTH, -SOLE_HALF_WIDTH, 0, 0, 0, 0;
  const Vector normal = Eigen::Vector3d::UnitZ();
  std::vector<std::unique_ptr<tsid::contacts::Contact6d>> contacts;
  for (const char* sole : {"left_sole_link", "right_sole_link"}) {
    auto contact = std::make_unique<tsid::contacts::Contact6d>(
        std::string("contact_") + sole, robot, sole, corners, normal, FRICTION, F_MIN, F_MAX);
    contact->Kp(KP_CONTACT * Vector::Ones(6));
    contact->Kd(2.0 * contact->Kp().cwiseSqrt());
    contact->setReference(robot.framePosition(data, model.getFrameId(sole)));
    formulation.addRigidContact(*contact, W_FORCE_REF);
    contacts.push_back(std::move(contact));
  }

  tsid::tasks::TaskComEquality com_task("task-com", robot);
  com_task.Kp(KP_COM * Vector::Ones(3));
  com_task.Kd(2.0 * com_task.Kp().cwiseSqrt());
  formulation.addMotionTask(com_task, W_COM, 1, 0.0);

  const std::string hand = "arm_right_7_link";
  tsid::tasks::TaskSE3Equality hand_task("task-hand", robot, hand);
  hand_task.Kp(KP_HAND * Vector::Ones(6));
  hand_task.Kd(2.0 * hand_task.Kp().cwiseSqrt());
  formulation.addMotionTask(hand_task, W_HAND, 1, 0.0);

  tsid::tasks::TaskJointPosture posture_task("task-posture", robot);
  posture_task.Kp(KP_POSTURE * Vector::Ones(na));
  posture_task.Kd(2.0 * posture_task.Kp().cwiseSqrt());
  formulation.addMotionTask(posture_task, W_POSTURE, 1, 0.0);

  tsid::tasks::TaskActuationBounds torque_bounds("task-actuation-bounds", robot);
  const Vector tau_max = model.effortLimit.tail(na);
  torque_bounds.setBounds(-tau_max, tau_max);
  formulation.addActuationTask(torque_bounds, 1.0, 0, 0.0);

  tsid::tasks::TaskJointBounds velocity_bounds("task-joint-bounds", robot, DT);
  const Vector v_max = model.velocityLimit.tail(na);
  velocity_bounds.setVelocityBounds(-v_max, v_max);
  formulation.addMotionTask(velocity_bounds, 1.0, 0, 0.0);

  const Vector com_initial = robot.com(data);
  tsid::trajectories::TrajectorySample com_sample(3);
  tsid::trajectories::TrajectorySE3Constant hand_trajectory(
      "traj-hand", robot.framePosition(data, model.getFrameId(hand)));
  tsid::trajectories::TrajectorySample hand_sample = hand_trajectory.computeNext();
  hand_task.setReference(hand_sample);
  tsid::trajectories::TrajectoryEuclidianConstant posture_trajectory("traj-posture",
                                                                     q.tail(na));
  tsid::trajectories::TrajectorySample posture_sample = posture_trajectory.computeNext();
  posture_task.setReference(posture_sample);

  tsid::solvers::SolverHQPBase* solver = tsid::solvers::SolverHQPFactory::createNewSolver(
      tsid::solvers::SOLVER_HQP_EIQUADPROG_FAST, "eiquadprog-fast");
  solver->resize(formulation.nVar(), formulation.nEq(), formulation.nIn());

  std::vector<double> cycles, problem, solve;
  double checksum = 0.0;
  int failed = 0;
  const int steps = static_cast<int>(std::llround(HORIZON / DT));
  for (int k = 0; k < steps; ++k) {
    const double t = k * DT;
    // The sway, sway * ramp(0 s, 1 s) * sin(2 pi t / period), with its two derivatives.
    const double w = 2.0 * M_PI / PERIOD;
    const double r = std::min(t / RAMP, 1.0), dr = t < RAMP ? 1.0 / RAMP : 0.0;
    const double y = SWAY * r * std::sin(w * t);
    const double dy = SWAY * (dr * std::sin(w * t) + r * w * std::cos(w * t));
    const double ddy = SWAY * (2.0 * dr * w * std::cos(w * t) - r * w * w * std::sin(w * t));
    Vector position = com_initial, velocity = Vector::Zero(3), acceleration = Vector::Zero(3);
    position[1] += y;
    velocity[1] = dy;
    acceleration[1] = ddy;
    com_sample.setValue(position);
    com_sample.setDerivative(velocity);
    com_sample.setSecondDerivative(acceleration);
    com_task.setReference(com_sample);

    const auto start = Clock::now();
    const tsid::solvers::HQPData& hqp = formulation.computeProblemData(t, q, v);
    const auto built = Clock::now();
    const tsid::solvers::HQPOutput& sol = solver->solve(hqp);
    const Vector& dv = formulation.getAccelerations(sol);
    const Vector& tau = formulation.getActuatorForces(sol);
    const auto end = Clock::now();
    if (sol.status != tsid::solvers::HQP_STATUS_OPTIMAL) {
      ++failed;
    }
    checksum += tau[0];
    if (static_cast<std::size_t>(k) >= WARM_UP) {
      cycles.push_back(std::chrono::duration<double, std::micro>(end - start).count());
      problem.push_back(std::chrono::duration<double, std::micro>(built - start).count());
      solve.push_back(std::chrono::duration<double, std::micro>(end - built).count());
    }
    const Vector v_mean = v + 0.5 * DT * dv;
    v += DT * dv;
    q = pinocchio::integrate(model, q, DT * v_mean);
  }
  double total_problem = 0.0, total_solve = 0.0;
  for (double x : problem) total_problem += x;
  for (double x : solve) total_solve += x;
  const double com_error = (robot.com(formulation.data()) - com_sample.getValue()).norm();
  std::cout << "{\"side\": \"tsid\", \"nv\": " << robot.nv() << ", \"cycles\": " << cycles.size()
            << ", \"median_us\": " << quantile(cycles, 0.5)
            << ", \"p99_us\": " << quantile(cycles, 0.99)
            << ", \"problem_median_us\": " << quantile(problem, 0.5)
            << ", \"solve_median_us\": " << quantile(solve, 0.5)
            << ", \"shares\": {\"problem\": " << total_problem / (total_problem + total_solve)
            << ", \"solve\": " << total_solve / (total_problem + total_solve) << "}"
            << ", \"not_optimal\": " << failed << ", \"final_com_error_m\": " << com_error
            << ", \"checksum\": " << checksum << "}" << std::endl;
  return failed == 0 ? 0 : 1;
}
