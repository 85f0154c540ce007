# Chapter 4 reference run (Table 4.1): nine-legged robot with a free body walking on flat terrain.
scene:
  name: thesis
  description: >-
    Chapter 4 reference run with the Table 4.1 parameters: N = 9 legs of n = 5 nodes,
    free body, P-law basal moments with a 90 degree phase lag, terrain at X = 1, 50 s.
solver:
  dt_out: 0.05
  # Default tolerance: the cheapest setting whose body-trajectory error stays <= 1e-3 of
  # the distance travelled against the rtol 1e-6 reference (benchmarks/perf/thesis_speed.py).
  rtol: 1.0e-2
  atol: 1.0e-2
