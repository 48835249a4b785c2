// Whole-body inverse dynamics as one QP, compiled: bipedlab.walking.wbc.InverseDynamicsQp's solve.
//
// The one implementation of the DCM and gait-library walks' inverse dynamics (see the docstring of
// bipedlab/walking/wbc.py for the problem). Its constants come from Python in one record,
// bipedlab.walking.wbc.WbcSetup (the leg model, its indices, the soles, the drives' limits and the
// gains), each tick's references in WbcTargets; the answer goes back as a WbcSolution. The Pinocchio
// calls are made in the order the Python twin (tests/walking/_wbc_reference.py, the test reference)
// makes them, and the QP is strictly convex (damping > 0 on the accelerations, w_force > 0 on the
// wrenches), so the exact dual active set of eiquadprog (Goldfarb-Idnani) returns DAQP's optimum to
// round-off.
//
// Units: SI (m, s, rad, N, N m). Wrenches in the sole's frame (f, m); accelerations in Pinocchio's
// free-flyer convention (base: local frame).
#pragma once

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cmath>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <eiquadprog/eiquadprog-fast.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "no_bound.hpp"

namespace bipedlab {

// The setup of one inverse dynamics (bipedlab.walking.wbc.WbcSetup, field by field).
struct WbcConfig {
  std::string model;                   // the leg model, pinocchio.Model.saveToString()
  std::vector<int> q_index, v_index;   // per joint of the model (legs, then free joints): index in q, in v
  int n_leg = 0;                       // how many of them are leg joints (the rest: free, upper body)
  std::array<int, 2> foot_frames{{0, 0}};
  int trunk_frame = -1;                // -1: the floating base's joint
  std::array<double, 2> half_left{{0, 0}}, half_right{{0, 0}};  // sole (x, y) half sizes [m]
  std::vector<double> tau_max, v_max, stall, w0;                 // per joint; at or beyond kNoBound: none
  double dt = 0.004;
  // gains (bipedlab.walking.wbc.WbcGains)
  double com_kp = 0, com_kd = 0, trunk_kp = 0, trunk_kd = 0, swing_kp = 0, swing_kd = 0, posture_kp = 0, posture_kd = 0;
  double momentum_kd = 0, contact_kd = 0, w_com = 0, w_trunk = 0, w_swing = 0, w_posture = 0, w_posture_free = 0;
  double w_momentum = 0, w_momentum_z = 0, w_force = 0, w_torque = 0, damping = 0, mu = 0, torsion_m = 0, cop_fraction = 0;
  double min_normal_n_per_kg = 0;
  bool com_xy_hard = false;
  bool wrench_cone = false;  // torsion bounded by the rectangle's contact wrench cone instead of torsion_m
};

// One swing sole's reference (world frame).
struct WbcSwing {
  bool active = false;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero(), vel = Eigen::Vector3d::Zero(), acc = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
};

// One tick's references (bipedlab.walking.wbc.WbcTargets).
struct WbcInput {
  std::array<bool, 2> contacts{{false, false}};
  Eigen::Vector3d com_acc = Eigen::Vector3d::Zero();
  double com_z = 0;
  Eigen::Matrix3d trunk_rot = Eigen::Matrix3d::Identity();
  std::array<WbcSwing, 2> swing;
  Eigen::VectorXd posture_q, posture_v;
};

// The answer (bipedlab.walking.wbc.WbcSolution).
struct WbcOutput {
  Eigen::VectorXd tau, a;                // per joint (legs, then free)
  Eigen::Matrix<double, 6, 1> a_base;    // the base's acceleration
  Eigen::Matrix<double, 2, 6> wrenches;  // per side, sole frame (zeros: swing)
  int status = 0;                        // eiquadprog's status of the solve that was kept (0: optimal)
  bool relaxed = false;                  // speed bounds (and perhaps the drive limits) had to be dropped
  int speed_dropped = 0;                 // how many joints' speed bounds were dropped (first only those beyond their limit)
  Eigen::Vector3d com_acc = Eigen::Vector3d::Zero();
  std::array<bool, 2> cop_at_edge{{false, false}};
};

// The QP could not be solved even without the speed and drive limits.
struct WbcInfeasible : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class InverseDynamics {
 public:
  explicit InverseDynamics(WbcConfig cfg) : cfg_(std::move(cfg)) {
    model_.loadFromString(cfg_.model);
    data_ = pinocchio::Data(model_);
    nv_ = model_.nv;
    nj_ = static_cast<int>(cfg_.v_index.size());
    auto fail = [](const std::string& what) { throw std::invalid_argument("inverse dynamics setup: " + what); };
    if (nj_ != nv_ - 6) fail("every joint of the model must be in v_index (legs, then free joints)");
    if (static_cast<int>(cfg_.q_index.size()) != nj_) fail("q_index and v_index differ in length");
    for (const auto* vec : {&cfg_.tau_max, &cfg_.v_max, &cfg_.stall, &cfg_.w0})
      if (static_cast<int>(vec->size()) != nj_) fail("a limit vector does not have one entry per joint");
    for (int i = 0; i < nj_; ++i)
      if (cfg_.q_index[i] < 7 || cfg_.q_index[i] >= model_.nq || cfg_.v_index[i] < 6 || cfg_.v_index[i] >= nv_) fail("q_index/v_index outside the model's joints");
    for (int f : cfg_.foot_frames)
      if (f < 0 || f >= static_cast<int>(model_.nframes)) fail("foot frame id");
    if (cfg_.trunk_frame >= static_cast<int>(model_.nframes)) fail("trunk frame id");
    if (cfg_.n_leg < 0 || cfg_.n_leg > nj_) fail("n_leg");
    if (!(cfg_.dt > 0)) fail("dt must be positive");
    mass_ = pinocchio::computeTotalMass(model_);
    w_posture_ = Eigen::VectorXd::Constant(nj_, cfg_.w_posture);
    w_posture_.tail(nj_ - cfg_.n_leg).setConstant(cfg_.w_posture_free);
    a0_ = Eigen::VectorXd::Zero(nv_);
    for (int s = 0; s < 2; ++s) build_cone(s);
    J6_.setZero(6, nv_);
    for (int i = 0; i < nj_; ++i) {  // which joints' torque and speed are bounded at all (the setup's, not a sum's)
      has_torque_bound_.push_back(cfg_.tau_max[i] < kNoBound || cfg_.stall[i] < kNoBound);
      has_speed_bound_.push_back(cfg_.v_max[i] < kNoBound);
    }
    over_.assign(nj_, 0);
  }

