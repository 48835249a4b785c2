// The 1 kHz tick of the LIPM walk of bipedlab, compiled: sensors -> WalkingController -> mj_step.
//
// The implementation of the thesis walk's per-tick law (and of the parts of
// bipedlab.sim.walk_loop.run_walk that run every tick). Its constants come from Python in
// one record, bipedlab.walking.tick_records.TickConfig (the controller builds it from its
// parameters; no constant of the law is typed here), the plant's in TickLoop; its Python
// twin, WalkingController.step, reads the same record and is the test reference
// (tests/native compares the two). What happens a few times per step (the pattern
// generator's planning at lift-off, landing and segment ends) stays in Python: the tick
// stops *before* the planner would change the segment, hands its state back (TickState),
// and the planner's TickPlan comes back through set_plan. The IK step is the project's one,
// QpIk of qp_ik.hpp, with the controller's own QpIkConfig (NativeWalk passes WalkingController.ik.config;
// without one, thesis_ik below builds the same from TickConfig: the one place here that types IK weights).
//
// Units: SI (m, s, rad, N, N m). Indices are 0-based positions in the arrays named.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <chrono>
#include <csetjmp>
#include <cstring>
#include <stdexcept>
#include <cmath>
#include <limits>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "knee.hpp"
#include "qp_ik.hpp"

