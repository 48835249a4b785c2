// The project's one differential IK: bipedlab.walking.qp_ik.QpIk's step, compiled.
//
// Each step linearizes the tasks at the current q and solves one strictly convex QP
//
//   min_dq  sum_i w_i |J_i dq - e_i|^2 + w_p |dq_j - (q_n - q_j)|^2 + lambda |dq|^2
//   s.t.    max(q_lo - q_j, -qdot_max dt) <= dq_j <= min(q_hi - q_j, qdot_max dt)
//
// over the leg model's v (free-flyer base, then its joints), with tasks: both soles' poses
// (6 + 6 rows), the CoM position (3), the trunk orientation (3) and optionally the vertical
// angular momentum (1); j runs over the solved joints (legs, then free joints). Orientation
// errors are R log3(R^T R_target) in the world frame, the Jacobians LOCAL_WORLD_ALIGNED. Then
// q <- integrate(q, dq). The QP is BoxQp: the unconstrained minimizer (Cholesky of the normal
// equations), kept when it is inside the bounds (then it is the QP's optimum), else
// eiquadprog's Goldfarb-Idnani dual active set on the bounds. Its Python driver is
// bipedlab.walking.qp_ik (the records QpIkConfig and IkTasks), the thesis walk's tick
// (walk_tick.hpp) calls it directly; tests/walking/_qp_ik_reference.py is the DAQP twin the
// tests compare it with.
//
// Units: SI (m, rad). Indices are 0-based in the arrays named.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <eiquadprog/eiquadprog-fast.hpp>
#include <limits>
#include <memory>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/multibody.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "no_bound.hpp"

namespace bipedlab {

using Vec = Eigen::VectorXd;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using MatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Outcome of a QP, as DAQP's exit flags (the Python side's QpIk.status keeps their meaning).
enum QpStatus : int {
  QP_OPTIMAL = 1,
  QP_INFEASIBLE = -1,
  QP_UNBOUNDED = -3,
  QP_MAX_ITER = -4,
  QP_NOT_CONVEX = -5,  // the Hessian is not positive definite (no damping, singular tasks) or not finite
  QP_REDUNDANT = -6,   // the fixed joints' equalities are linearly dependent
};

// min 0.5 x'Hx + f'x  s.t.  lo_i <= x_i <= hi_i for every i (|bound| >= kNoBound: none; lo_i >= hi_i: x_i = hi_i),
// H symmetric positive definite. Keeps its buffers between calls.
class BoxQp {
 public:
  int solve(const Eigen::MatrixXd& H, const Vec& f, const Vec& lo, const Vec& hi, Vec& x) {
    const Eigen::Index n = f.size();
    if (H.rows() != n || H.cols() != n || lo.size() != n || hi.size() != n) throw std::invalid_argument("BoxQp: H, f, lo, hi sizes differ");
    llt_.compute(H);
    if (llt_.info() != Eigen::Success) return QP_NOT_CONVEX;
    x = -f;
    llt_.solveInPlace(x);
    if (!x.allFinite()) return QP_NOT_CONVEX;
    active_set_ = false;
    int neq = 0, nin = 0;
    bool inside = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool has_lo = lo[i] > -kNoBound, has_hi = hi[i] < kNoBound;
      if (has_lo && has_hi && lo[i] >= hi[i])
        ++neq, inside = inside && x[i] == hi[i];
      else
        nin += has_lo + has_hi, inside = inside && (!has_lo || x[i] >= lo[i]) && (!has_hi || x[i] <= hi[i]);
    }
    if (inside) return QP_OPTIMAL;  // the unconstrained minimizer of a strictly convex QP, inside the bounds: its optimum
    active_set_ = true;
    CE_.setZero(neq, n), ce0_.resize(neq), CI_.setZero(nin, n), ci0_.resize(nin);
    for (Eigen::Index i = 0, e = 0, k = 0; i < n; ++i) {
      const bool has_lo = lo[i] > -kNoBound, has_hi = hi[i] < kNoBound;
      if (has_lo && has_hi && lo[i] >= hi[i]) {
        CE_(e, i) = 1.0, ce0_[e++] = -hi[i];  // x_i - hi_i = 0
        continue;
      }
      if (has_lo) CI_(k, i) = 1.0, ci0_[k++] = -lo[i];  // x_i - lo_i >= 0
      if (has_hi) CI_(k, i) = -1.0, ci0_[k++] = hi[i];  // hi_i - x_i >= 0
    }
    // eiquadprog stops when the summed bound violation is below 100 n_ineq eps c1 c2, with c1 = trace(H) and
    // c2 = trace(L^-T) its estimate of cond(H) (a damped IK's is ~1e7: micro-radians). Scaling H and f by alpha
    // leaves the minimizer as it is and c1 c2 times sqrt(alpha): alpha = 1 / (c1 c2)^2 makes the tolerance
    // 100 n_ineq eps in x's own units, as tight as the bounds themselves.
    const double c1 = H.trace(), c2 = llt_.matrixLLT().diagonal().cwiseInverse().sum();
    const double alpha = 1.0 / ((c1 * c2) * (c1 * c2));
    Hs_ = alpha * H, fs_ = alpha * f;
    switch (qp_.solve_quadprog(Hs_, fs_, CE_, ce0_, CI_, ci0_, x)) {
      case eiquadprog::solvers::EIQUADPROG_FAST_OPTIMAL: return QP_OPTIMAL;
      case eiquadprog::solvers::EIQUADPROG_FAST_INFEASIBLE: return QP_INFEASIBLE;
      case eiquadprog::solvers::EIQUADPROG_FAST_UNBOUNDED: return QP_UNBOUNDED;
      case eiquadprog::solvers::EIQUADPROG_FAST_MAX_ITER_REACHED: return QP_MAX_ITER;
      default: return QP_REDUNDANT;
    }
  }
  bool used_active_set() const { return active_set_; }  // the last solve needed the active-set solver

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_;
  eiquadprog::solvers::EiquadprogFast qp_;
  Eigen::MatrixXd CE_, CI_, Hs_;
  Vec ce0_, ci0_, fs_;
  bool active_set_ = false;
};