  int nv() const { return nv_; }
  double mass() const { return mass_; }
  long hard_dropped() const { return hard_dropped_; }
  // Wall time of the last solve [ns]: the model's terms and the QP's assembly, and the QP solves (relaxations included).
  long last_assembly_ns() const { return assembly_ns_; }
  long last_qp_ns() const { return qp_ns_; }

  WbcOutput solve(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const WbcInput& in) {
    using pinocchio::LOCAL;
    using pinocchio::LOCAL_WORLD_ALIGNED;
    if (q.size() != model_.nq || v.size() != nv_) throw std::invalid_argument("inverse dynamics: q must have nq entries, v nv");
    if (in.posture_q.size() != nj_ || in.posture_v.size() != nj_) throw std::invalid_argument("inverse dynamics: posture_q/posture_v must have one entry per joint");
    int sides[2], ns = 0;
    for (int s = 0; s < 2; ++s)
      if (in.contacts[s]) sides[ns++] = s;
    if (ns == 0) throw std::invalid_argument("inverse dynamics needs at least one loaded sole");
    const int nc = 6 * ns, n = nv_ + nc;
    auto& m = model_;
    auto& d = data_;
    const auto t_start = std::chrono::steady_clock::now();
    pinocchio::forwardKinematics(m, d, q, v, a0_);
    pinocchio::computeJointJacobians(m, d);  // at forwardKinematics' placements (the same as a second pass at q)
    pinocchio::updateFramePlacements(m, d);
    pinocchio::crba(m, d, q);
    d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
    M_ = d.M;
    const Eigen::MatrixXd& M = M_;
    const Eigen::VectorXd h = pinocchio::nonLinearEffects(m, d, q, v);
    // least-squares task rows J a ~ b with weights w
    rows_ = 0;
    const int n_swing = (in.swing[0].active && !in.contacts[0]) + (in.swing[1].active && !in.contacts[1]);
    const int n_rows = 3 + 3 + 3 + 6 * n_swing;
    J_.setZero(n_rows, nv_);
    b_.resize(n_rows);
    w_.resize(n_rows);
    // CoM: horizontal acceleration from the walk's law, vertical PD on the height
    const Eigen::Matrix3Xd Jc = pinocchio::jacobianCenterOfMass(m, d, q, false);
    pinocchio::centerOfMass(m, d, q, v, a0_);
    const Eigen::Vector3d c = d.com[0], vc = d.vcom[0], drift = d.acom[0];
    Eigen::Vector3d acc = in.com_acc;
    acc[2] += cfg_.com_kp * (in.com_z - c[2]) - cfg_.com_kd * vc[2];
    add_rows(Jc, acc - drift, Eigen::Vector3d::Constant(cfg_.w_com));
    // trunk orientation
    Eigen::Matrix3d R;
    Eigen::Vector3d wt, at;
    J6_.setZero();
    if (cfg_.trunk_frame >= 0) {
      R = d.oMf[cfg_.trunk_frame].rotation();
      pinocchio::getFrameJacobian(m, d, cfg_.trunk_frame, LOCAL_WORLD_ALIGNED, J6_);
      wt = pinocchio::getFrameVelocity(m, d, cfg_.trunk_frame, LOCAL_WORLD_ALIGNED).angular();
      at = pinocchio::getFrameAcceleration(m, d, cfg_.trunk_frame, LOCAL_WORLD_ALIGNED).angular();
    } else {
      R = d.oMi[1].rotation();
      pinocchio::getJointJacobian(m, d, 1, LOCAL_WORLD_ALIGNED, J6_);
      wt = R * v.segment<3>(3);
      at.setZero();
    }
    const Eigen::Vector3d e_rot = R * pinocchio::log3(Eigen::Matrix3d(R.transpose() * in.trunk_rot));
    add_rows(J6_.bottomRows<3>(), cfg_.trunk_kp * e_rot - cfg_.trunk_kd * wt - at, Eigen::Vector3d::Constant(cfg_.w_trunk));
    // centroidal angular momentum, damped
    pinocchio::computeCentroidalMapTimeVariation(m, d, q, v);
    const Eigen::MatrixXd Ag = d.Ag.bottomRows<3>();
    const Eigen::Vector3d dAgv = d.dAg.bottomRows<3>() * v;
    add_rows(Ag, -cfg_.momentum_kd * (Ag * v) - dAgv, Eigen::Vector3d(cfg_.w_momentum, cfg_.w_momentum, cfg_.w_momentum_z));
    // swing soles
    for (int side = 0; side < 2; ++side) {
      const WbcSwing& sw = in.swing[side];
      if (!sw.active || in.contacts[side]) continue;
      const int fid = cfg_.foot_frames[side];
      const pinocchio::SE3& Mf = d.oMf[fid];
      J6_.setZero();
      pinocchio::getFrameJacobian(m, d, fid, LOCAL_WORLD_ALIGNED, J6_);
      const pinocchio::Motion vel = pinocchio::getFrameVelocity(m, d, fid, LOCAL_WORLD_ALIGNED);
      const pinocchio::Motion drift_s = pinocchio::getFrameClassicalAcceleration(m, d, fid, LOCAL_WORLD_ALIGNED);
      Eigen::Matrix<double, 6, 1> b6;
      b6.head<3>() = sw.acc + cfg_.swing_kp * (sw.pos - Mf.translation()) + cfg_.swing_kd * (sw.vel - vel.linear()) - drift_s.linear();
      b6.tail<3>() = cfg_.swing_kp * (Mf.rotation() * pinocchio::log3(Eigen::Matrix3d(Mf.rotation().transpose() * sw.rot))) - cfg_.swing_kd * vel.angular() -
                     drift_s.angular();
      add_rows(J6_, b6, Eigen::Matrix<double, 6, 1>::Constant(cfg_.w_swing));
    }
    // cost 0.5 x' H x + f' x
    H_.setZero(n, n);
    f_.setZero(n);
    const Eigen::MatrixXd JW = J_.transpose() * w_.asDiagonal();
    H_.topLeftCorner(nv_, nv_).noalias() = JW * J_;
    f_.head(nv_).noalias() = -(JW * b_);
    for (int i = 0; i < nj_; ++i) {  // posture of the joints: a selection of the joint accelerations
      const int vi = cfg_.v_index[i], qi = cfg_.q_index[i];
      H_(vi, vi) += w_posture_[i];
      f_[vi] -= w_posture_[i] * (cfg_.posture_kp * (in.posture_q[i] - q[qi]) + cfg_.posture_kd * (in.posture_v[i] - v[vi]));
    }
    H_.diagonal().head(nv_).array() += cfg_.damping;
    H_.diagonal().segment(nv_, nc).array() += cfg_.w_force;
    // contact Jacobians (sole frames) and the joint torques tau = Gt x + h_a
    Eigen::MatrixXd Jcs(nc, nv_);
    for (int i = 0; i < ns; ++i) {
      J6_.setZero();
      pinocchio::getFrameJacobian(m, d, cfg_.foot_frames[sides[i]], LOCAL, J6_);
      Jcs.middleRows(6 * i, 6) = J6_;
    }
    Gt_.resize(nj_, n);
    Eigen::VectorXd h_a(nj_), vj(nj_);
    for (int i = 0; i < nj_; ++i) {
      const int vi = cfg_.v_index[i];
      Gt_.row(i).head(nv_) = M.row(vi);
      Gt_.row(i).tail(nc) = -Jcs.col(vi).transpose();
      h_a[i] = h[vi];
      vj[i] = v[vi];
    }
    if (cfg_.w_torque > 0) {
      H_.noalias() += cfg_.w_torque * (Gt_.transpose() * Gt_);
      f_.noalias() += cfg_.w_torque * (Gt_.transpose() * h_a);
    }
    // equalities CE x + ce0 = 0: the floating base's equations of motion, each loaded sole at rest, the hard CoM rows
    const int n_hard = cfg_.com_xy_hard ? 2 : 0;
    const int n_eq = 6 + nc + n_hard;
    CE_.setZero(n_eq, n);
    ce0_.resize(n_eq);
    CE_.topLeftCorner(6, nv_) = M.topRows(6);  // M_u a - J_u^T f = -h_u
    CE_.block(0, nv_, 6, nc) = -Jcs.leftCols(6).transpose();
    ce0_.head(6) = h.head(6);
    for (int i = 0; i < ns; ++i) {
      const int fid = cfg_.foot_frames[sides[i]];
      const Eigen::Matrix<double, 6, 1> drift_c = pinocchio::getFrameAcceleration(m, d, fid, LOCAL).toVector();
      const Eigen::Matrix<double, 6, 1> vel_c = pinocchio::getFrameVelocity(m, d, fid, LOCAL).toVector();
      CE_.block(6 + 6 * i, 0, 6, nv_) = Jcs.middleRows(6 * i, 6);
      ce0_.segment<6>(6 + 6 * i) = drift_c + cfg_.contact_kd * vel_c;
    }
    if (n_hard) {  // J_c,xy a + drift_xy = the law's horizontal CoM acceleration
      CE_.block(6 + nc, 0, 2, nv_) = Jc.topRows(2);
      ce0_.tail(2) = drift.head(2) - acc.head(2);
    }
    // inequalities CI x + ci0 >= 0: the wrench cones, the drives (motor line), the speed after one period
    t_lo_.resize(nj_);
    t_hi_.resize(nj_);
    for (int i = 0; i < nj_; ++i) {
      double hi = std::min(cfg_.tau_max[i], cfg_.stall[i] * (1.0 - vj[i] / cfg_.w0[i]));
      double lo = std::max(-cfg_.tau_max[i], -cfg_.stall[i] * (1.0 + vj[i] / cfg_.w0[i]));
      t_hi_[i] = std::max(hi, 0.0) - h_a[i];  // beyond no-load speed: only braking torque (bounded at zero)
      t_lo_[i] = std::min(lo, 0.0) - h_a[i];
    }
    b_lo_.resize(nj_);
    b_hi_.resize(nj_);
    for (int i = 0; i < nj_; ++i) {
      const double vmax = cfg_.v_max[i];
      b_lo_[i] = (-vmax - vj[i]) / cfg_.dt;
      b_hi_[i] = (vmax - vj[i]) / cfg_.dt;
      b_lo_[i] = std::min(b_lo_[i], b_hi_[i]);
    }
    WbcOutput out;
    const auto t_qp = std::chrono::steady_clock::now();
    constexpr int kOptimal = eiquadprog::solvers::EIQUADPROG_FAST_OPTIMAL;
    bool hard = n_hard > 0, drives = true;
    Speed speed = Speed::kAll;
    int status = qp(n, ns, sides, hard, speed, drives);
    if (status != kOptimal && hard) {
      hard = false;  // the task stays in the cost
      ++hard_dropped_;
      status = qp(n, ns, sides, hard, speed, drives);
    }
    if (status != kOptimal) {
      // First drop only the speed bounds of the joints already at or beyond their limit (their bound asks for braking to
      // the limit within one period, which the drives may not give); the others keep theirs (their bound admits a = 0).
      out.relaxed = true;
      int n_bounded = 0, n_over = 0;
      for (int i = 0; i < nj_; ++i) {
        over_[i] = has_speed_bound_[i] && std::abs(vj[i]) >= cfg_.v_max[i];
        n_bounded += has_speed_bound_[i], n_over += over_[i];
      }
      if (n_over > 0 && n_over < n_bounded) {
        speed = Speed::kWithinLimit;
        out.speed_dropped = n_over;
        status = qp(n, ns, sides, hard, speed, drives);
      }
      if (status != kOptimal) {
        speed = Speed::kNone;
        out.speed_dropped = n_bounded;
        status = qp(n, ns, sides, hard, speed, drives);
      }
      if (status != kOptimal) {
        drives = false;
        status = qp(n, ns, sides, hard, speed, drives);
        if (status != kOptimal)
          throw WbcInfeasible("whole-body inverse dynamics: eiquadprog status " + std::to_string(status) + " even without the speed and drive limits");
      }
    }
    out.status = status;
    const auto t_end = std::chrono::steady_clock::now();
    assembly_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(t_qp - t_start).count();
    qp_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(t_end - t_qp).count();
    const Eigen::VectorXd a = x_.head(nv_);
    const Eigen::VectorXd fc = x_.tail(nc);
    out.tau = Gt_ * x_ + h_a;
    out.a.resize(nj_);
    for (int i = 0; i < nj_; ++i) out.a[i] = a[cfg_.v_index[i]];
    out.a_base = a.head<6>();
    out.wrenches.setZero();
    for (int i = 0; i < ns; ++i) {
      const int s = sides[i];
      out.wrenches.row(s) = fc.segment<6>(6 * i).transpose();
      const auto& half = s == 0 ? cfg_.half_left : cfg_.half_right;
      const double hx = 0.99 * cfg_.cop_fraction * half[0], hy = 0.99 * cfg_.cop_fraction * half[1];
      const double fz = fc[6 * i + 2];
      out.cop_at_edge[s] = fz > 0 && (std::abs(fc[6 * i + 4]) >= hx * fz || std::abs(fc[6 * i + 3]) >= hy * fz);
    }
    out.com_acc = Jc * a + drift;
    return out;
  }

