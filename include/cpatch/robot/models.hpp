#pragma once
/// \file
/// The built-in robot models, so that demos and tests need no URDF file:
/// - make_coman_like_upper_body(): 3-DoF waist + 7-DoF right arm + hand,
///   shaped like COMAN (approximate, not its real numbers);
/// - make_franka_panda(): Franka Emika Panda + Franka Hand TCP (published DH);
/// - make_kuka_iiwa14(): KUKA LBR iiwa 14 R820 to the flange (published dimensions).
/// Each has a URDF twin in src/robot/models/ (installed to share/cpatch/robots).

#include "cpatch/robot/models/coman_like.hpp"
#include "cpatch/robot/models/franka_panda.hpp"
#include "cpatch/robot/models/kuka_iiwa14.hpp"
