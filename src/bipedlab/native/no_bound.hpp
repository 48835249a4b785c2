// The value the Python side's records write for "no bound" (a limit that is inf), for every compiled QP.
#pragma once

namespace bipedlab {

// A bound at or beyond this magnitude is no bound (Python passes 1e20 for "none", as DAQP takes it).
inline constexpr double kNoBound = 1e20;

}  // namespace bipedlab