 private:
  void add_rows(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Ref<const Eigen::VectorXd>& w) {
    const int k = static_cast<int>(J.rows());
    J_.middleRows(rows_, k) = J;
    b_.segment(rows_, k) = b;
    w_.segment(rows_, k) = w;
    rows_ += k;
  }

  // The rows C and lower bounds of C f >= lo of one sole's wrench (sole frame): friction pyramid, CoP inside the
  // sole, torsion, least normal force. The torsion bound is |mz| <= torsion_m fz, or with wrench_cone the contact
  // wrench cone of the rectangle (the wrenches that friction pyramids |f_x|, |f_y| <= mu' f_z at its four corners
  // (+-X, +-Y) can give; Caron, Pham, Nakamura 2015, ICRA, "Stability of surface contacts for humanoid robots:
  // closed-form formulae of the contact wrench cone"): with the pyramid and CoP rows,
  //   -mu'(X+Y) fz + |Y fx - mu' mx| + |X fy - mu' my| <= mz <= mu'(X+Y) fz - |Y fx + mu' mx| - |X fy + mu' my|,
  // eight rows, one per sign of the two absolute values; the torsion a sole can hold shrinks to zero at a corner.
  void build_cone(int side) {
    const auto& half = side == 0 ? cfg_.half_left : cfg_.half_right;
    const double hx = cfg_.cop_fraction * half[0], hy = cfg_.cop_fraction * half[1];
    const double mu = cfg_.mu / std::sqrt(2.0);
    const int n_rows = cfg_.wrench_cone ? 17 : 11;
    Eigen::Matrix<double, Eigen::Dynamic, 6> C = Eigen::Matrix<double, Eigen::Dynamic, 6>::Zero(n_rows, 6);
    int r = 0;
    for (double s : {1.0, -1.0}) {
      C(r, 0) = -s, C(r, 2) = mu, ++r;  // mu fz -+ fx >= 0
      C(r, 1) = -s, C(r, 2) = mu, ++r;
      C(r, 2) = hy, C(r, 3) = -s, ++r;  // hy fz -+ mx >= 0
      C(r, 2) = hx, C(r, 4) = -s, ++r;  // hx fz -+ my >= 0
      if (!cfg_.wrench_cone) C(r, 2) = cfg_.torsion_m, C(r, 5) = -s, ++r;
    }
    if (cfg_.wrench_cone)
      for (double s1 : {1.0, -1.0})
        for (double s2 : {1.0, -1.0})
          for (double t : {1.0, -1.0}) {  // mu'(X+Y) fz - t mz - s1 (Y fx + t mu' mx) - s2 (X fy + t mu' my) >= 0
            C(r, 0) = -s1 * hy, C(r, 1) = -s2 * hx, C(r, 2) = mu * (hx + hy);
            C(r, 3) = -s1 * t * mu, C(r, 4) = -s2 * t * mu, C(r, 5) = -t, ++r;
          }
    C(r, 2) = 1.0;
    cone_[side] = C;
    cone_lo_[side] = Eigen::VectorXd::Zero(n_rows);
    cone_lo_[side][n_rows - 1] = cfg_.min_normal_n_per_kg * mass_;
  }

