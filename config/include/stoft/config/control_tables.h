#pragma once
// The schema tables of control/'s Options structs (config/schema.h): gait, swing gains,
// footholds, the controller and the SRB MPC. Apart from config/tables.h because they need
// nothing above control/: the deployable runtime mounts them into its tree (stoft::schema).

#include "stoft/config/schema.h"
#include "stoft/control/biped_controller.h"

namespace stoft::config {

const Table<control::GaitOptions>& gait_table();
const Table<control::SwingGains>& swing_gains_table();
const Table<control::FootholdOptions>& foothold_table();
const Table<control::ControllerOptions>& controller_table();
const Table<control::SrbMpcOptions>& mpc_table();

}  // namespace stoft::config
