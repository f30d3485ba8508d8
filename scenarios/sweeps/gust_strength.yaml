# How strong a crosswind gust during lift-off can each controller take, blowing uphill (+)
# or downhill (-) on the 15 deg deck? The README's robustness figure: clean take-off rate
# and time to level against the gust's peak force.
# Run:  quadsim sweep scenarios/sweeps/gust_strength.yaml --batch 21
#       (writes runs/sweeps/gust_strength/sweep_disturbances.0.force.1.png)
name: gust_strength
description: >
  Tilted-deck take-off under a 1-cos crosswind gust during lift-off (0.8-1.8 s) of peak
  -6 to 20 N along +y (uphill; the vehicle weighs 19.6 N), for LADRC, RBF-ADRC and PID,
  seeds 0-2.
base: tilted_deck
overrides:
  - duration=4.5                  # s: lift-off ~1 s, gust 0.8-1.8 s, climb settles at 3.5 s;
                                  # as the take-off test: the steady wind from 4 s stays out
  - sensors.position_std=0.002    # m, so seeds differ
  - sensors.attitude_std_deg=0.1
  - controller.overrides.takeoff.mode=normal  # the lift-off normal to the deck (tilted_deck
                                  # flies the slope pivot; docs/slope_takeoff.md)
controllers: [ladrc, rbf-adrc, pid]
seeds: [0, 1, 2]
grid:
  - key: disturbances.0.force.1   # N, peak crosswind of the gust (tilted_deck: 3 N)
    values: [-6.0, -3.0, 0.0, 3.0, 6.0, 12.0, 20.0]
worst:
  metric: takeoff.time_to_level_s
  count: 5
