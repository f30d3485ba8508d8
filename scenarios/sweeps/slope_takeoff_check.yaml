# A one-minute check of the slope take-off sweep (scenarios/sweeps/slope_takeoff.yaml): the
# same base, metrics and clean-rate map on a few cells, one seed (31), two controllers.
# Run:  quadsim sweep scenarios/sweeps/slope_takeoff_check.yaml --workers 1
#       (40 cases of 6 s, about 25 s of CPU)
name: slope_takeoff_check
description: >
  Quick check of slope_takeoff.yaml: level, 15 deg roll, 20 deg roll, 15 deg pitch and
  10 + 10 deg x gust -3 / 0 N x mode normal / pivot, LADRC and RBF-ADRC, seed 31.
base: slope_deck
overrides:
  - duration=6.0                  # s
controllers: [ladrc, rbf-adrc]
seeds: [31]
grid:
  - keys: [deck.roll_deg, deck.pitch_deg]   # deg
    values: [[0, 0], [15, 0], [20, 0], [0, 15], [10, 10]]
  - key: disturbances.0.force.1   # N, peak gust along +y
    values: [-3.0, 0.0]
  - key: controller.overrides.takeoff.mode
    values: [normal, pivot]
worst:
  metric: takeoff.drift_m
  count: 5
maps:
  - name: slope_clean_map
    x: [deck.roll_deg, deck.pitch_deg]
    y: disturbances.0.force.1
    verdict: takeoff.slope_goal
