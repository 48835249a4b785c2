// Python binding of StanceEstimator (stance_estimate.hpp); used by bipedlab.walking.stance_estimate.StanceEstimator.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "record_field.hpp"
#include "stance_estimate.hpp"

namespace py = pybind11;
using namespace bipedlab;

namespace {

// A field of a record (bipedlab.walking.stance_estimate.StanceSetup / StanceInput), by the C++ field's name.
template <class T>
T field(const py::handle& record, const char* key) { return record_field<T>(record, key, "stance estimate"); }

StanceConfig config_from(const py::handle& setup) {
  StanceConfig c;
  c.model = field<std::string>(setup, "model");
  c.q_index = field<std::vector<int>>(setup, "q_index");
  c.v_index = field<std::vector<int>>(setup, "v_index");
  c.foot_frames = field<std::array<int, 2>>(setup, "foot_frames");
  c.imu_frame = field<int>(setup, "imu_frame");
  return c;
}

StanceInput input_from(const py::handle& r) {
  StanceInput in;
  in.joint_q = field<Eigen::VectorXd>(r, "joint_q");
  in.joint_v = field<Eigen::VectorXd>(r, "joint_v");
  in.ref = field<int>(r, "ref");
  in.imu_quat = field<Eigen::Vector4d>(r, "imu_quat");
  in.footprint_pos = field<Eigen::Vector3d>(r, "footprint_pos");
  in.footprint_rot = field<Eigen::Matrix3d>(r, "footprint_rot");
  in.base_rot_prev = field<Eigen::Matrix3d>(r, "base_rot_prev");
  in.rate_from_imu = field<bool>(r, "rate_from_imu");
  in.dt = field<double>(r, "dt");
  const py::object pivot = r.attr("pivot");
  in.has_pivot = !pivot.is_none();
  if (in.has_pivot) in.pivot = pivot.cast<Eigen::Vector3d>();
  in.follow_yaw = field<bool>(r, "follow_yaw");
  return in;
}

}  // namespace

void bind_stance_estimate(py::module_& m) {
  py::class_<StanceEstimator>(m, "StanceEstimator", "The compiled stance estimate (see bipedlab.walking.stance_estimate)")
      .def(py::init([](const py::handle& setup) { return new StanceEstimator(config_from(setup)); }), py::arg("setup"), "From a StanceSetup record")
      .def(
          "estimate",
          [](StanceEstimator& e, const py::handle& reading) {
            const StanceInput in = input_from(reading);
            const StanceOutput o = e.estimate(in);
            return py::make_tuple(o.q, o.v, o.base_rot, o.com, o.vcom, o.footprint_rot, o.footprint_turned, o.sole_z);
          },
          py::arg("reading"), "(q, v, base_rot, com, vcom, footprint_rot, footprint_turned, sole_z) for a StanceInput record")
      .def_property_readonly("nq", &StanceEstimator::nq)
      .def_property_readonly("nv", &StanceEstimator::nv);
}
