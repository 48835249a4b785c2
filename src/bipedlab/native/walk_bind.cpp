// Python binding of WalkTick (walk_tick.hpp); used by bipedlab.native.walk.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "walk_tick.hpp"

namespace py = pybind11;
using namespace bipedlab;

namespace {

template <class T>
T get(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw py::key_error(std::string("walk tick config lacks ") + key);
  return d[key].cast<T>();
}

WalkConfig config_from(const py::dict& d) {
  WalkConfig c;
  c.pos_adr = get<std::vector<int>>(d, "pos_adr");
  c.vel_adr = get<std::vector<int>>(d, "vel_adr");
  c.force_adr = get<std::array<int, 6>>(d, "force_adr");
  c.torque_adr = get<std::array<int, 6>>(d, "torque_adr");
  c.encoder_counts = get<int>(d, "encoder_counts");
  c.force_std = get<double>(d, "force_std");
  c.torque_std = get<double>(d, "torque_std");
  c.enc = get<std::vector<int>>(d, "enc");
  c.gap_leg = get<std::vector<int>>(d, "gap_leg");
  c.gap_enc = get<std::vector<int>>(d, "gap_enc");
  c.act_leg = get<std::vector<int>>(d, "act_leg");
  c.other = get<std::vector<int>>(d, "other");
  c.other_enc = get<std::vector<int>>(d, "other_enc");
  c.other_ref = get<std::vector<double>>(d, "other_ref");
  c.effort = get<std::vector<double>>(d, "effort");
  c.shank_enc = get<std::vector<int>>(d, "shank_enc");
  c.nu = get<int>(d, "nu");
  c.kp_leg = get<double>(d, "kp_leg");
  c.kd_leg = get<double>(d, "kd_leg");
  c.kp_other = get<double>(d, "kp_other");
  c.kd_other = get<double>(d, "kd_other");
  c.impact_fz = get<double>(d, "impact_fz");
  c.correction_at = get<double>(d, "correction_at");
  c.gravity_ff = get<bool>(d, "gravity_ff");
  c.com_height = get<double>(d, "com_height");
  c.step_height = get<double>(d, "step_height");
  c.swing_lift = get<double>(d, "swing_lift");
  c.zmp_gain = get<double>(d, "zmp_gain");
  c.zmp_correction_max = get<double>(d, "zmp_correction_max");
  c.gam = get<double>(d, "gam");
  c.half_x = get<double>(d, "half_x");
  c.half_y = get<double>(d, "half_y");
  c.sole_mass = get<double>(d, "sole_mass");
  c.fz_min = get<double>(d, "fz_min");
  c.cop_fraction = get<double>(d, "cop_fraction");
  c.kappa = get<double>(d, "kappa");
  c.model = get<std::string>(d, "model");
  c.q_index = get<std::vector<int>>(d, "q_index");
  c.v_index = get<std::vector<int>>(d, "v_index");
  auto ff = get<std::array<int, 2>>(d, "foot_frames");
  c.foot_frame[0] = ff[0], c.foot_frame[1] = ff[1];
  c.damping = get<double>(d, "damping");
  c.dof = get<std::vector<int>>(d, "dof");
  c.torso = get<int>(d, "torso");
  c.z_fall = get<double>(d, "z_fall");
  c.cos_fall = get<double>(d, "cos_fall");
  if (c.enc.size() != 12 || c.act_leg.size() != 12 || c.q_index.size() != 12 || c.v_index.size() != 12)
    throw py::value_error("the compiled walking tick is for bipeds with 12 leg joints");
  if (static_cast<int>(c.effort.size()) != c.nu || static_cast<int>(c.dof.size()) != c.nu) throw py::value_error("walk tick config: effort/dof must have nu entries");
  return c;
}

SegmentC segment_from(const py::dict& d) {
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

}  // namespace

KneeParamsC knee_params_from(const py::handle& params);  // knee_bind.cpp

void bind_walk_tick(py::module_& m) {
  py::class_<WalkTick>(m, "WalkTick", "The compiled 1 kHz walking tick (see bipedlab.native.walk)")
      .def(py::init([](const py::dict& cfg) { return new WalkTick(config_from(cfg)); }))
      .def("add_knee", [](WalkTick& w, const py::handle& p) { w.add_knee(knee_params_from(p)); })
      .def("set_ik_q", &WalkTick::set_ik_q)
      .def_property_readonly("ik_q", &WalkTick::ik_q)
      .def_property_readonly("ik_residual", &WalkTick::ik_residual)
      .def("set_segment", [](WalkTick& w, const py::dict& s) { w.set_segment(segment_from(s)); })
      .def("set_feet", &WalkTick::set_feet)
      .def("set_knee_modes", &WalkTick::set_knee_modes)
      .def("set_equilibrium", &WalkTick::set_equilibrium)
      .def("set_estimate", &WalkTick::set_estimate)
      .def("set_done", &WalkTick::set_done)
      .def("set_noise", [](WalkTick& w, py::array_t<double, py::array::c_style | py::array::forcecast> noise, int per_tick) {
        w.set_noise(std::vector<double>(noise.data(), noise.data() + noise.size()), per_tick);
      })
      .def("set_pushes", &WalkTick::set_pushes)
      .def_property_readonly("zmp_err", &WalkTick::zmp_err)
      .def_property_readonly("zmp_n", &WalkTick::zmp_n)
      .def_property_readonly("correction", &WalkTick::correction)
      .def_property_readonly("est_pos", &WalkTick::est_pos)
      .def_property_readonly("est_rot", &WalkTick::est_rot)
      .def_property_readonly("est_valid", &WalkTick::est_valid)
      .def("foot_in_base", [](const WalkTick& w, int side) {
        const auto& M = w.foot_in_base(side);
        return py::make_tuple(Mat3(M.rotation()), Vec3(M.translation()));
      })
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
  m.attr("KNEE_MODE_EXTENSION") = static_cast<int>(kKneeExtension);
  m.attr("KNEE_MODE_FLEXION") = static_cast<int>(kKneeFlexion);
  m.attr("STOP_EVENT") = static_cast<int>(STOP_EVENT);
  m.attr("STOP_TIME") = static_cast<int>(STOP_TIME);
  m.attr("STOP_FALL") = static_cast<int>(STOP_FALL);
  m.attr("STOP_DONE") = static_cast<int>(STOP_DONE);
  m.attr("STOP_TICKS") = static_cast<int>(STOP_TICKS);
  m.attr("STOP_NOISE") = static_cast<int>(STOP_NOISE);
}
