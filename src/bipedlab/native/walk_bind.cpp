// Python binding of WalkTick (walk_tick.hpp); used by bipedlab.native.walk.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "record_field.hpp"
#include "walk_tick.hpp"

namespace py = pybind11;
using namespace bipedlab;

namespace {

// A field of a record (bipedlab.walking.tick_records), by the C++ field's name.
template <class T>
T get(const py::handle& record, const char* key) { return record_field<T>(record, key, "walk tick"); }

WalkConfig config_from(const py::handle& law, const py::handle& loop) {
  WalkConfig c;
  c.pos_adr = get<std::vector<int>>(loop, "pos_adr");
  c.vel_adr = get<std::vector<int>>(loop, "vel_adr");
  c.force_adr = get<std::array<int, 6>>(loop, "force_adr");
  c.torque_adr = get<std::array<int, 6>>(loop, "torque_adr");
  c.encoder_counts = get<int>(loop, "encoder_counts");
  c.force_std = get<double>(loop, "force_std");
  c.torque_std = get<double>(loop, "torque_std");
  c.dof = get<std::vector<int>>(loop, "dof");
  c.torso = get<int>(loop, "torso");
  c.z_fall = get<double>(loop, "z_fall");
  c.cos_fall = get<double>(loop, "cos_fall");
  c.time_tol_s = get<double>(loop, "time_tol_s");
  c.enc = get<std::vector<int>>(law, "enc");
  c.gap_leg = get<std::vector<int>>(law, "gap_leg");
  c.gap_enc = get<std::vector<int>>(law, "gap_enc");
  c.act_leg = get<std::vector<int>>(law, "act_leg");
  c.other = get<std::vector<int>>(law, "other");
  c.other_enc = get<std::vector<int>>(law, "other_enc");
  c.other_ref = get<std::vector<double>>(law, "other_ref");
  c.effort = get<std::vector<double>>(law, "effort");
  c.shank_enc = get<std::vector<int>>(law, "shank_enc");
  c.nu = get<int>(law, "nu");
  c.kp_leg = get<double>(law, "kp_leg");
  c.kd_leg = get<double>(law, "kd_leg");
  c.kp_other = get<double>(law, "kp_other");
  c.kd_other = get<double>(law, "kd_other");
  c.gravity_ff = get<bool>(law, "gravity_ff");
  c.impact_fz = get<double>(law, "impact_fz");
  c.impact_phase = get<double>(law, "impact_phase");
  c.late_landing_s = get<double>(law, "late_landing_s");
  c.lowering_speed_m_s = get<double>(law, "lowering_speed_m_s");
  c.lowering_depth_m = get<double>(law, "lowering_depth_m");
  c.correction_from = get<double>(law, "correction_from");
  c.correction_at = get<double>(law, "correction_at");
  c.com_height = get<double>(law, "com_height");
  c.step_height = get<double>(law, "step_height");
  c.swing_lift = get<double>(law, "swing_lift");
  c.zmp_gain = get<double>(law, "zmp_gain");
  c.zmp_correction_max = get<double>(law, "zmp_correction_max");
  c.gam = get<double>(law, "gam");
  c.kappa = get<double>(law, "kappa");
  c.offset_rate_hz = get<double>(law, "offset_rate_hz");
  c.half_x = get<double>(law, "half_x");
  c.half_y = get<double>(law, "half_y");
  c.sole_mass = get<double>(law, "sole_mass");
  c.gravity = get<double>(law, "gravity");
  c.cop_fz_min = get<double>(law, "cop_fz_min");
  c.zmp_min_load = get<double>(law, "zmp_min_load");
  c.flat_fz_min = get<double>(law, "flat_fz_min");
  c.flat_cop_fraction = get<double>(law, "flat_cop_fraction");
  c.min_foot_share = get<double>(law, "min_foot_share");
  c.model = get<std::string>(law, "model");
  c.q_index = get<std::vector<int>>(law, "q_index");
  c.v_index = get<std::vector<int>>(law, "v_index");
  auto ff = get<std::array<int, 2>>(law, "foot_frames");
  c.foot_frame[0] = ff[0], c.foot_frame[1] = ff[1];
  c.ik_damping = get<double>(law, "ik_damping");
  if (c.enc.size() != 12 || c.act_leg.size() != 12 || c.q_index.size() != 12 || c.v_index.size() != 12)
    throw py::value_error("the compiled walking tick is for bipeds with 12 leg joints");
  if (static_cast<int>(c.effort.size()) != c.nu || static_cast<int>(c.dof.size()) != c.nu) throw py::value_error("walk tick config: effort/dof must have nu entries");
  return c;
}

SegmentC segment_from(const py::handle& d) {
  SegmentC s;
  s.phase = get<int>(d, "phase");
  s.t0 = get<double>(d, "t0");
  s.duration = get<double>(d, "duration");
  s.support = get<int>(d, "support");
  s.step = get<int>(d, "step");
  s.lipm = get<bool>(d, "lipm");
  auto c = get<std::vector<std::array<double, 2>>>(d, "c");
  if (c.size() != 4) throw py::value_error("segment: c must have 4 rows");
  for (int i = 0; i < 4; ++i) s.c[i][0] = c[i][0], s.c[i][1] = c[i][1];
  auto p1 = get<std::array<double, 2>>(d, "p1");
  auto v1 = get<std::array<double, 2>>(d, "v1");
  s.p1[0] = p1[0], s.p1[1] = p1[1], s.v1[0] = v1[0], s.v1[1] = v1[1];
  s.swing_from = get<Vec2>(d, "swing_from");
  s.swing_to = get<Vec2>(d, "swing_to");
  s.delta = get<std::vector<double>>(d, "delta");
  return s;
}

// TickPlan -> the tick's planner state.
void set_plan(WalkTick& w, const py::handle& plan) {
  w.set_segment(segment_from(plan.attr("segment")));
  w.set_feet(get<Vec2>(plan, "feet_left"), get<Vec2>(plan, "feet_right"));
  auto modes = get<std::array<int, 2>>(plan, "knee_modes");
  w.set_knee_modes(modes[0] > 0 ? kKneeExtension : kKneeFlexion, modes[1] > 0 ? kKneeExtension : kKneeFlexion);
  w.set_equilibrium(get<double>(plan, "zmp_err"), get<int>(plan, "zmp_n"), get<double>(plan, "correction"));
  if (get<bool>(plan, "done")) w.set_done();
}

// The tick's state for the planner, as a TickState.
py::object state_of(const WalkTick& w) {
  auto feet = py::make_tuple(py::make_tuple(Mat3(w.foot_in_base(0).rotation()), Vec3(w.foot_in_base(0).translation())),
                             py::make_tuple(Mat3(w.foot_in_base(1).rotation()), Vec3(w.foot_in_base(1).translation())));
  return py::module_::import("bipedlab.walking.tick_records").attr("TickState")(
      py::arg("t") = w.tick_time(), py::arg("fz") = py::make_tuple(w.fz(0), w.fz(1)), py::arg("est_pos") = w.est_pos(),
      py::arg("est_rot") = w.est_rot(), py::arg("est_valid") = w.est_valid(), py::arg("feet_base") = feet,
      py::arg("zmp_err") = w.zmp_err(), py::arg("zmp_n") = w.zmp_n(), py::arg("correction") = w.correction());
}

}  // namespace