// The constants of a QpIk (the Python record bipedlab.walking.qp_ik.QpIkConfig, field by field).
struct QpIkConfig {
  std::vector<int> q_index, v_index;  // per solved joint (legs, then free joints): index in q and in v
  std::array<int, 2> foot_frames{};   // left and right sole frame ids
  int trunk_frame = -1;               // frame whose orientation the trunk task holds; -1: the floating base (joint 1)
  Vec nominal;                        // per joint: the posture task's angles [rad]
  Vec lower, upper;                   // per joint: position limits [rad] (+-inf: none)
  Vec step_bound;                     // per joint: largest |dq| per step [rad] (inf or >= kNoBound: none)
  double com_weight = 100.0, trunk_weight = 10.0, posture_weight = 1e-3, damping = 1e-6, momentum_weight = 0.0;
};

// The targets of one solve (bipedlab.walking.qp_ik.IkTasks): world frame.
struct IkTargets {
  std::array<Vec3, 2> foot_pos{Vec3::Zero(), Vec3::Zero()};  // [m]
  std::array<Mat3, 2> foot_rot{Mat3::Identity(), Mat3::Identity()};
  std::array<double, 2> foot_weight{100.0, 100.0};
  Vec3 com = Vec3::Zero();  // [m]
  Mat3 trunk_rot = Mat3::Identity();
};

// Rows of QpIk::jacobian() / error().
enum IkRow : int { ROW_LEFT_SOLE = 0, ROW_RIGHT_SOLE = 6, ROW_COM = 12, ROW_TRUNK = 15, ROW_MOMENTUM = 18 };

class QpIk {
 public:
  QpIk(std::shared_ptr<const pinocchio::Model> model, QpIkConfig cfg) : model_(std::move(model)), cfg_(std::move(cfg)) {
    if (!model_) throw std::invalid_argument("QpIk: no model");
    const auto& m = *model_;
    auto fail = [](const std::string& what) { throw std::invalid_argument("QpIk config: " + what); };
    const size_t n = cfg_.q_index.size();
    if (m.njoints < 2 || m.nv < 6) fail("the model has no free-flyer root");
    if (cfg_.v_index.size() != n) fail("q_index and v_index differ in length");
    for (size_t i = 0; i < n; ++i)
      if (cfg_.q_index[i] < 7 || cfg_.q_index[i] >= m.nq || cfg_.v_index[i] < 6 || cfg_.v_index[i] >= m.nv) fail("q_index/v_index outside the model's joints");
    for (int f : cfg_.foot_frames)
      if (f < 0 || f >= static_cast<int>(m.nframes)) fail("foot frame id");
    if (cfg_.trunk_frame < -1 || cfg_.trunk_frame >= static_cast<int>(m.nframes)) fail("trunk frame id");
    check_joint_vectors(cfg_.nominal, cfg_.lower, cfg_.upper, cfg_.step_bound);
    for (double w : {cfg_.com_weight, cfg_.trunk_weight, cfg_.posture_weight, cfg_.damping, cfg_.momentum_weight})
      if (!(w >= 0.0) || !std::isfinite(w)) fail("weights and damping must be finite and >= 0");
    data_ = pinocchio::Data(m);
    q_ = pinocchio::neutral(m);
    const int rows = cfg_.momentum_weight > 0.0 ? 19 : 18;
    J_ = MatX::Zero(rows, m.nv);
    Jf_ = pinocchio::Data::Matrix6x::Zero(6, m.nv);
    e_ = Vec::Zero(rows), w_ = Vec::Ones(rows);
    H_ = Eigen::MatrixXd::Zero(m.nv, m.nv);
    f_ = Vec::Zero(m.nv), dq_ = Vec::Zero(m.nv);
    lo_ = Vec::Constant(m.nv, -kNoBound), hi_ = Vec::Constant(m.nv, kNoBound);
  }

