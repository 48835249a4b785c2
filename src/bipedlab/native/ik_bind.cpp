// Python binding of the compiled IK (qp_ik.hpp); driven by bipedlab.walking.qp_ik.
//
//     model = _tick.IkModel(legs.model.saveToString())
//     ik = _tick.QpIk(model, QpIkConfig(...))       # the record, read by attribute name
//     status = ik.solve(IkTasks(...), iterations)   # a QpStatus (1: solved, < 0: DAQP's failure flags)
//     ik.q; ik.joint_q; ik.residual; ik.set_limits(lower, upper, step_bound); ik.set_nominal(nominal)
//     status, dq = _tick.ik_step(J, e, damping, weights, lower, upper)
//
// qp_ik_config_from is the conversion for the walking tick's IK as well (walk_bind.cpp declares it).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <pinocchio/serialization.hpp>
#include <string>

#include "record_field.hpp"
#include "qp_ik.hpp"

namespace py = pybind11;
using namespace bipedlab;

namespace {

template <class T>
T field(const py::handle& record, const char* key) { return record_field<T>(record, key, "IK"); }

// The targets of an IkTasks (feet: two PoseTarget(pos, rot); com; trunk_rot; foot_weights).
IkTargets ik_targets_from(const py::handle& tasks) {
  IkTargets t;
  const py::tuple feet = field<py::tuple>(tasks, "feet");
  if (feet.size() != 2) throw py::value_error("IkTasks.feet must hold two pose targets (left, right)");
  for (int side = 0; side < 2; ++side) {
    t.foot_pos[side] = field<Vec3>(feet[side], "pos");
    t.foot_rot[side] = field<Mat3>(feet[side], "rot");
  }
  t.foot_weight = field<std::array<double, 2>>(tasks, "foot_weights");
  t.com = field<Vec3>(tasks, "com");
  t.trunk_rot = field<Mat3>(tasks, "trunk_rot");
  return t;
}

// A model for QpIk, shared by the IKs built on it.
struct IkModel {
  std::shared_ptr<const pinocchio::Model> model;
};

}  // namespace

/// A QpIkConfig from the Python record bipedlab.walking.qp_ik.QpIkConfig (fields read by name); also used by walk_bind.cpp.
QpIkConfig qp_ik_config_from(const py::handle& r) {
  QpIkConfig c;
  c.q_index = field<std::vector<int>>(r, "q_index");
  c.v_index = field<std::vector<int>>(r, "v_index");
  c.foot_frames = field<std::array<int, 2>>(r, "foot_frames");
  c.trunk_frame = field<int>(r, "trunk_frame");
  c.nominal = field<Vec>(r, "nominal");
  c.lower = field<Vec>(r, "lower");
  c.upper = field<Vec>(r, "upper");
  c.step_bound = field<Vec>(r, "step_bound");
  c.com_weight = field<double>(r, "com_weight");
  c.trunk_weight = field<double>(r, "trunk_weight");
  c.posture_weight = field<double>(r, "posture_weight");
  c.damping = field<double>(r, "damping");
  c.momentum_weight = field<double>(r, "momentum_weight");
  return c;
}

void bind_qp_ik(py::module_& m) {
  py::class_<IkModel>(m, "IkModel", "A Pinocchio model for the compiled IK, from pinocchio.Model.saveToString()")
      .def(py::init([](const std::string& text) {
             auto model = std::make_shared<pinocchio::Model>();
             model->loadFromString(text);
             return IkModel{std::move(model)};
           }),
           py::arg("model"))
      .def_property_readonly("nq", [](const IkModel& k) { return k.model->nq; })
      .def_property_readonly("nv", [](const IkModel& k) { return k.model->nv; });
  py::class_<QpIk>(m, "QpIk", "The compiled differential IK (see bipedlab.walking.qp_ik.QpIk)")
      .def(py::init([](const IkModel& model, const py::handle& config) { return new QpIk(model.model, qp_ik_config_from(config)); }),
           py::arg("model"), py::arg("config"))
      .def("solve", [](QpIk& ik, const py::handle& tasks, int iterations) { return ik.solve(ik_targets_from(tasks), iterations); },
           py::arg("tasks"), py::arg("iterations") = 1, "Advance q by `iterations` QP steps; the QpStatus of the last")
      .def_property("q", [](const QpIk& ik) { return Vec(ik.q()); }, &QpIk::set_q)
      .def_property_readonly("joint_q", &QpIk::joint_q)
      .def("set_nominal", &QpIk::set_nominal, py::arg("nominal"))
      .def("set_limits", &QpIk::set_limits, py::arg("lower"), py::arg("upper"), py::arg("step_bound"))
      .def_property_readonly("residual", &QpIk::residual)
      .def_property_readonly("status", &QpIk::status)
      .def_property_readonly("used_active_set", &QpIk::used_active_set)
      .def_property_readonly("jacobian", [](const QpIk& ik) { return MatX(ik.jacobian()); })
      .def_property_readonly("error", [](const QpIk& ik) { return Vec(ik.error()); });
  m.def(
      "ik_step",
      [](const MatX& J, const Vec& e, double damping, const Vec& weights, const Vec& lower, const Vec& upper) {
        Vec dq;
        int status = ik_step(J, e, damping, weights, lower, upper, dq);
        return py::make_tuple(status, dq);
      },
      py::arg("jacobian"), py::arg("error"), py::arg("damping"), py::arg("weights"), py::arg("lower"), py::arg("upper"),
      "One stacked-task IK step as a box-bounded QP: (QpStatus, dq)");
  m.attr("QP_OPTIMAL") = static_cast<int>(QP_OPTIMAL);
}
