#pragma once
// The schema tables of control/'s Options structs (config/schema.h): gait, swing gains,
// footholds, the estimator, the controller and the SRB MPC with its QP. Apart from
// config/tables.h because they need nothing above control/: the deployable runtime mounts them
// into its tree (stoft::schema).

#include "stoft/config/schema.h"
#include "stoft/control/biped_controller.h"

namespace stoft::config {

const Table<control::GaitOptions>& gait_table();
const Table<control::SwingGains>& swing_gains_table();
const Table<control::FootholdOptions>& foothold_table();
// The estimator's noise model (EstimatorOptions without its kind, which each command sets).
const Table<control::EstimatorOptions>& estimator_table();
const Table<solvers::QpOptions>& qp_table();
const Table<control::ControllerOptions>& controller_table();
const Table<control::SrbMpcOptions>& mpc_table();
// Both as one tree: controller.* and mpc.*.
const Table<control::BipedControllerOptions>& biped_controller_table();

}  // namespace stoft::config
