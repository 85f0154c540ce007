# Single clamped leg bent by a uniform internal shear force density (active filament), no gravity.
scene:
  name: internally_driven
  description: One straight clamped leg driven by a uniform internal shear force density f = 100 N/m.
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
shear:
  enabled: true
  density: 100.0
solver:
  t_final: 5.0
  dt_out: 0.05
