// The stance estimate, compiled: bipedlab.walking.stance_estimate.StanceEstimator's estimate.
//
// The one implementation of the walks' estimate (sec. 5.4.3; the DCM walk and the gait-library walk): the floating
// base's pose from the footprint of the stance sole through its leg's encoders, its orientation the IMU's where there
// is a reading, else the flat stance sole's; the base's twist with the stance sole at rest (J v = 0), or with the base's
// angular velocity the orientation's rate over the tick and only one point of the sole at rest (its centre, or a pivot
// such as its measured centre of pressure); then the CoM and its velocity. The setup comes from Python in one record
// (bipedlab.walking.stance_estimate.StanceSetup), each tick's readings in StanceInput, the answer goes back as a
// StanceEstimate. The Pinocchio calls are made in the order of the Python twin (tests/walking/_stance_reference.py,
// the test reference).
//
// Units: SI (m, s, rad). Twists in Pinocchio's free-flyer convention (linear, angular; base frame).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <pinocchio/spatial.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace bipedlab {

// The setup of one estimate (bipedlab.walking.stance_estimate.StanceSetup, field by field).
struct StanceConfig {
  std::string model;                  // the leg model, pinocchio.Model.saveToString()
  std::vector<int> q_index, v_index;  // per joint read (legs, then free joints): index in q, in v
  std::array<int, 2> foot_frames{{0, 0}};
  int imu_frame = -1;                 // -1: no IMU
};

// One tick's readings (bipedlab.walking.stance_estimate.StanceInput).
struct StanceInput {
  Eigen::VectorXd joint_q, joint_v;                             // [rad], [rad/s], in q_index order
  int ref = 0;                                                  // the stance sole (0 left, 1 right)
  Eigen::Vector4d imu_quat = Eigen::Vector4d::Constant(NAN);    // (w, x, y, z); a NaN: no reading
  Eigen::Vector3d footprint_pos = Eigen::Vector3d::Zero();      // the stance sole's footprint [m]
  Eigen::Matrix3d footprint_rot = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d base_rot_prev = Eigen::Matrix3d::Identity();  // the base's orientation one tick before
  bool rate_from_imu = false;  // the base's angular velocity is the orientation's rate (with an IMU reading and dt > 0)
  double dt = 0;               // the tick [s]
  bool has_pivot = false;      // the point of the sole at rest: pivot (sole frame) [m], else the sole's centre
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  bool follow_yaw = false;     // with an IMU reading: the footprint turns to the sole's measured heading
};

// The answer (bipedlab.walking.stance_estimate.StanceEstimate).
struct StanceOutput {
  Eigen::VectorXd q, v;                                         // the estimated configuration and velocity
  Eigen::Matrix3d base_rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d com = Eigen::Vector3d::Zero(), vcom = Eigen::Vector3d::Zero();
  Eigen::Matrix3d footprint_rot = Eigen::Matrix3d::Identity();  // the input's, or turned to the measured heading
  bool footprint_turned = false;
  Eigen::Vector2d sole_z = Eigen::Vector2d::Zero();             // both soles' estimated heights [m]
};

class StanceEstimator {
 public:
  explicit StanceEstimator(StanceConfig cfg) : cfg_(std::move(cfg)) {
    model_.loadFromString(cfg_.model);
    data_ = pinocchio::Data(model_);
    auto fail = [](const std::string& what) { throw std::invalid_argument("stance estimate setup: " + what); };
    nj_ = static_cast<int>(cfg_.q_index.size());
    if (static_cast<int>(cfg_.v_index.size()) != nj_) fail("q_index and v_index differ in length");
    for (int i = 0; i < nj_; ++i)
      if (cfg_.q_index[i] < 7 || cfg_.q_index[i] >= model_.nq || cfg_.v_index[i] < 6 || cfg_.v_index[i] >= model_.nv) fail("q_index/v_index outside the model's joints");
    for (int f : cfg_.foot_frames)
      if (f < 0 || f >= static_cast<int>(model_.nframes)) fail("foot frame id");
    if (cfg_.imu_frame >= static_cast<int>(model_.nframes)) fail("IMU frame id");
    q_ = pinocchio::neutral(model_);
    v_ = Eigen::VectorXd::Zero(model_.nv);
    J_.setZero(6, model_.nv);
  }

  int nq() const { return model_.nq; }
  int nv() const { return model_.nv; }