namespace bipedlab {

using Vec2 = Eigen::Vector2d;  // (Vec, Vec3, Mat3, MatX: qp_ik.hpp)

// Phases as in bipedlab.walking.pattern.Phase (the order of its members).
enum WalkPhase : int { STAND = 0, DOUBLE = 1, SINGLE = 2, ABSORB = 3, STOP = 4, DONE_PHASE = 5 };

// What WalkTick::run stopped for.
enum RunStop : int {
  STOP_EVENT = 1,  // the planner must run (WalkingController.advance) before this tick goes on
  STOP_TIME = 2,   // the tick that reached t_stop is done (log / video / progress are due)
  STOP_FALL = 3,   // the fall check fired after this tick
  STOP_DONE = 4,   // the walk is done (status DONE) after this tick
  STOP_TICKS = 5,  // max_ticks ticks are done
  STOP_NOISE = 6,  // the sensor noise drawn so far is used up: WalkTick::set_noise, then run again
  STOP_NONFINITE = 7,  // the control law commanded a NaN or infinite torque; the plant was not stepped
};

namespace detail {
inline thread_local std::jmp_buf* step_jump = nullptr;
inline thread_local char step_error[1024] = {0};
inline void on_mujoco_error(const char* msg) {
  std::strncpy(step_error, msg, sizeof step_error - 1);
  std::longjmp(*step_jump, 1);
}
}  // namespace detail

// mj_step that returns false (message in detail::step_error) on a MuJoCo error instead of
// MuJoCo's default handler, which ends the process. No C++ object lives between setjmp and
// the longjmp (only MuJoCo's C frames are skipped). mju_user_error is global: while a
// guarded step runs, a MuJoCo error in another thread would jump here too (the walk loop
// is single-threaded).
inline bool guarded_step(const mjModel* m, mjData* d) {
  std::jmp_buf buf;
  void (*previous)(const char*) = mju_user_error;
  detail::step_jump = &buf;
  mju_user_error = detail::on_mujoco_error;
  bool ok = true;
  if (setjmp(buf) == 0)
    mj_step(m, d);
  else
    ok = false;
  mju_user_error = previous;
  detail::step_jump = nullptr;
  return ok;
}

// Where a tick's time goes (WalkTick::profile_ns), summed over the ticks of a walk.
enum ProfilePart : int { PROF_SENSORS = 0, PROF_IK, PROF_ESTIMATE, PROF_GRAVITY, PROF_KNEES, PROF_CONTROL_REST, PROF_MJ_STEP, PROF_LOOP_REST, PROF_PARTS };
inline const char* const kProfileNames[PROF_PARTS] = {
    "sensor read (+ pushes, planner check)", "whole-body IK (1 QpIk step, qp_ik.hpp)", "posture estimate (support-leg kinematics)",
    "gravity feed-forward (RNEA + foot-force split)", "two knee clutch controllers", "rest of the control law (pattern, swing foot, ZMP, PD, limits)",
    "mj_step", "rest of the loop (ctrl copy, energy, fall check)"};

using Clock = std::chrono::steady_clock;
inline double ns_since(Clock::time_point t0) { return std::chrono::duration<double, std::nano>(Clock::now() - t0).count(); }

// Everything constant over a walk (filled by the binding from TickConfig and TickLoop, field by field).
struct WalkConfig {
  // sensors: addresses in mjData.sensordata, in Sensors.joint_pos order, and of the foot F/T (left xyz, right xyz)
  std::vector<int> pos_adr, vel_adr;
  std::array<int, 6> force_adr{}, torque_adr{};
  int encoder_counts = 0;
  double force_std = 0.0, torque_std = 0.0;  // noise: drawn in Python, see WalkTick::set_noise
  // controller index maps (WalkingController.__init__)
  std::vector<int> enc;            // 12: joint_pos index of each leg joint (drive encoder at the knees)
  std::vector<int> gap_leg;        // leg indices of the clutch knees
  std::vector<int> gap_enc;        // their gap encoders (joint_pos index)
  std::vector<int> act_leg;        // 12: actuator index of each leg joint
  std::vector<int> other;          // actuator indices of the other joints (arms, head)
  std::vector<int> other_enc;      // their joint_pos indices
  std::vector<double> other_ref;   // their nominal angles [rad]
  std::vector<double> effort;      // nu: torque limits [N m]
  std::vector<int> shank_enc;      // per knee (side 0, 1): joint_vel index of its gap joint
  int nu = 0;
  // gains and thresholds (GainParams)
  double kp_leg = 0, kd_leg = 0, kp_other = 0, kd_other = 0, impact_fz = 0, impact_phase = 0, late_landing_s = 0;
  double lowering_speed_m_s = 0, lowering_depth_m = 0, correction_from = 0, correction_at = 0;
  bool gravity_ff = true;
  // walk (WalkParams, PatternGenerator.gam) and feet
  double com_height = 0, step_height = 0, swing_lift = 0, zmp_gain = 1, zmp_correction_max = 0, gam = 0;
  double half_x = 0, half_y = 0, sole_mass = 0, gravity = 0, cop_fz_min = 0, zmp_min_load = 0, flat_fz_min = 0, flat_cop_fraction = 0, min_foot_share = 0;
  double kappa = 0, offset_rate_hz = 0;  // swing compensation on (the offsets come with the segment, offset_rate_hz per second)
  // the reduced leg model of the IK and the posture estimate, and the IK's damping (its other constants: thesis_ik)
  std::string model;  // pinocchio.Model.saveToString()
  std::vector<int> q_index, v_index;  // 12 each
  int foot_frame[2] = {0, 0};
  double ik_damping = 0;
  // loop (run_walk)
  std::vector<int> dof;  // nu: qvel index of each actuator's joint
  int torso = 0;
  double z_fall = 0, cos_fall = 0, time_tol_s = 0;
};

// One planned segment (bipedlab.walking.pattern.Segment) with its CoM curve.
struct SegmentC {
  int phase = STAND;
  double t0 = 0, duration = 0;
  int support = -1;  // 0 left, 1 right, -1 both feet
  int step = 0;
  bool lipm = false;  // LipmArc (else Hermite)
  double c[4][2] = {};  // Hermite: power-basis rows c0..c3; LipmArc: c[0] = c1, c[1] = c2, c[2] = p_sf
  double p1[2] = {}, v1[2] = {};  // Hermite end (duration <= 0)
  Vec2 swing_from = Vec2::Zero(), swing_to = Vec2::Zero();
  std::vector<double> delta;  // planned CoM offset per ms of the single support (swing compensation)
  double t_end() const { return t0 + duration; }
};

// Whether every index of v is in [0, n).
inline bool indices_below(const std::vector<int>& v, int n) {
  return std::all_of(v.begin(), v.end(), [n](int i) { return i >= 0 && i < n; });
}

inline double clamp01(double s) { return std::min(std::max(s, 0.0), 1.0); }  // min(max(s, 0), 1) as in Python

// Hermite.at / LipmArc.at: position, velocity, acceleration (x, y) at t - t0.
inline void com_at(const SegmentC& s, double t, double* p, double* v, double* a) {
  if (s.lipm) {
    double tt = std::min(std::max(t, 0.0), s.duration);
    const double g = s.c[3][0];
    double em = std::exp(-g * tt), ep = std::exp(g * tt);
    for (int k = 0; k < 2; ++k) {
      p[k] = s.c[0][k] * em + s.c[1][k] * ep + s.c[2][k];
      v[k] = g * (s.c[1][k] * ep - s.c[0][k] * em);
      a[k] = g * g * (p[k] - s.c[2][k]);
    }
    return;
  }
  const double T = s.duration;
  if (T <= 0.0) {
    for (int k = 0; k < 2; ++k) p[k] = s.p1[k], v[k] = s.v1[k], a[k] = 0.0;
    return;
  }
  double u = clamp01(t / T), u2 = u * u, iT = 1.0 / T;
  for (int k = 0; k < 2; ++k) {
    p[k] = s.c[0][k] + u * s.c[1][k] + u2 * s.c[2][k] + u2 * u * s.c[3][k];
    v[k] = iT * s.c[1][k] + 2.0 * u * iT * s.c[2][k] + 3.0 * u2 * iT * s.c[3][k];
    a[k] = 2.0 * iT * iT * s.c[2][k] + 6.0 * u * iT * iT * s.c[3][k];
  }
}

// bipedlab.walking.swing.swing_foot
inline Vec3 swing_foot(double tau, const Vec2& from, const Vec2& to, double height, double lift) {
  tau = clamp01(tau);
  double s = clamp01((tau - lift) / (1.0 - 2.0 * lift));
  s = std::pow(s, 3.0) * (10 - 15 * s + 6 * std::pow(s, 2.0));
  double sn = std::sin(M_PI * tau);
  return Vec3(from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1]), height * (sn * sn));
}

