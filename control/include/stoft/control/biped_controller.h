#pragma once
// The controller wired to the PEARL-like biped: its kinematics (model::BipedKinematics) behind
// LegKinematics, the SRB MPC (srb_mpc.h) behind WrenchPlanner, and the options derived from the
// robot description (hips, torque limits, mass and inertia, foot length). The planner is
// srb_mpc_planner.h's. Set-up allocates; the
// objects it builds do not, per tick.

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "stoft/control/controller.h"
#include "stoft/control/srb_mpc.h"
#include "stoft/control/srb_mpc_planner.h"
#include "stoft/model/biped.h"
#include "stoft/model/leg_dynamics.h"

namespace stoft::control {

class BipedLegKinematics final : public LegKinematics {
 public:
  // `dynamics` (optional) gives the swing's inverse-dynamics feedforward; both must outlive this.
  explicit BipedLegKinematics(const model::BipedKinematics& kinematics,
                              const model::LegDynamics* dynamics = nullptr)
      : k_(kinematics), dynamics_(dynamics) {}
  void foot(int leg, const LegVector& q, FootKinematics* out) const override;
  bool inverse_dynamics(int leg, const LegVector& q, const LegVector& qd, const LegVector& qdd,
                        const Eigen::Vector3d& gravity, LegVector* tau) const override;

 private:
  const model::BipedKinematics& k_;
  const model::LegDynamics* dynamics_;
};

struct BipedControllerOptions {
  ControllerOptions controller;
  SrbMpcOptions mpc;
  bool validate(std::string* why) const;
};

// Fills what the robot description decides (hips, torque limits, MPC mass/inertia/foot
// length/horizon) into `options`, keeping every tuning choice. Nothing when the description
// lacks the biped (why names it).
bool configure_for_biped(const model::RobotDescription& description,
                         const model::BipedKinematics& kinematics, const model::JointVector& stance,
                         BipedControllerOptions* options, Eigen::Vector3d* com_offset,
                         std::string* why);

// Owns the adapters and the controller.
class BipedController {
 public:
  // Validates the options (nullptr and why naming the field otherwise).
  // `dynamics` (optional, must outlive the controller) feeds the kick swing's feedforward.
  static std::unique_ptr<BipedController> create(const model::BipedKinematics& kinematics,
                                                 const BipedControllerOptions& options,
                                                 const Eigen::Vector3d& com_offset,
                                                 std::string* why,
                                                 const model::LegDynamics* dynamics = nullptr);
  Controller& controller() { return *controller_; }
  const SrbMpcPlanner& planner() const { return *planner_; }
  // For a caller that solves the MPC itself (ControllerOptions::external_mpc), on one thread.
  SrbMpcPlanner& planner() { return *planner_; }

 private:
  BipedController() = default;
  std::unique_ptr<BipedLegKinematics> kinematics_;
  std::unique_ptr<SrbMpcPlanner> planner_;
  std::unique_ptr<Controller> controller_;
};

}  // namespace stoft::control
