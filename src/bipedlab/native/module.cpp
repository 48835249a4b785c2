// bipedlab.native._tick: the compiled 1 kHz walking tick (see walk_tick.hpp) and the knee law (knee.hpp).
#include <pybind11/pybind11.h>

#include <mujoco/mujoco.h>
#include <pinocchio/config.hpp>

namespace py = pybind11;

void bind_knee(py::module_& m);       // knee_bind.cpp
void bind_walk_tick(py::module_& m);  // walk_bind.cpp
void bind_qp_ik(py::module_& m);      // ik_bind.cpp

PYBIND11_MODULE(_tick, m) {
  m.doc() = "Compiled walking tick of bipedlab (C++ on Pinocchio and MuJoCo)";
  m.attr("mujoco_version") = mjVERSION_HEADER;
  m.attr("pinocchio_version") = PINOCCHIO_VERSION;
  bind_knee(m);
  bind_walk_tick(m);
  bind_qp_ik(m);
}