// bipedlab.walking.equilibrium.foot_cop: CoP in the sole frame and the ground's normal force.
inline double foot_cop(const double* f, const double* tq, double sole_mass, double gravity, double fz_min, Vec2& cop) {
  double fz = -f[2] + sole_mass * gravity;
  double tx = -tq[0], ty = -tq[1];
  if (fz < fz_min)
    cop.setZero();
  else
    cop = Vec2(-ty / fz, tx / fz);
  return fz;
}

// The thesis walk's IK as the config describes it (WalkingController._ik): QpIk with unit task weights, no posture
// task and no bounds, the trunk task on the floating base.
inline QpIkConfig thesis_ik(const WalkConfig& c) {
  QpIkConfig ik;
  ik.q_index = c.q_index, ik.v_index = c.v_index;
  ik.foot_frames = {c.foot_frame[0], c.foot_frame[1]};
  const auto n = static_cast<Eigen::Index>(c.q_index.size());
  const double inf = std::numeric_limits<double>::infinity();
  ik.nominal = Vec::Zero(n), ik.lower = Vec::Constant(n, -inf), ik.upper = Vec::Constant(n, inf), ik.step_bound = Vec::Constant(n, inf);
  ik.com_weight = 1.0, ik.trunk_weight = 1.0, ik.posture_weight = 0.0, ik.damping = c.ik_damping, ik.momentum_weight = 0.0;
  return ik;
}

class WalkTick {
 public:
  // cfg: the law's constants; ik: the controller's IK (WalkingController.ik.config), on cfg.model.
  WalkTick(WalkConfig cfg, QpIkConfig ik) : cfg_(std::move(cfg)), model_(load_model(cfg_.model)), ik_(model_, std::move(ik)) {
    validate_config();
    grav_data_ = pinocchio::Data(*model_);
    est_data_ = pinocchio::Data(*model_);
    q_est_ = pinocchio::neutral(*model_);
    torque_ = Vec::Zero(cfg_.nu);
    jp_ = Vec::Zero(cfg_.pos_adr.size());
    jv_ = Vec::Zero(cfg_.vel_adr.size());
    q_des_ = Vec::Zero(12);
    leg_q_ = Vec::Zero(12);
    enc_ = Vec::Zero(12);
    feet_base_[0] = feet_base_[1] = pinocchio::SE3::Identity();
  }

  static std::shared_ptr<const pinocchio::Model> load_model(const std::string& text) {
    auto model = std::make_shared<pinocchio::Model>();
    model->loadFromString(text);
    return model;
  }

  // The config's own consistency and its indices into the Pinocchio model (the plant's: check_plant).
  void validate_config() const {
    const pinocchio::Model& m = *model_;
    auto fail = [](const std::string& what) { throw std::invalid_argument("walk tick config: " + what); };
    if (!indices_below(cfg_.q_index, m.nq) || !indices_below(cfg_.v_index, m.nv) || m.nv < 6) fail("q_index/v_index outside the leg model");
    for (int f : cfg_.foot_frame)
      if (f < 0 || f >= static_cast<int>(m.nframes)) fail("foot frame id");
    if (!indices_below(cfg_.gap_leg, 12) || cfg_.gap_enc.size() != cfg_.gap_leg.size() || cfg_.shank_enc.size() != cfg_.gap_leg.size()) fail("knee index maps");
    if (cfg_.other_ref.size() != cfg_.other.size() || cfg_.other_enc.size() != cfg_.other.size()) fail("other joints");
    if (m.njoints < 2) fail("the leg model has no free-flyer root");
    const QpIkConfig& ik = ik_.config();
    if (ik.q_index.size() < 12 || !std::equal(cfg_.q_index.begin(), cfg_.q_index.end(), ik.q_index.begin()) || ik.foot_frames[0] != cfg_.foot_frame[0] ||
        ik.foot_frames[1] != cfg_.foot_frame[1])
      fail("the IK's leg joints and soles are not the tick's");
    if (ik.damping != cfg_.ik_damping) fail("the IK's damping is not ik_damping");
  }

