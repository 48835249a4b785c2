// Python binding of InverseDynamics (wbc.hpp); used by bipedlab.walking.wbc.InverseDynamicsQp.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "record_field.hpp"
#include "wbc.hpp"

namespace py = pybind11;
using namespace bipedlab;

namespace {

// A field of a record (bipedlab.walking.wbc.WbcSetup / WbcGains / WbcTargets), by the C++ field's name.
template <class T>
T field(const py::handle& record, const char* key) { return record_field<T>(record, key, "inverse dynamics"); }

WbcConfig config_from(const py::handle& setup) {
  WbcConfig c;
  c.model = field<std::string>(setup, "model");
  c.q_index = field<std::vector<int>>(setup, "q_index");
  c.v_index = field<std::vector<int>>(setup, "v_index");
  c.n_leg = field<int>(setup, "n_leg");
  c.foot_frames = field<std::array<int, 2>>(setup, "foot_frames");
  c.trunk_frame = field<int>(setup, "trunk_frame");
  c.half_left = field<std::array<double, 2>>(setup, "half_left");
  c.half_right = field<std::array<double, 2>>(setup, "half_right");
  c.tau_max = field<std::vector<double>>(setup, "tau_max");
  c.v_max = field<std::vector<double>>(setup, "v_max");
  c.stall = field<std::vector<double>>(setup, "stall");
  c.w0 = field<std::vector<double>>(setup, "w0");
  c.dt = field<double>(setup, "dt");
  const py::object g = setup.attr("gains");
#define BIPEDLAB_GAIN(name) c.name = field<double>(g, #name)
  BIPEDLAB_GAIN(com_kp); BIPEDLAB_GAIN(com_kd); BIPEDLAB_GAIN(trunk_kp); BIPEDLAB_GAIN(trunk_kd);
  BIPEDLAB_GAIN(swing_kp); BIPEDLAB_GAIN(swing_kd); BIPEDLAB_GAIN(posture_kp); BIPEDLAB_GAIN(posture_kd);
  BIPEDLAB_GAIN(momentum_kd); BIPEDLAB_GAIN(contact_kd); BIPEDLAB_GAIN(w_com); BIPEDLAB_GAIN(w_trunk);
  BIPEDLAB_GAIN(w_swing); BIPEDLAB_GAIN(w_posture); BIPEDLAB_GAIN(w_posture_free); BIPEDLAB_GAIN(w_momentum);
  BIPEDLAB_GAIN(w_momentum_z); BIPEDLAB_GAIN(w_force); BIPEDLAB_GAIN(w_torque); BIPEDLAB_GAIN(damping);
  BIPEDLAB_GAIN(mu); BIPEDLAB_GAIN(torsion_m); BIPEDLAB_GAIN(cop_fraction); BIPEDLAB_GAIN(min_normal_n_per_kg);
#undef BIPEDLAB_GAIN
  c.com_xy_hard = field<bool>(g, "com_xy_hard");
  c.wrench_cone = field<bool>(g, "wrench_cone");
  return c;
}

WbcInput input_from(const py::handle& t) {
  WbcInput in;
  in.contacts = field<std::array<bool, 2>>(t, "contacts");
  in.com_acc = field<Eigen::Vector3d>(t, "com_acc");
  in.com_z = field<double>(t, "com_z");
  in.trunk_rot = field<Eigen::Matrix3d>(t, "trunk_rot");
  const py::tuple swing = t.attr("swing");
  if (swing.size() != 2) throw py::value_error("WbcTargets.swing must have one entry per side");
  for (int s = 0; s < 2; ++s) {
    const py::handle sw = swing[s];
    if (sw.is_none()) continue;
    in.swing[s].active = true;
    in.swing[s].pos = field<Eigen::Vector3d>(sw, "pos");
    in.swing[s].vel = field<Eigen::Vector3d>(sw, "vel");
    in.swing[s].acc = field<Eigen::Vector3d>(sw, "acc");
    in.swing[s].rot = field<Eigen::Matrix3d>(sw, "rot");
  }
  in.posture_q = field<Eigen::VectorXd>(t, "posture_q");
  in.posture_v = field<Eigen::VectorXd>(t, "posture_v");
  return in;
}

}  // namespace

void bind_wbc(py::module_& m) {
  py::register_exception<WbcInfeasible>(m, "WbcInfeasible");
  py::class_<InverseDynamics>(m, "InverseDynamics", "The compiled whole-body inverse dynamics QP (see bipedlab.walking.wbc)")
      .def(py::init([](const py::handle& setup) { return new InverseDynamics(config_from(setup)); }), py::arg("setup"), "From a WbcSetup record")
      .def(
          "solve",
          [](InverseDynamics& w, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const py::handle& targets) {
            const WbcInput in = input_from(targets);
            WbcOutput o;
            {
              py::gil_scoped_release release;
              o = w.solve(q, v, in);
            }
            return py::make_tuple(o.tau, o.a, Eigen::VectorXd(o.a_base), Eigen::MatrixXd(o.wrenches), o.status, o.relaxed, Eigen::VectorXd(o.com_acc),
                                  py::make_tuple(o.cop_at_edge[0], o.cop_at_edge[1]), o.speed_dropped);
          },
          py::arg("q"), py::arg("v"), py::arg("targets"),
          "(tau, a, a_base, wrenches, status, relaxed, com_acc, cop_at_edge, speed_dropped) for a WbcTargets record at the state (q, v)")
      .def_property_readonly("hard_dropped", &InverseDynamics::hard_dropped)
      .def_property_readonly("last_assembly_ns", &InverseDynamics::last_assembly_ns, "wall time of the last solve's model terms and QP assembly [ns]")
      .def_property_readonly("last_qp_ns", &InverseDynamics::last_qp_ns, "wall time of the last solve's QP solves [ns]")
      .def_property_readonly("mass", &InverseDynamics::mass)
      .def_property_readonly("nv", &InverseDynamics::nv);
}