  // Which joints' speed bounds are in the QP: all, only those of the joints within their limit (over_ false), none.
  enum class Speed { kAll, kWithinLimit, kNone };

  // Solve with the current rows; the flags say which bound groups are in. Returns eiquadprog's status, x_ the solution.
  int qp(int n, int ns, const int* sides, bool hard, Speed speed, bool drives) {
    auto speed_bounded = [&](int i) { return has_speed_bound_[i] && (speed == Speed::kAll || (speed == Speed::kWithinLimit && !over_[i])); };
    const int n_eq = hard ? static_cast<int>(CE_.rows()) : static_cast<int>(CE_.rows()) - (cfg_.com_xy_hard ? 2 : 0);
    const int n_cone = static_cast<int>(cone_[0].rows());
    int n_in = n_cone * ns;
    if (drives)
      for (int i = 0; i < nj_; ++i) n_in += 2 * has_torque_bound_[i];
    for (int i = 0; i < nj_; ++i) n_in += 2 * speed_bounded(i);
    CI_.setZero(n_in, n);
    ci0_.resize(n_in);
    int r = 0;
    for (int i = 0; i < ns; ++i) {  // C f - lo >= 0
      CI_.block(r, nv_ + 6 * i, n_cone, 6) = cone_[sides[i]];
      ci0_.segment(r, n_cone) = -cone_lo_[sides[i]];
      r += n_cone;
    }
    if (drives)
      for (int i = 0; i < nj_; ++i) {
        if (!has_torque_bound_[i]) continue;
        CI_.row(r) = -Gt_.row(i), ci0_[r++] = t_hi_[i];  // hi - Gt x >= 0
        CI_.row(r) = Gt_.row(i), ci0_[r++] = -t_lo_[i];  // Gt x - lo >= 0
      }
    for (int i = 0; i < nj_; ++i) {
      if (!speed_bounded(i)) continue;
      const int vi = cfg_.v_index[i];
      CI_(r, vi) = -1.0, ci0_[r++] = b_hi_[i];
      CI_(r, vi) = 1.0, ci0_[r++] = -b_lo_[i];
    }
    solver_.reset(n, n_eq, n_in);
    x_.resize(n);
    if (n_eq == CE_.rows()) return solver_.solve_quadprog(H_, f_, CE_, ce0_, CI_, ci0_, x_);
    const Eigen::MatrixXd CE = CE_.topRows(n_eq);
    const Eigen::VectorXd ce0 = ce0_.head(n_eq);
    return solver_.solve_quadprog(H_, f_, CE, ce0, CI_, ci0_, x_);
  }

  WbcConfig cfg_;
  pinocchio::Model model_;
  pinocchio::Data data_;
  int nv_ = 0, nj_ = 0, rows_ = 0;
  double mass_ = 0;
  long hard_dropped_ = 0, assembly_ns_ = 0, qp_ns_ = 0;
  Eigen::VectorXd w_posture_, a0_, b_, w_, f_, ce0_, ci0_, x_, t_lo_, t_hi_, b_lo_, b_hi_;
  std::vector<char> has_torque_bound_, has_speed_bound_, over_;  // per joint (over_: at or beyond its speed limit, this tick)
  Eigen::MatrixXd J_, M_, H_, Gt_, CE_, CI_;
  pinocchio::Data::Matrix6x J6_;
  std::array<Eigen::Matrix<double, Eigen::Dynamic, 6>, 2> cone_;
  std::array<Eigen::VectorXd, 2> cone_lo_;
  eiquadprog::solvers::EiquadprogFast solver_;
};

}  // namespace bipedlab
