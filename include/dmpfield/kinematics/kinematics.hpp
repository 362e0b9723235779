// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The kinematics module in one include: SerialChain, ChainData and the algorithms on them.
#pragma once

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/damped_pinv.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/inverse_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
