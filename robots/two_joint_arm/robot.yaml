# The example robot of twm-emu (schema: ros_ws/src/twm_joint/twm_joint/core/robot.py): two joints of a
# planar arm in a vertical plane, each an emulated USR60 with its Shinsei-style driver through a 30:1 gear.
# `twm up robots/two_joint_arm/robot.yaml` brings it up; urdf/ and config/ are its ros2_control side.
schema: twm-robot/1
name: two_joint_arm
description: >-
  Shoulder and elbow of an arm in a vertical plane (0.3 m and 0.25 m links, 0.1 kg payload), position
  joints on USR60 motors through 30:1 gears; the links' gravity and inertia load the motors.
model: {preset: usr60}
# The drive tuned for a joint (judgement): a 4x faster start-up sweep than the factory 2000 Hz/s, so a joint
# starts within ~0.3 s, and a stiffer speed loop via frequency (factory kp 20 Hz per rad/s, ki 300).
driver:
  preset: usr60
  frequency.sweep_rate_hz_per_s: 8000.0
  speed_loop.kp_frequency_hz: 60.0
  speed_loop.ki_frequency_hz: 900.0
joints:
  shoulder:
    command_interface: position
    gear_ratio: 30.0
    position_limits: [-1.6, 1.6]
    velocity_limit: 0.6
    position_loop: {kp: 2.0, ki: 0.0, tolerance: 0.002}
  elbow:
    command_interface: position
    gear_ratio: 30.0
    direction: -1                       # the motor is mounted the other way round
    position_limits: [-2.4, 2.4]
    velocity_limit: 0.6
    position_loop: {kp: 2.0, ki: 0.0, tolerance: 0.002}
arm:
  gravity: 9.81
  links:
    - {joint: shoulder, length: 0.3, mass: 0.5}
    - {joint: elbow, length: 0.25, mass: 0.25, payload: 0.1}
