# Single horizontal cantilever under a dead tip load (P l^2 / K_M = 1), no gravity.
scene:
  name: cantilever_tip_load
  description: One straight leg clamped horizontally, loaded at the tip by P = 50 N (P l^2/K_M = 1).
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
  g: 0.0
load:
  tip_force: 50.0
solver:
  t_final: 5.0
  dt_out: 0.05
