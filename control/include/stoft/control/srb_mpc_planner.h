#pragma once
// The controller's WrenchPlanner (wrench_planner.h) backed by the SRB MPC (srb_mpc.h): maps a
// WrenchRequest onto the MPC's state, reference and per-knot feet, and the MPC's first-knot
// wrenches back. Allocates nothing per call after construction (with the "inhouse" QP).
//
// The request carries each foot's pose now, not its future footholds, so a foot that is in
// swing now and in stance at a later knot is placed at its current horizontal position moved
// by the reference's displacement up to that knot (the hip travels with the body; the foothold
// rule puts the foot near where the hip will be), at the ground height of the feet in stance
// now (0 when none is). A foot in stance now keeps its pose for the knots it stays in stance.

#include <string>
#include <vector>

#include "stoft/control/srb_mpc.h"
#include "stoft/control/wrench_planner.h"

namespace stoft::control {

struct SrbMpcPlannerOptions {
  SrbMpcOptions mpc;
  // CoM in the base frame (m): the SRB state is the CoM's; the request's is the base's.
  Eigen::Vector3d com_offset = Eigen::Vector3d::Zero();

  bool validate(std::string* why) const;
};

class SrbMpcPlanner final : public WrenchPlanner {
 public:
  explicit SrbMpcPlanner(const SrbMpcPlannerOptions& options);

  // False (result->ok false, wrenches left as they were) when the request does not fit the MPC
  // (knot_dt != options.mpc.dt or fewer knots than the horizon: see mpc().result().summary) or
  // the QP did not converge.
  bool plan(const WrenchRequest& request, WrenchResult* result) override;

  const SrbMpc& mpc() const { return mpc_; }

 private:
  SrbMpcPlannerOptions options_;
  SrbMpc mpc_;
  std::vector<MpcKnot> knots_;
};

}  // namespace stoft::control
