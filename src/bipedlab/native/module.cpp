// bipedlab.native._tick: the compiled 1 kHz walking tick (walk_tick.hpp), the knee law (knee.hpp), the IK (qp_ik.hpp)
// the whole-body inverse dynamics (wbc.hpp) and the stance estimate (stance_estimate.hpp).
#include <pybind11/pybind11.h>

#include <mujoco/mujoco.h>
#include <pinocchio/config.hpp>

namespace py = pybind11;

void bind_knee(py::module_& m);       // knee_bind.cpp
void bind_walk_tick(py::module_& m);  // walk_bind.cpp
void bind_qp_ik(py::module_& m);      // ik_bind.cpp
void bind_wbc(py::module_& m);        // wbc_bind.cpp
void bind_stance_estimate(py::module_& m);  // stance_bind.cpp

PYBIND11_MODULE(_tick, m) {
  m.doc() = "Compiled walking code of bipedlab (C++ on Pinocchio, MuJoCo and eiquadprog)";
  m.attr("mujoco_version") = mjVERSION_HEADER;
  m.attr("pinocchio_version") = PINOCCHIO_VERSION;
  bind_knee(m);
  bind_walk_tick(m);
  bind_qp_ik(m);
  bind_wbc(m);
  bind_stance_estimate(m);
}