  // Advance q by `iterations` QP steps towards `t`; the QpStatus of the last step (a failed step leaves q as it was
  // and ends the call).
  int solve(const IkTargets& t, int iterations) {
    if (iterations < 0) throw std::invalid_argument("QpIk.solve: iterations must be >= 0");
    for (int k = 0; k < iterations; ++k) {
      linearize(t);
      build_qp();
      status_ = qp_.solve(H_, f_, lo_, hi_, dq_);
      if (status_ != QP_OPTIMAL) return status_;
      q_ = pinocchio::integrate(*model_, q_, dq_);
    }
    residual_ = std::sqrt(e_.dot(e_));
    return status_;
  }

  void set_q(const Vec& q) {
    if (q.size() != model_->nq) throw std::invalid_argument("QpIk: q must have nq = " + std::to_string(model_->nq) + " entries");
    q_ = q;
  }
  const Vec& q() const { return q_; }
  Vec joint_q() const {  // the solved joints' angles [rad], in q_index order
    Vec out(cfg_.q_index.size());
    for (size_t i = 0; i < cfg_.q_index.size(); ++i) out[i] = q_[cfg_.q_index[i]];
    return out;
  }
  void set_nominal(const Vec& nominal) { check_joint_vectors(nominal, cfg_.lower, cfg_.upper, cfg_.step_bound), cfg_.nominal = nominal; }
  void set_limits(const Vec& lower, const Vec& upper, const Vec& step_bound) {
    check_joint_vectors(cfg_.nominal, lower, upper, step_bound);
    cfg_.lower = lower, cfg_.upper = upper, cfg_.step_bound = step_bound;
  }
  const QpIkConfig& config() const { return cfg_; }
  const pinocchio::Model& model() const { return *model_; }
  double residual() const { return residual_; }  // |e| at the last step's linearization point (task units, unweighted)
  int status() const { return status_; }
  bool used_active_set() const { return qp_.used_active_set(); }
  // The tasks' Jacobian (rows IkRow, columns v) and errors at the last step's linearization point.
  const MatX& jacobian() const { return J_; }
  const Vec& error() const { return e_; }