  // --- state handed over by Python ----------------------------------------------------
  void add_knee(const KneeParamsC& p) {
    if (knees_.size() >= cfg_.gap_leg.size()) throw std::invalid_argument("add_knee: one knee law per clutch knee");
    knees_.emplace_back(p);
  }
  void set_ik_q(const Vec& q) { ik_.set_q(q); }
  const Vec& ik_q() const { return ik_.q(); }
  double ik_residual() const { return ik_.residual(); }
  void set_segment(const SegmentC& s) { seg_ = s; }
  void set_feet(const Vec2& left, const Vec2& right) { feet_[0] = left, feet_[1] = right; }
  void set_knee_modes(int left, int right) { knee_mode_[0] = left, knee_mode_[1] = right; }
  void set_equilibrium(double zmp_err, int zmp_n, double correction) { zmp_err_ = zmp_err, zmp_n_ = zmp_n, correction_ = correction; }
  void set_estimate(const Vec3& pos, const Mat3& rot, bool valid) { est_pos_ = pos, est_rot_ = rot, est_valid_ = valid; }
  void set_done() { done_ = true; }
  // The next ticks' F/T noise, per_tick values per tick (force xyz left, right, then torque; only the
  // nonzero ones); when it is used up, run() stops with STOP_NOISE before the next sensor read.
  void set_noise(std::vector<double> noise, int per_tick) {
    const int expected = 6 * (cfg_.force_std != 0.0) + 6 * (cfg_.torque_std != 0.0);
    if (per_tick != expected || noise.size() % (per_tick ? per_tick : 1) != 0)
      throw std::invalid_argument("set_noise: per_tick must be " + std::to_string(expected) + " and divide the buffer");
    noise_ = std::move(noise), noise_per_tick_ = per_tick, noise_row_ = 0;
    noise_rows_ = per_tick ? static_cast<long>(noise_.size()) / per_tick : 0;
  }
  bool needs_noise() const { return (cfg_.force_std != 0.0 || cfg_.torque_std != 0.0) && noise_row_ >= noise_rows_; }
  void set_pushes(std::vector<std::array<double, 6>> pushes) { pushes_ = std::move(pushes), checked_ = nullptr; }  // t_s, duration, body, fx, fy, fz

  // --- what Python reads back -----------------------------------------------------------
  double zmp_err() const { return zmp_err_; }
  int zmp_n() const { return zmp_n_; }
  double correction() const { return correction_; }
  const Vec3& est_pos() const { return est_pos_; }
  const Mat3& est_rot() const { return est_rot_; }
  bool est_valid() const { return est_valid_; }
  const pinocchio::SE3& foot_in_base(int side) const { side_ok(side); return feet_base_[side]; }
  const Vec& torque() const { return torque_; }
  const Vec3& com_ref() const { return com_ref_; }
  const Vec2& zmp_ref() const { return zmp_ref_; }
  const Vec2& zmp() const { return zmp_; }
  const Vec2& cop(int side) const { side_ok(side); return cops_[side]; }
  double fz(int side) const { side_ok(side); return fzs_[side]; }
  const Vec2& foot(int side) const { side_ok(side); return feet_[side]; }
  int support() const { return seg_.support; }
  int phase() const { return seg_.phase; }
  int step_no() const { return seg_.step; }
  double energy() const { return energy_; }
  int steps() const { return steps_; }
  double tick_time() const { return t_; }
  int knee_phase(int side) const { return knees_.at(side_ok(side)).phase(); }
  static int side_ok(int side) {
    if (side != 0 && side != 1) throw std::out_of_range("side must be 0 (left) or 1 (right)");
    return side;
  }