  StanceOutput estimate(const StanceInput& in) {
    if (in.joint_q.size() != nj_ || in.joint_v.size() != nj_) throw std::invalid_argument("stance estimate: joint_q and joint_v must have one entry per joint");
    if (in.ref != 0 && in.ref != 1) throw std::invalid_argument("stance estimate: ref must be 0 (left) or 1 (right)");
    auto& m = model_;
    auto& d = data_;
    auto& q = q_;
    auto& v = v_;
    StanceOutput o;
    q.head<7>() << 0, 0, 0, 0, 0, 0, 1;
    for (int i = 0; i < nj_; ++i) q[cfg_.q_index[i]] = in.joint_q[i];
    pinocchio::forwardKinematics(m, d, q);
    const int fid = cfg_.foot_frames[in.ref];
    const pinocchio::SE3 M_bf = pinocchio::updateFramePlacement(m, d, fid);  // the sole in the base frame
    o.footprint_rot = in.footprint_rot;
    const bool imu = cfg_.imu_frame >= 0 && in.imu_quat.allFinite();
    Eigen::Matrix3d R;
    if (imu) {
      const Eigen::Matrix3d R_imu = Eigen::Quaterniond(in.imu_quat[0], in.imu_quat[1], in.imu_quat[2], in.imu_quat[3]).toRotationMatrix();
      R = R_imu * pinocchio::updateFramePlacement(m, d, cfg_.imu_frame).rotation().transpose();
      if (in.follow_yaw) {  // the stance sole's measured heading (it may slip about the vertical)
        const Eigen::Matrix3d sole = R * M_bf.rotation();
        const double yaw = std::atan2(sole(1, 0), sole(0, 0));
        const double diff = yaw - std::atan2(in.footprint_rot(1, 0), in.footprint_rot(0, 0));
        if (std::abs(std::atan2(std::sin(diff), std::cos(diff))) > 1e-4) {
          const double c = std::cos(yaw), s = std::sin(yaw);
          o.footprint_rot << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
          o.footprint_turned = true;
        }
      }
    } else {
      R = in.footprint_rot * M_bf.rotation().transpose();
    }
    q.head<3>() = in.footprint_pos - R * M_bf.translation();
    q.segment<4>(3) = Eigen::Quaterniond(R).coeffs();
    J_.setZero();
    pinocchio::computeFrameJacobian(m, d, q, fid, pinocchio::LOCAL, J_);
    for (int i = 0; i < nj_; ++i) v[cfg_.v_index[i]] = in.joint_v[i];
    const auto joint_v = v.tail(m.nv - 6);
    if (in.rate_from_imu && imu && in.dt > 0) {  // v_p = v_o + omega x r: the pivot at rest, the base turning at the IMU's rate
      const Eigen::Vector3d w = pinocchio::log3(Eigen::Matrix3d(in.base_rot_prev.transpose() * R)) / in.dt;
      Eigen::Matrix<double, 3, Eigen::Dynamic> Jp = J_.topRows<3>();
      if (in.has_pivot) Jp -= pinocchio::skew(in.pivot) * J_.bottomRows<3>();
      const Eigen::Vector3d rhs = Jp.middleCols<3>(3) * w + Jp.rightCols(m.nv - 6) * joint_v;
      v.head<3>() = -Eigen::Matrix3d(Jp.leftCols<3>()).partialPivLu().solve(rhs);
      v.segment<3>(3) = w;
    } else {  // the whole sole at rest
      const Eigen::Matrix<double, 6, 1> rhs = J_.rightCols(m.nv - 6) * joint_v;
      v.head<6>() = -Eigen::Matrix<double, 6, 6>(J_.leftCols<6>()).partialPivLu().solve(rhs);
    }
    pinocchio::centerOfMass(m, d, q, v, true);
    o.com = d.com[0];
    o.vcom = d.vcom[0];
    for (int s = 0; s < 2; ++s) o.sole_z[s] = pinocchio::updateFramePlacement(m, d, cfg_.foot_frames[s]).translation()[2];
    o.q = q;
    o.v = v;
    o.base_rot = R;
    return o;
  }

 private:
  StanceConfig cfg_;
  pinocchio::Model model_;
  pinocchio::Data data_;
  int nj_ = 0;
  Eigen::VectorXd q_, v_;
  pinocchio::Data::Matrix6x J_;
};

}  // namespace bipedlab
