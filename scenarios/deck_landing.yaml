# Landing on a heaving, rolling, pitching and jittering offshore deck (docs/landing.md): the
# other half of offshore_deck. The vehicle hovers 3 m above the deck, off its centre, in a
# Dryden-turbulent sea breeze with a 1 - cos gust during the approach, then lands
# (controllers.kernel.landing): APPROACH to the point `landing.approach_height` above the resting
# height over the deck centre, station keeping relative to the deck, DESCENT when the
# touchdown rule says the deck will be quiet, TOUCHDOWN (contact detected), LANDED.
name: deck_landing
description: >
  Landing from a hover 3 m above an offshore deck heaving 0.5 m (swell 7 s, wind sea 3.3 s),
  rolling 3.8 deg, pitching 2 deg and jittering, in turbulence with a gust during the approach;
  ends resting on the deck. Realistic rotors, RBF-ADRC, tuned gains.
duration: 12.0            # s
seed: 0

physics:
  timestep: 0.001         # s
  integrator: RK4

vehicle:
  layout: x
  actuators: realistic
  thrust_to_weight: 2.0
  motor_time_constant: 0.02   # s
  ground_effect:
    enabled: true
  aerodynamics:           # rotor and body drag on the air-relative velocity: the
    enabled: true         # turbulence pushes through it (docs/aerodynamics.md)

deck:                     # the sea state: sweep heave amplitude / period here
  enabled: true
  height: 1.5             # m, top surface above the floor at zero heave (a 0.5 m deck
                          # heaving 0.55 m would dip below the floor)
  size: [3.0, 3.0]        # m
  motion:
    heave:
      - {amplitude: 0.45, period: 7.0, phase_deg: 0.0}     # swell
      - {amplitude: 0.05, period: 3.3, phase_deg: 75.0}    # wind sea (0.5 m in all)
    roll:
      - {amplitude_deg: 3.0, period: 8.5, phase_deg: 30.0}
      - {amplitude_deg: 0.8, period: 3.7, phase_deg: 0.0}
    pitch:
      - {amplitude_deg: 2.0, period: 6.2, phase_deg: 120.0}
    jitter:
      amplitude: 0.0002   # m RMS
      angle_deg: 0.03     # deg RMS
      band_hz: [5.0, 20.0]

initial:
  on_deck: false          # in hover at the reference (3 m above the deck surface at t = 0)
  position: [0.8, -0.5, 4.548]   # m: deck top 1.5 + heave(0) 0.048 + 3.0
  euler_deg: [0.0, 0.0, 0.0]

reference:
  relative_to: deck_tracked   # origin: the deck centre as it heaves, as measured
  deck_measurement:       # the ship's motion reference unit: white noise on what it reports
    position_std: 0.01    # m
    velocity_std: 0.02    # m/s
    acceleration_std: 0.05   # m/s^2
  x: [{type: constant, value: 0.8}]    # the approach offset: hover 0.8 m / -0.5 m off the
  y: [{type: constant, value: -0.5}]   # deck centre, 3 m above its surface
  z: [{type: constant, value: 3.0}]
  yaw: [{type: constant, value_deg: 0.0}]

landing:                  # controllers.settings.LandingConfig (docs/landing.md)
  start: 1.0              # s: begin the approach
  approach_height: 0.4    # m: station keeping with the feet 0.4 m above the deck
  approach_time: 3.0      # s: minimum-jerk approach from the hover point
  hold_time: 1.0          # s: least station keeping before the descent
  descent_speed: 0.3      # m/s relative to the deck
  quiet_rate: 0.08        # m/s: the touchdown rule, |predicted deck heave rate| at touchdown
  wait_max: 8.0           # s: descend anyway after waiting this long for a quiet deck

controller:
  name: rbf-adrc
  parameters: tuned
  rate: 1000.0            # Hz

disturbances:
  - type: dryden          # MIL-F-8785C turbulence through the aerodynamic model, as in
    start: 0.0            # offshore_deck: sigma 0.3 m/s horizontal (force sigma ~0.17 N);
    altitude: 10.0        # m      'moderate' (2.9 m/s) tilts the vehicle 6-8 deg at
    airspeed: 8.0         # m/s    touchdown and bounces it (seeds 0-1)
    intensity: sigma
    sigma: [0.3, 0.3, 0.2]
  - type: one_minus_cos   # gust across the deck during the approach
    start: 2.0
    length: 0.5
    end: 3.0
    force: [1.0, 1.5, 0.0]    # N peak