  // Run ticks until one of RunStop; t_stop: finish the first tick at t >= t_stop - time_tol_s.
  // Returns (RunStop, ticks completed by this call).
  std::pair<int, long> run(const mjModel* m, mjData* d, double t_stop, long max_ticks) {
    for (long n = 0;;) {
      auto t0 = Clock::now();
      if (!resume_) {
        if (n == 0) check_plant(m);
        if (needs_noise()) return {STOP_NOISE, n};
        t_ = d->time;
        apply_pushes(m, d);
        read_sensors(d);
        if (advance_due()) {
          resume_ = true;
          prof_[PROF_SENSORS] += ns_since(t0);
          return {STOP_EVENT, n};
        }
      }
      resume_ = false;
      prof_[PROF_SENSORS] += ns_since(t0);
      t0 = Clock::now();
      control(t_);
      prof_[PROF_CONTROL_REST] += ns_since(t0);
      if (!torque_.allFinite()) return {STOP_NONFINITE, n};
      t0 = Clock::now();
      for (int i = 0; i < cfg_.nu; ++i) d->ctrl[i] = torque_[i];
      if (prev_phase_ == SINGLE && seg_.phase != SINGLE) ++steps_;
      prev_phase_ = seg_.phase;
      auto t1 = Clock::now();
      if (!guarded_step(m, d)) throw std::runtime_error(std::string("mj_step: ") + detail::step_error);
      prof_[PROF_MJ_STEP] += ns_since(t1);
      double p = 0.0;
      for (int i = 0; i < cfg_.nu; ++i) p += std::fabs(d->ctrl[i] * d->qvel[cfg_.dof[i]]);
      energy_ += p * m->opt.timestep;
      ++n;
      ++prof_ticks_;
      bool stop_time = t_ >= t_stop - cfg_.time_tol_s, fell = !stop_time && fallen(m, d);
      prof_[PROF_LOOP_REST] += ns_since(t0);  // mj_step included; profile_ns takes it out
      if (stop_time) return {STOP_TIME, n};
      if (fell) return {STOP_FALL, n};
      if (done_) return {STOP_DONE, n};
      if (n >= max_ticks) return {STOP_TICKS, n};
    }
  }

  // Mean ns per tick of each ProfilePart (the parts inside the control law are not in its rest).
  std::vector<std::pair<std::string, double>> profile_ns() const {
    std::vector<std::pair<std::string, double>> out;
    double ticks = prof_ticks_ > 0 ? static_cast<double>(prof_ticks_) : 1.0;
    double inner = prof_[PROF_IK] + prof_[PROF_ESTIMATE] + prof_[PROF_GRAVITY] + prof_[PROF_KNEES];
    for (int k = 0; k < PROF_PARTS; ++k) {
      double v = prof_[k];
      if (k == PROF_CONTROL_REST) v -= inner;
      if (k == PROF_LOOP_REST) v -= prof_[PROF_MJ_STEP];
      out.emplace_back(kProfileNames[k], v / ticks);
    }
    return out;
  }

  // The plant's sizes against every index of the config (once per plant): no read or write out of bounds.
  void check_plant(const mjModel* m) {
    if (m == checked_) return;
    auto fail = [](const std::string& what) { throw std::invalid_argument("the compiled walking tick does not fit this plant: " + what); };
    const int ns = m->nsensordata, nj = static_cast<int>(cfg_.pos_adr.size());
    if (cfg_.nu != m->nu) fail("nu");
    if (!indices_below(cfg_.pos_adr, ns) || !indices_below(cfg_.vel_adr, ns) || cfg_.vel_adr.size() != cfg_.pos_adr.size()) fail("joint sensor addresses");
    for (int k = 0; k < 6; ++k)
      if (cfg_.force_adr[k] < 0 || cfg_.force_adr[k] >= ns || cfg_.torque_adr[k] < 0 || cfg_.torque_adr[k] >= ns) fail("F/T sensor addresses");
    if (!indices_below(cfg_.enc, nj) || !indices_below(cfg_.gap_enc, nj) || !indices_below(cfg_.other_enc, nj) || !indices_below(cfg_.shank_enc, nj)) fail("encoder indices");
    if (!indices_below(cfg_.act_leg, m->nu) || !indices_below(cfg_.other, m->nu) || !indices_below(cfg_.dof, m->nv)) fail("actuator indices");
    if (cfg_.torso < 0 || cfg_.torso >= m->nbody) fail("torso body");
    if (knees_.size() != cfg_.gap_leg.size()) fail("one knee law per clutch knee (add_knee)");
    for (const auto& p : pushes_)
      if (p[2] < 0 || p[2] >= m->nbody) fail("push body");
    checked_ = m;
  }

