# Undamped free vibration of a single clamped leg released from a small tip displacement.
scene:
  name: free_vibration
  description: One straight clamped leg, no damping and no gravity, released from a 0.01 m tip perturbation.
leg:
  base: clamped
  clamp_angle: 90.0
  damping: 0.0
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
initial:
  perturbation: 0.01
solver:
  t_final: 2.0
  dt_out: 0.002
