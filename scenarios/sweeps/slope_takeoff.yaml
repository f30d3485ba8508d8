# Slope take-off (docs/slope_takeoff.md): from a static slope of 0-25 deg in roll, in pitch
# and in both at once, with no gust, a 3 N +y or a 3 N -y 1 - cos gust during lift-off
# (0.8-1.8 s; +y is uphill on a roll slope, across a pitch slope), with the lift-off normal
# to the deck (takeoff.mode normal) and with the slope pivot (pivot), for LADRC, AP-ADRC and
# RBF-ADRC on seeds the tuning did not use (it used 0-19).
# Run:  quadsim sweep scenarios/sweeps/slope_takeoff.yaml --workers 2
#       (810 cases of 7 s, about 3.5 CPU-minutes; --shard i/n splits them; remove
#       runs/sweeps/slope_takeoff first after a controller change: finished cases resume)
# It writes slope_clean_map.png: the rate of runs meeting the slope take-off goal
# (metric takeoff.slope_goal) over slope x gust, per controller and mode (docs/sweeps.md).
# Judge single runs with takeoff.slope_goal_problems, takeoff.foot_slip_m, takeoff.drift_m,
# takeoff.time_to_level_s, takeoff.time_to_hover_s, takeoff.recontacts and takeoff.abort.
name: slope_takeoff
description: >
  Static-slope take-off (scenarios/slope_deck.yaml): roll, pitch and roll + pitch slopes of
  0-25 deg x lift-off gust -3 / 0 / +3 N along y x take-off mode normal / pivot, for LADRC,
  AP-ADRC and RBF-ADRC, seeds 21-23; the clean-rate map of the slope take-off goal.
base: slope_deck
overrides:
  - duration=7.0                  # s: lift-off by 2.9 s (20 deg), hover within 3 s of it, held 0.5 s
controllers: [ladrc, ap-adrc, rbf-adrc]
seeds: [21, 22, 23]
grid:
  - keys: [deck.roll_deg, deck.pitch_deg]   # deg, static slope: level, roll, pitch, both
    values: [[0, 0],
             [5, 0], [10, 0], [15, 0], [20, 0], [25, 0],
             [0, 5], [0, 10], [0, 15], [0, 20], [0, 25],
             [5, 5], [10, 10], [15, 15], [20, 20]]
  - key: disturbances.0.force.1   # N, peak gust along +y (uphill on a roll slope)
    values: [-3.0, 0.0, 3.0]
  - key: controller.overrides.takeoff.mode
    values: [normal, pivot]
worst:
  metric: takeoff.drift_m
  count: 10
maps:
  - name: slope_clean_map
    x: [deck.roll_deg, deck.pitch_deg]
    y: disturbances.0.force.1
    verdict: takeoff.slope_goal