  // The trunk fall check of run_walk (tilt, height, non-finite state).
  bool fallen(const mjModel* m, const mjData* d) const {
    double s = 0.0;
    for (int i = 0; i < m->nq; ++i) s += d->qpos[i];
    return d->xmat[9 * cfg_.torso + 8] < cfg_.cos_fall || d->xpos[3 * cfg_.torso + 2] < cfg_.z_fall || !std::isfinite(s) || diverged(d);
  }

  // MuJoCo's own divergence warnings: it then resets the state to the model's reference (no NaN is left).
  static bool diverged(const mjData* d) {
    return d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 || d->warning[mjWARN_BADQPOS].number > 0;
  }

 private:
  void apply_pushes(const mjModel* m, mjData* d) {
    if (pushes_.empty()) return;
    for (int i = 0; i < 6 * m->nbody; ++i) d->xfrc_applied[i] = 0.0;
    for (const auto& p : pushes_)
      if (p[0] <= d->time && d->time < p[0] + p[1])
        for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * static_cast<int>(p[2]) + k] += p[3 + k];
  }

  // SensorReader.read (noise rows drawn in Python in the same order) and the feet's CoPs.
  void read_sensors(const mjData* d) {
    const double* sd = d->sensordata;
    for (size_t i = 0; i < cfg_.pos_adr.size(); ++i) jp_[i] = sd[cfg_.pos_adr[i]];
    for (size_t i = 0; i < cfg_.vel_adr.size(); ++i) jv_[i] = sd[cfg_.vel_adr[i]];
    if (cfg_.encoder_counts) {
      double res = 2 * M_PI / cfg_.encoder_counts;
      for (int i = 0; i < jp_.size(); ++i) jp_[i] = std::nearbyint(jp_[i] / res) * res;  // np.round: half to even
    }
    double f[6], tq[6];
    for (int k = 0; k < 6; ++k) f[k] = sd[cfg_.force_adr[k]], tq[k] = sd[cfg_.torque_adr[k]];
    if (noise_per_tick_) {
      const double* row = noise_.data() + static_cast<size_t>(noise_row_++) * noise_per_tick_;  // run() refills before the end
      int j = 0;
      if (cfg_.force_std) for (int k = 0; k < 6; ++k) f[k] = f[k] + row[j++];
      if (cfg_.torque_std) for (int k = 0; k < 6; ++k) tq[k] = tq[k] + row[j++];
    }
    fzs_[0] = foot_cop(f, tq, cfg_.sole_mass, cfg_.gravity, cfg_.cop_fz_min, cops_[0]);
    fzs_[1] = foot_cop(f + 3, tq + 3, cfg_.sole_mass, cfg_.gravity, cfg_.cop_fz_min, cops_[1]);
  }

  // The planner's segment-change condition (WalkingController._advance): would it change the segment now?
  bool advance_due() const {
    const SegmentC& s = seg_;
    if (s.phase == SINGLE) {
      int sw = s.support == 0 ? 1 : 0;
      double tau = (t_ - s.t0) / s.duration;
      return (tau >= cfg_.impact_phase && fzs_[sw] > cfg_.impact_fz) || t_ >= s.t_end() + cfg_.late_landing_s;
    }
    return !(t_ < s.t_end());
  }

  // WalkingController.step after _advance.
  void control(double t) {
    const SegmentC& s = seg_;
    double p[2], v[2], a[2];
    com_at(s, t - s.t0, p, v, a);
    Vec3 targets[2] = {Vec3(feet_[0][0], feet_[0][1], 0.0), Vec3(feet_[1][0], feet_[1][1], 0.0)};
    if (s.phase == SINGLE) {
      double tau = (t - s.t0) / s.duration;
      int sw = s.support == 1 ? 0 : 1;
      Vec2 end = s.swing_to;
      end[0] += correction_;
      targets[sw] = swing_foot(tau, s.swing_from, end, cfg_.step_height, cfg_.swing_lift);
      if (tau > 1.0) targets[sw][2] = -std::min(cfg_.lowering_speed_m_s * (t - s.t_end()), cfg_.lowering_depth_m);
    }
    com_ref_ = Vec3(p[0], p[1], cfg_.com_height);
    if (s.phase == SINGLE && cfg_.kappa != 0.0) {
      long k = static_cast<long>((t - s.t0) * cfg_.offset_rate_hz);  // int() truncates toward zero
      if (k >= 0 && k < static_cast<long>(s.delta.size())) com_ref_[0] += s.delta[k];
    }
    auto t0 = Clock::now();
    ik_solve(targets[0], targets[1], com_ref_);
    prof_[PROF_IK] += ns_since(t0);
    // posture estimation (no IMU): flat support foot + encoders
    int support = s.support >= 0 ? s.support : (fzs_[0] >= fzs_[1] ? 0 : 1);
    const Vec2& c = cops_[support];
    bool flat = fzs_[support] >= cfg_.flat_fz_min && std::fabs(c[0]) <= cfg_.flat_cop_fraction * cfg_.half_x && std::fabs(c[1]) <= cfg_.flat_cop_fraction * cfg_.half_y;
    for (int i = 0; i < 12; ++i) leg_q_[i] = jp_[cfg_.enc[i]];
    enc_ = leg_q_;
    for (size_t k = 0; k < cfg_.gap_leg.size(); ++k) leg_q_[cfg_.gap_leg[k]] += jp_[cfg_.gap_enc[k]];
    t0 = Clock::now();
    estimate(support, flat);
    prof_[PROF_ESTIMATE] += ns_since(t0);
    zmp_ = zmp_of();
    const double g2 = cfg_.gam * cfg_.gam;
    zmp_ref_ = Vec2(p[0] - a[0] / g2, p[1] - a[1] / g2);
    if (s.phase == SINGLE) equilibrium(t);
    torques(t);
  }

  // One step of the walk's IK (WalkingController._tasks: both soles flat at their targets with unit weights, the CoM,
  // an upright trunk), the joint targets from its solution.
  void ik_solve(const Vec3& lf, const Vec3& rf, const Vec3& com) {
    IkTargets t;
    t.foot_pos = {lf, rf};
    t.foot_weight = {1.0, 1.0};
    t.com = com;
    const int status = ik_.solve(t, 1);
    if (status != QP_OPTIMAL) throw std::runtime_error("whole-body IK: the QP has no solution (QpStatus " + std::to_string(status) + ")");
    const Vec& q = ik_.q();
    for (int i = 0; i < 12; ++i) q_des_[i] = q[cfg_.q_index[i]];
  }

  // PostureEstimator.update
  void estimate(int support, bool flat) {
    for (int i = 0; i < 12; ++i) q_est_[cfg_.q_index[i]] = leg_q_[i];
    pinocchio::forwardKinematics(*model_, est_data_, q_est_);
    for (int side = 0; side < 2; ++side) feet_base_[side] = pinocchio::updateFramePlacement(*model_, est_data_, cfg_.foot_frame[side]);
    if (!flat) {
      est_valid_ = false;
      return;
    }
    const pinocchio::SE3& sole = feet_base_[support];
    est_rot_ = sole.rotation().transpose();
    est_pos_ = Vec3(feet_[support][0], feet_[support][1], 0.0) - est_rot_ * sole.translation();
    est_valid_ = true;
  }

  // equilibrium.zmp
  Vec2 zmp_of() const {
    double x = 0.0, y = 0.0, w_sum = 0.0;
    for (int side = 0; side < 2; ++side) {
      double fz = fzs_[side];
      double w = fz < 0.0 ? 0.0 : fz;
      x += w * (feet_[side][0] + cops_[side][0]);
      y += w * (feet_[side][1] + cops_[side][1]);
      w_sum += w;
    }
    if (!(w_sum > cfg_.zmp_min_load)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    return Vec2(x / w_sum, y / w_sum);
  }

  // WalkingController._equilibrium: running mean of the ZMP error, landing correction (5.22).
  void equilibrium(double t) {
    const SegmentC& s = seg_;
    double tau = (t - s.t0) / s.duration;
    if (std::isfinite(zmp_[0]) && std::isfinite(zmp_[1]) && tau < cfg_.correction_at) {
      double err = zmp_[0] - feet_[s.support][0];
      zmp_n_ += 1;
      zmp_err_ += (err - zmp_err_) / zmp_n_;
      if (tau > cfg_.correction_from) correction_ = 0.0 + std::min(std::max(cfg_.zmp_gain * zmp_err_, -cfg_.zmp_correction_max), cfg_.zmp_correction_max);
    }
  }

  // WalkingController._torques (clutch knees) with _gravity.
  void torques(double t) {
    auto t0 = Clock::now();
    Vec ff = cfg_.gravity_ff ? gravity() : Vec(Vec::Zero(12));
    prof_[PROF_GRAVITY] += ns_since(t0);
    Vec leg_tau(12);
    for (int i = 0; i < 12; ++i) {
      double leg_v = jv_[cfg_.enc[i]];
      leg_tau[i] = cfg_.kp_leg * (q_des_[i] - leg_q_[i]) - cfg_.kd_leg * leg_v + ff[i];
    }
    t0 = Clock::now();
    for (size_t side = 0; side < knees_.size(); ++side) {  // one law per clutch knee (check_plant)
      int i = cfg_.gap_leg[side];
      double drive_v = jv_[cfg_.enc[i]];
      double shank_v = drive_v + jv_[cfg_.shank_enc[side]];
      double tau = knees_[side].step(t, enc_[i], drive_v, leg_q_[i], shank_v, knee_mode_[side], q_des_[i], 0.0);
      if (knees_[side].phase() == kPhaseContact) tau += ff[i];
      leg_tau[i] = tau;
    }
    prof_[PROF_KNEES] += ns_since(t0);
    torque_.setZero();
    for (int i = 0; i < 12; ++i) torque_[cfg_.act_leg[i]] = leg_tau[i];
    for (size_t k = 0; k < cfg_.other.size(); ++k) {
      double qo = jp_[cfg_.other_enc[k]], vo = jv_[cfg_.other_enc[k]];
      torque_[cfg_.other[k]] = cfg_.kp_other * (cfg_.other_ref[k] - qo) - cfg_.kd_other * vo;
    }
    for (int i = 0; i < cfg_.nu; ++i) torque_[i] = std::min(std::max(torque_[i], -cfg_.effort[i]), cfg_.effort[i]);
  }

  // WalkingController._gravity: static torques at the IK solution, weight shared by the feet (the feet's
  // Jacobians: the IK step's, at its linearization point).
  Vec gravity() {
    const Vec& gq = pinocchio::computeGeneralizedGravity(*model_, grav_data_, ik_.q());
    const MatX& J = ik_.jacobian();
    double wl;
    if (seg_.support == 0)
      wl = 1.0;
    else if (seg_.support == 1)
      wl = 0.0;
    else {
      double yl = feet_[0][1], yr = feet_[1][1];
      wl = std::min(std::max((zmp_ref_[1] - yr) / (yl - yr), 0.0), 1.0);
    }
    Eigen::Matrix<double, 12, 1> w;
    w.head<6>().setConstant(std::max(wl, cfg_.min_foot_share));
    w.tail<6>().setConstant(std::max(1 - wl, cfg_.min_foot_share));
    Eigen::Matrix<double, 12, 6> A = J.topRows(12).leftCols(6);  // = A^T of the Python code
    Eigen::Matrix<double, 6, 6> M = A.transpose() * w.asDiagonal() * A;
    Eigen::Matrix<double, 6, 1> x = M.llt().solve(gq.head<6>());
    Eigen::Matrix<double, 12, 1> lam = w.cwiseProduct(A * x);
    Vec out(12);
    for (int i = 0; i < 12; ++i) out[i] = gq[cfg_.v_index[i]] - J.topRows(12).col(cfg_.v_index[i]).dot(lam);
    return out;
  }

  WalkConfig cfg_;
  std::shared_ptr<const pinocchio::Model> model_;
  QpIk ik_;
  pinocchio::Data grav_data_, est_data_;
  Vec q_est_, torque_, jp_, jv_, q_des_, leg_q_, enc_;
  SegmentC seg_;
  Vec2 feet_[2] = {Vec2::Zero(), Vec2::Zero()};
  Vec2 cops_[2] = {Vec2::Zero(), Vec2::Zero()};
  double fzs_[2] = {0, 0};
  int knee_mode_[2] = {kKneeExtension, kKneeExtension};
  std::vector<KneeLaw> knees_;
  double zmp_err_ = 0, correction_ = 0;
  int zmp_n_ = 0;
  Vec3 est_pos_ = Vec3::Zero(), com_ref_ = Vec3::Zero();
  Mat3 est_rot_ = Mat3::Identity();
  bool est_valid_ = false;
  pinocchio::SE3 feet_base_[2];
  Vec2 zmp_ = Vec2::Zero(), zmp_ref_ = Vec2::Zero();
  bool done_ = false, resume_ = false;
  double t_ = 0, energy_ = 0;
  int steps_ = 0, prev_phase_ = STAND;
  std::vector<double> noise_;
  int noise_per_tick_ = 0;
  long noise_row_ = 0, noise_rows_ = 0;
  const mjModel* checked_ = nullptr;
  std::vector<std::array<double, 6>> pushes_;
  double prof_[PROF_PARTS] = {};
  long prof_ticks_ = 0;
};

}  // namespace bipedlab
