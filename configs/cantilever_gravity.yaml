# Single horizontal cantilever (clamped base) sagging under its own weight.
scene:
  name: cantilever_gravity
  description: One straight leg clamped horizontally at its base, deflecting under gravity.
leg:
  base: clamped
  clamp_angle: 90.0
robot:
  legs: 1
  initial_state: straight
body:
  mode: none
terrain:
  enabled: false
contact:
  body: false
controller:
  mode: none
gravity:
  g: 9.81
solver:
  t_final: 2.0
  dt_out: 0.01