KneeParamsC knee_params_from(const py::handle& params);  // knee_bind.cpp
QpIkConfig qp_ik_config_from(const py::handle& record);  // ik_bind.cpp

void bind_walk_tick(py::module_& m) {
  py::class_<WalkTick>(m, "WalkTick", "The compiled 1 kHz walking tick (see bipedlab.native.walk)")
      .def(py::init([](const py::handle& config, const py::handle& loop, const py::handle& ik) {
             WalkConfig c = config_from(config, loop);
             QpIkConfig k = ik.is_none() ? thesis_ik(c) : qp_ik_config_from(ik);
             return new WalkTick(std::move(c), std::move(k));
           }),
           py::arg("config"), py::arg("loop"), py::arg("ik") = py::none(),
           "From a TickConfig (the law's constants), a TickLoop (the plant's) and the controller's IK (its QpIkConfig; "
           "None: the one the TickConfig describes, WalkingController._ik's)")
      .def("add_knee", [](WalkTick& w, const py::handle& p) { w.add_knee(knee_params_from(p)); })
      .def("set_ik_q", &WalkTick::set_ik_q)
      .def_property_readonly("ik_q", &WalkTick::ik_q)
      .def_property_readonly("ik_residual", &WalkTick::ik_residual)
      .def("set_plan", &set_plan, py::arg("plan"), "The planner's TickPlan (segment, footprints, knee modes, equilibrium state)")
      .def("state", &state_of, "The tick's TickState for the planner")
      .def("set_estimate", &WalkTick::set_estimate)
      .def("set_noise", [](WalkTick& w, py::array_t<double, py::array::c_style | py::array::forcecast> noise, int per_tick) {
        w.set_noise(std::vector<double>(noise.data(), noise.data() + noise.size()), per_tick);
      })
      .def("set_pushes", &WalkTick::set_pushes)
      .def_property_readonly("est_pos", &WalkTick::est_pos)
      .def_property_readonly("est_rot", &WalkTick::est_rot)
      .def_property_readonly("est_valid", &WalkTick::est_valid)
      .def_property_readonly("torque", &WalkTick::torque)
      .def_property_readonly("com_ref", &WalkTick::com_ref)
      .def_property_readonly("zmp_ref", &WalkTick::zmp_ref)
      .def_property_readonly("zmp", &WalkTick::zmp)
      .def("cop", &WalkTick::cop)
      .def("fz", &WalkTick::fz)
      .def("foot", &WalkTick::foot)
      .def_property_readonly("support", &WalkTick::support)
      .def_property_readonly("phase", &WalkTick::phase)
      .def_property_readonly("step_no", &WalkTick::step_no)
      .def_property_readonly("energy", &WalkTick::energy)
      .def_property_readonly("steps", &WalkTick::steps)
      .def_property_readonly("tick_time", &WalkTick::tick_time)
      .def("knee_phase", &WalkTick::knee_phase)
      .def("profile_ns", &WalkTick::profile_ns, "mean ns per tick of each part of the tick so far (name, ns)")
      .def(
          "run",
          [](WalkTick& w, std::uintptr_t model, std::uintptr_t data, double t_stop, long max_ticks) {
            py::gil_scoped_release release;
            return w.run(reinterpret_cast<const mjModel*>(model), reinterpret_cast<mjData*>(data), t_stop, max_ticks);
          },
          py::arg("model_address"), py::arg("data_address"), py::arg("t_stop"), py::arg("max_ticks"));
  m.attr("STOP_EVENT") = static_cast<int>(STOP_EVENT);
  m.attr("STOP_TIME") = static_cast<int>(STOP_TIME);
  m.attr("STOP_FALL") = static_cast<int>(STOP_FALL);
  m.attr("STOP_DONE") = static_cast<int>(STOP_DONE);
  m.attr("STOP_TICKS") = static_cast<int>(STOP_TICKS);
  m.attr("STOP_NOISE") = static_cast<int>(STOP_NOISE);
  m.attr("STOP_NONFINITE") = static_cast<int>(STOP_NONFINITE);
}
