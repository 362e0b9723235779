# SPDX-License-Identifier: BSD-3-Clause
"""tools/drake-sim: Drake's simulation of the KUKA iiwa on LCM, as Drake's kuka_simulation does.

The arm is the project's URDF (config/robots/iiwa14.urdf) in a MultibodyPlant, welded to the world
by the URDF's own world joint, with one actuator per joint (the URDF has no transmissions) whose
effort limit is the joint's URDF effort. Drake's SimIiwaDriver (position_only: its velocity
interpolator and inverse dynamics controller with the FRI driver's gains, on a separate controller
plant of the same arm) drives it; Drake's IiwaCommandReceiver decodes drake.lcmt_iiwa_command from
the command channel and Drake's IiwaStatusSender fills drake.lcmt_iiwa_status, published on the
status channel every status period (5 ms).
"""
