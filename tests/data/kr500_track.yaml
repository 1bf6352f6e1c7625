# kr500_track: the bundled KR500-2MT (its spindle lumped into body 7, its A2 compensator left
# out) on a linear track along x0: 7 axes, for the tests of the 7-axis cell
# (tests/test_track_cell.py). Composed by fswgen's chain builder from the KR500's joint axes and
# bodies at q = 0, as make bench's kr500_track (an 800 kg carriage), with drives CHOSEN for the
# test: the KR500's, and for the carriage a 100 rad/m drive, 5e7 N/m and 1e4 N s/m. The
# cascade's poles are the bare arm's scaled by 0.2: with the heavier chain the bare arm's poles
# diverge, and simulate measured Kv T lambda = 1 at x0.21 along a 2 s identification trajectory.
# Modified DH (Khalil-Kleinfinger): z_j along joint j's axis, x_j along the common normal to
# axis j+1; frame 0 coincides with frame 1 at q = 0 and sits at `base` in the source's base
# frame, where gravity is given. q_j equals the source's joint value. Inertial parameters are
# SYMORO standard parameters about O_j in frame j, every rigidly attached link lumped in.
name: kr500_track
gravity: [0.0, 0.0, -9.81]   # in the source's base frame
base: {xyz: [0.0, 0.0, 0.0], rpy: ["pi/2", 0, "pi/2"]}
frames:
  - {j: 1, ant: 0, sigma: 1, mu: 1, alpha: 0, d: 0, theta: 0, r: "q1"}   # track
  - {j: 2, ant: 1, sigma: 0, mu: 1, alpha: "pi/2", d: 0, theta: "q2 + pi/2", r: "R2"}   # A1
  - {j: 3, ant: 2, sigma: 0, mu: 1, alpha: "pi/2", d: D3, theta: "q3", r: 0}   # A2
  - {j: 4, ant: 3, sigma: 0, mu: 1, alpha: 0, d: D4, theta: "q4 + pi/2", r: 0}   # A3
  - {j: 5, ant: 4, sigma: 0, mu: 1, alpha: "-pi/2", d: D5, theta: "q5", r: "R5"}   # A4
  - {j: 6, ant: 5, sigma: 0, mu: 1, alpha: "pi/2", d: 0, theta: "q6", r: 0}   # A5
  - {j: 7, ant: 6, sigma: 0, mu: 1, alpha: "-pi/2", d: 0, theta: "q7", r: "R7"}   # A6
  - {j: 8, ant: 7, sigma: 2, mu: 0, alpha: 0, d: 0, theta: "-pi/2", r: 0}   # tool frame: the KR500 tool frame
geometry: {R2: -1.045, D3: 0.5, D4: 1.3, D5: 0.055, R5: -1.025, R7: -0.677}   # m, rounded to 1e-12
inertia:       # per body j: standard parameters about O_j, in frame j
  1: {XX: 120.0, XY: 0.0, XZ: 0.0, YY: 150.0, YZ: 0.0, ZZ: 80.0, MX: 0.0, MY: 0.0, MZ: 0.0, M: 800.0}   # carriage
  2: {XX: 55.6125, XY: -7.49177, XZ: -21.47149, YY: 93.231748, YZ: 2.15465, ZZ: 65.149348, MX: 50.778, MY: -19.53, MZ: 114.39, M: 558.0}   # KR500 body 1
  3: {XX: 59.9305, XY: 11.567, XZ: 67.81555, YY: 259.856865, YZ: -0.251, ZZ: 212.265365, MX: 219.705, MY: 0.0, MZ: -150.35, M: 485.0}   # KR500 body 2
  4: {XX: 28.055139, XY: -0.595206000000001, XZ: 0.0405799999999999, YY: 10.742624, YZ: -1.11373, ZZ: 25.783563, MX: 6.84200000000001, MY: 13.373, MZ: 3.11, M: 311.0}   # KR500 body 3
  5: {XX: 8.878422, XY: -0.172, XZ: 0.0, YY: 7.508016, YZ: -0.251636, ZZ: 3.481406, MX: 0.0, MY: 0.946, MZ: 22.876, M: 86.0}   # KR500 body 4
  6: {XX: 0.899104, XY: 0.0, XZ: 0.0, YY: 0.507312, YZ: -0.0171519999999999, ZZ: 0.813792, MX: 0.0, MY: -2.496, MZ: 1.824, M: 48.0}   # KR500 body 5
  7: {XX: 20.111413, XY: 0.0, XZ: 0.0, YY: 20.111413, YZ: 0.0, ZZ: 7.834, MX: 0.0, MY: 0.0, MZ: 55.719, M: 397.0}   # KR500 body 6
limits:
  q: [[0.0, 6.0], [-3.22885911618951, 3.22885911618951], [-2.26892802759263, 0.349065850398866], [-1.74532925199433, 2.51327412287183], [-6.10865238198015, 6.10865238198015], [-2.0943951023932, 2.0943951023932], [-6.10865238198015, 6.10865238198015]]
  qd: [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]
  qdd: [[-2.0, 2.0], [-2.0, 2.0], [-2.0, 2.0], [-2.0, 2.0], [-2.0, 2.0], [-2.0, 2.0], [-2.0, 2.0]]   # not in the source: 2 rad/s^2 (m/s^2 prismatic), chosen
# notes:
#   read base.rpy 1.2246467991473532e-16 as 0
drives:
  ratio:
    - [100.0, 0, 0, 0, 0, 0, 0]
    - [0, 240.0, 0, 0, 0, 0, 0]
    - [0, 0, 240.0, 0, 0, 0, 0]
    - [0, 0, 0, 220.0, 0, 0, 0]
    - [0, 0, 0, 0, 150.0, 0, 0]
    - [0, 0, 0, 0, 2.6, 130.0, 0]
    - [0, 0, 0, 0, 1.9, 2.2, 90.0]
  rotor_inertia: [0.0045, 0.0045, 0.0045, 0.0040, 0.0012, 0.0010, 0.0008]
  stiffness: [5.0e7, 2.3e6, 8.6e6, 2.8e6, 3.0e6, 0.2e6, 0.9e6]
  damping: [1.0e4, 1.9e3, 1.4e3, 0.6e3, 1.9e3, 1.4e3, 1.4e3]
  torque_constant: [2.6, 2.6, 2.6, 2.4, 1.5, 1.4, 1.2]
  cascade_poles: [-3, -10, -16]
