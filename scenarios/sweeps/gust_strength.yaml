# How strong a crosswind gust during lift-off can each controller take? The README's
# robustness figure: success rate and time to hover against the gust's peak force.
# Run:  quadsim sweep scenarios/sweeps/gust_strength.yaml --workers 2
#       quadsim plot-sweep runs/sweeps/gust_strength
name: gust_strength
description: >
  Tilted-deck take-off under a 1-cos crosswind gust during lift-off (0.8-1.8 s) of peak
  0 to 20 N (the vehicle weighs 19.6 N), for LADRC, RBF-ADRC and PID, seeds 0-2.
base: tilted_deck
overrides:
  - duration=4.5                  # s: lift-off ~1 s, gust 0.8-1.8 s, climb settles at 3.5 s;
                                  # as the take-off test: the steady wind from 4 s stays out
  - sensors.position_std=0.002    # m, so seeds differ
  - sensors.attitude_std_deg=0.1
controllers: [ladrc, rbf-adrc, pid]
seeds: [0, 1, 2]
grid:
  - key: disturbances.0.force.1   # N, peak crosswind of the gust (tilted_deck: 3 N)
    values: [0.0, 4.0, 8.0, 12.0, 16.0, 20.0]
worst:
  metric: takeoff.time_to_hover_s
  count: 5