 private:
  void check_joint_vectors(const Vec& nominal, const Vec& lower, const Vec& upper, const Vec& step_bound) const {
    const auto n = static_cast<Eigen::Index>(cfg_.q_index.size());
    if (nominal.size() != n || lower.size() != n || upper.size() != n || step_bound.size() != n)
      throw std::invalid_argument("QpIk config: nominal, lower, upper and step_bound need one entry per joint (" + std::to_string(n) + ")");
    if (!nominal.allFinite()) throw std::invalid_argument("QpIk config: nominal must be finite");
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::isnan(lower[i]) || std::isnan(upper[i]) || !(step_bound[i] >= 0.0))
        throw std::invalid_argument("QpIk config: limits must not be NaN and step_bound must be >= 0");
  }

  // J, e, w at q_ (the Gauss-Newton linearization of every task).
  void linearize(const IkTargets& t) {
    using pinocchio::LOCAL_WORLD_ALIGNED;
    const auto& m = *model_;
    auto& d = data_;
    J_.middleRows(ROW_COM, 3) = pinocchio::jacobianCenterOfMass(m, d, q_, false);  // also the joints' placements and Jacobians
    e_.segment<3>(ROW_COM) = t.com - d.com[0];
    for (int side = 0; side < 2; ++side) {
      const pinocchio::SE3& M = pinocchio::updateFramePlacement(m, d, cfg_.foot_frames[side]);
      const int r = side == 0 ? ROW_LEFT_SOLE : ROW_RIGHT_SOLE;
      e_.segment<3>(r) = t.foot_pos[side] - M.translation();
      e_.segment<3>(r + 3) = M.rotation() * pinocchio::log3(Mat3(M.rotation().transpose() * t.foot_rot[side]));
      Jf_.setZero();
      pinocchio::getFrameJacobian(m, d, cfg_.foot_frames[side], LOCAL_WORLD_ALIGNED, Jf_);
      J_.middleRows(r, 6) = Jf_;
      w_.segment<6>(r).setConstant(t.foot_weight[side]);
    }
    Jf_.setZero();
    Mat3 R;
    if (cfg_.trunk_frame >= 0) {
      R = pinocchio::updateFramePlacement(m, d, cfg_.trunk_frame).rotation();
      pinocchio::getFrameJacobian(m, d, cfg_.trunk_frame, LOCAL_WORLD_ALIGNED, Jf_);
    } else {
      R = d.oMi[1].rotation();
      pinocchio::getJointJacobian(m, d, 1, LOCAL_WORLD_ALIGNED, Jf_);
    }
    J_.middleRows(ROW_TRUNK, 3) = Jf_.bottomRows(3);
    e_.segment<3>(ROW_TRUNK) = R * pinocchio::log3(Mat3(R.transpose() * t.trunk_rot));
    w_.segment<3>(ROW_COM).setConstant(cfg_.com_weight);
    w_.segment<3>(ROW_TRUNK).setConstant(cfg_.trunk_weight);
    if (J_.rows() > ROW_MOMENTUM) {  // no vertical angular momentum: the upper body turns against the swing leg
      J_.row(ROW_MOMENTUM) = pinocchio::computeCentroidalMap(m, d, q_).row(5);
      e_[ROW_MOMENTUM] = 0.0, w_[ROW_MOMENTUM] = cfg_.momentum_weight;
    }
  }

  // H = J' W J + lambda I + posture, f = -J' W e - posture, and the bounds of dq on the joints.
  void build_qp() {
    JW_.noalias() = w_.asDiagonal() * J_;
    H_.noalias() = J_.transpose() * JW_;
    f_.noalias() = -(JW_.transpose() * e_);
    H_.diagonal().array() += cfg_.damping;
    for (size_t i = 0; i < cfg_.v_index.size(); ++i) {
      const int v = cfg_.v_index[i];
      const double qj = q_[cfg_.q_index[i]], sb = cfg_.step_bound[i];
      H_(v, v) += cfg_.posture_weight;
      f_[v] -= cfg_.posture_weight * (cfg_.nominal[i] - qj);
      const double lo = std::max(cfg_.lower[i] - qj, -sb), hi = std::min(cfg_.upper[i] - qj, sb);
      lo_[v] = std::min(lo, hi), hi_[v] = hi;  // a joint outside its limits may only move back
    }
  }

  std::shared_ptr<const pinocchio::Model> model_;
  QpIkConfig cfg_;
  pinocchio::Data data_;
  Vec q_, e_, w_, f_, dq_, lo_, hi_;
  MatX J_, JW_;
  pinocchio::Data::Matrix6x Jf_;
  Eigen::MatrixXd H_;
  BoxQp qp_;
  double residual_ = std::numeric_limits<double>::infinity();
  int status_ = QP_OPTIMAL;
};

// One differential-IK step of any stacked task: min |J dq - e|_W^2 + lambda |dq|^2  s.t. lo <= dq <= hi
// (bipedlab.walking.qp_ik.solve_ik_step). Returns the QpStatus (QP_INFEASIBLE where lo > hi); dq the step.
inline int ik_step(const MatX& J, const Vec& e, double damping, const Vec& weights, const Vec& lo, const Vec& hi, Vec& dq) {
  const Eigen::Index n = J.cols();
  if (e.size() != J.rows() || weights.size() != J.rows()) throw std::invalid_argument("ik_step: error and weights need one entry per row of the Jacobian");
  if (lo.size() != n || hi.size() != n) throw std::invalid_argument("ik_step: lower and upper need one entry per column of the Jacobian");
  if (!(damping >= 0.0)) throw std::invalid_argument("ik_step: damping must be >= 0");
  if ((lo.array() > hi.array()).any()) return QP_INFEASIBLE;  // (BoxQp would fix such a step at hi: QpIk's clamping)
  const MatX JW = weights.asDiagonal() * J;
  Eigen::MatrixXd H = J.transpose() * JW;
  H.diagonal().array() += damping;
  const Vec f = -(JW.transpose() * e);
  BoxQp qp;
  return qp.solve(H, f, lo, hi, dq);
}

}  // namespace bipedlab
