# Robustness of take-off from the tilted deck: crosswind gust strength x deck tilt,
# three controllers, three seeds (sensor noise and deck jitter differ by seed).
# Run: quadsim sweep scenarios/sweeps/gust_robustness.yaml --workers 2
name: gust_robustness
description: >
  Tilted-deck take-off under a 1-cos crosswind gust of 0 to 6 N peak and a static deck
  roll of 5 to 20 deg, for LADRC, RBF-ADRC and PID, seeds 0-2.
base: tilted_deck
overrides:
  - duration=8                    # s: climb (0.5-3.5 s) and gust (0.8-2.8 s) and settle
  - sensors.position_std=0.002    # m, so seeds differ
  - sensors.attitude_std_deg=0.1
  - controller.overrides.takeoff.mode=normal  # the lift-off normal to the deck (tilted_deck
                                  # flies the slope pivot; docs/slope_takeoff.md)
controllers: [ladrc, rbf-adrc, pid]
seeds: [0, 1, 2]
grid:
  - key: disturbances.0.force.1   # N, peak crosswind of the gust (tilted_deck: 3 N)
    values: [0.0, 3.0, 6.0]
  - key: deck.roll_deg            # deg, static deck tilt
    values: [5.0, 15.0, 20.0]
worst:
  metric: takeoff.slip_m          # largest in-plane slip on the deck before lift-off
  count: 5
