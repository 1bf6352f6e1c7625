# KUKA KR500-2MT, the arm alone (no FSW spindle: see kr500_2mt.yaml for the robot of the thesis' cell),
# in the thesis' modified-DH table (Table 2.1, Khalil-Kleinfinger / SYMORO convention).  Units SI.
#
# Sources
# - Geometry and joint ranges: KR 500 R2830 / KR 500-2 family, four public sources agree
#   (docs/robot-data.md in the fswgen repository).  D4 = -0.055: at q = 0 the A4 axis lies 55 mm below A3.
# - q are KUKA's axis angles A1..A6 (zero pose: arm stretched horizontally forward; A1 positive
#   clockwise seen from above, as alpha1 = pi implies).
# - Inertia: a public KR500 parameter set (a public Robotics-Toolbox script "Rigid Robot
#   Definition ... KUKA KR500", masses 558, 485, 311, 86, 48, 7 kg), converted into these frames
#   as SYMORO standard parameters about each frame origin (robot-data.md).  The 7 kg body 6 is the
#   source's link 6; the tool itself carries no inertia.  Ia = 0: the rotor inertia is motor side
#   (drives.rotor_inertia), so M(q) has none, as in the thesis (eq. 2.52, Me = M + N^T Ia N).
# - Tool frame 7: Ltz = 0.387 m = 0.087 m spindle adaptor (the source's extra 0.087 m in its link 6
#   offset) + 0.300 m FSW spindle and tool (chosen); z7 points from the tool tip to the flange.
# - limits.q: KUKA axis ranges.  limits.qd follows the reported maximum joint speeds
#   (69, 69, 69, 77, 76, 120 deg/s, one public source), rounded down: CHOSEN.  limits.qdd: CHOSEN.
# - drives.stiffness / damping: the same public script ("measured from EMA").
# - Everything else in `drives`, `friction` and `joint_torques` is an ENGINEERING ESTIMATE (KUKA
#   does not publish gear ratios, motor data, friction or the compensator); see the comments.
name: kr500_2mt_bare
gravity: [0.0, 0.0, -9.81]          # in base frame 0 (robot foot, z up)
frames:
  - {j: 1, ant: 0, sigma: 0, mu: 1, alpha: pi,    d: 0,   theta: q1,         r: -L1z}
  - {j: 2, ant: 1, sigma: 0, mu: 1, alpha: pi/2,  d: L1x, theta: q2,         r: 0}
  - {j: 3, ant: 2, sigma: 0, mu: 1, alpha: 0,     d: L2,  theta: pi/2 + q3,  r: 0}
  - {j: 4, ant: 3, sigma: 0, mu: 1, alpha: -pi/2, d: -D4, theta: q4,         r: -L34}
  - {j: 5, ant: 4, sigma: 0, mu: 1, alpha: pi/2,  d: 0,   theta: q5,         r: 0}
  - {j: 6, ant: 5, sigma: 0, mu: 1, alpha: -pi/2, d: 0,   theta: -pi/2 + q6, r: -L5}
  - {j: 7, ant: 6, sigma: 2, mu: 0, alpha: 0,     d: 0,   theta: 0,          r: -Ltz}   # FSW tool tip
geometry:
  L1z: 1.045        # A2 axis height above the foot
  L1x: 0.5          # A1-A2 offset
  L2: 1.3           # A2-A3
  D4: -0.055        # A3-A4 offset (sign: see header)
  L34: 1.025        # forearm, A3 to wrist centre
  L5: 0.29          # wrist centre to flange
  Ltz: 0.387        # flange to tool tip (adaptor 0.087 + spindle/tool 0.300, chosen)
  # Axis-2 gravity compensator (ESTIMATE): a spring strut between a point on link 1 at Cmp_a from
  # the A2 axis and a point on link 2 at Cmp_b; at dead centre with the arm vertical (q2 = -pi/2).
  # Force Cmp_F0 + Cmp_k*(l - Cmp_l0); sized to carry ~2/3 of the 9.0 kN*m static A2 torque of
  # the arm stretched horizontally, a typical design point for hydro-pneumatic compensators.
  Cmp_a: 0.25
  Cmp_b: 0.60
  Cmp_l0: Cmp_b - Cmp_a
  Cmp_F0: 22000.0
  Cmp_k: 15000.0
inertia:      # per body j: SYMORO standard parameters about O_j, in frame j (kg*m^2, kg*m, kg)
  1: {XX: 55.6125, XY: -7.49177, XZ: -21.47149, YY: 93.231748, YZ: 2.15465, ZZ: 65.149348, MX: 50.778, MY: -19.53, MZ: 114.39, M: 558.0, Ia: 0}
  2: {XX: 59.9305, XY: 11.567, XZ: 67.81555, YY: 259.856865, YZ: -0.251, ZZ: 212.265365, MX: 219.705, MY: 0, MZ: -150.35, M: 485.0, Ia: 0}
  3: {XX: 28.055139, XY: -0.595206, XZ: 0.04058, YY: 10.742624, YZ: -1.11373, ZZ: 25.783563, MX: 6.842, MY: 13.373, MZ: 3.11, M: 311.0, Ia: 0}
  4: {XX: 8.878422, XY: -0.172, XZ: 0, YY: 7.508016, YZ: -0.251636, ZZ: 3.481406, MX: 0, MY: 0.946, MZ: 22.876, M: 86.0, Ia: 0}
  5: {XX: 0.899104, XY: 0, XZ: 0, YY: 0.507312, YZ: -0.017152, ZZ: 0.813792, MX: 0, MY: -2.496, MZ: 1.824, M: 48.0, Ia: 0}
  6: {XX: 0.0432, XY: 0, XZ: 0, YY: 0.0432, YZ: 0, ZZ: 0.034, MX: 0, MY: 0, MZ: -0.42, M: 7.0, Ia: 0}
friction:     # link side, Ffr = Fc*sign(qd) + Fv*qd.  ESTIMATE: Coulomb ~3 % of the axis' rated
              # torque (A1-A3 ~ 10-12 kN*m, wrist 1-3 kN*m), viscous ~ Coulomb per 1 rad/s.
  1: {Fc: 300.0, Fv: 350.0}
  2: {Fc: 350.0, Fv: 400.0}
  3: {Fc: 250.0, Fv: 300.0}
  4: {Fc: 60.0, Fv: 60.0}
  5: {Fc: 50.0, Fv: 50.0}
  6: {Fc: 30.0, Fv: 25.0}
limits:       # interval box of the simplifier
  q: [[-3.2288591161895095, 3.2288591161895095], [-2.2689280275926285, 0.3490658503988659], [-1.7453292519943295, 2.5132741228718345], [-6.1086523819801535, 6.1086523819801535], [-2.0943951023931953, 2.0943951023931953], [-6.1086523819801535, 6.1086523819801535]]   # rad (A1 +-185, A2 -130..20, A3 -100..144, A4 +-350, A5 +-120, A6 +-350 deg)
  qd: [[-1.2, 1.2], [-1.2, 1.2], [-1.2, 1.2], [-1.3, 1.3], [-1.3, 1.3], [-2.0, 2.0]]   # rad/s (CHOSEN)
  qdd: [[-3.0, 3.0], [-3.0, 3.0], [-3.0, 3.0], [-5.0, 5.0], [-5.0, 5.0], [-5.0, 5.0]]   # rad/s^2 (CHOSEN)
drives:
  # Gear matrix N, theta_motor = N * theta_l (eq. 2.55), ESTIMATE.  Main axes: heavy-robot
  # gearboxes are 1:150-1:250 (A1 240, A2 240, A3 220).  Wrist: the motors of A5 and A6 sit in the
  # forearm and their shafts pass through the A4 (and A5) bearing, so turning A4 with motor 5 held
  # turns A5 through the bevel stage: holding A5 still needs motor 5 to follow A4 by N54 = (stage
  # ratio upstream of the bevel, ~ 1.5-3).  Same for A6 (N64, N65).  Lower-triangular, invertible.
  ratio:
    - [240.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 240.0, 0.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 220.0, 0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 150.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0, 2.6, 130.0, 0.0]
    - [0.0, 0.0, 0.0, 1.9, 2.2, 90.0]
  # Motor rotor inertias (motor side, kg*m^2), ESTIMATE: servo motors of 20-30 N*m stall torque
  # with brake (main axes) ~ 40 cm^2*kg, 6-10 N*m wrist motors ~ 8-12 kg*cm^2.
  rotor_inertia: [0.0045, 0.0045, 0.0040, 0.0012, 0.0010, 0.0008]
  # Joint stiffness Kr (N*m/rad) and damping (N*m*s/rad): public script, "measured from EMA".
  stiffness: [2.3e6, 8.6e6, 2.8e6, 3.0e6, 0.2e6, 0.9e6]
  damping: [1.9e3, 1.4e3, 0.6e3, 1.9e3, 1.4e3, 1.4e3]
  # Motor torque constants kt (N*m/A), ESTIMATE: typical of 3-phase servo motors of that size.
  torque_constant: [2.6, 2.6, 2.4, 1.5, 1.4, 1.2]
  # Motor-side friction (N*m, N*m*s/rad), ESTIMATE: bearings, seals and gear input stage.
  friction:
    1: {Fc: 0.6, Fv: 0.004}
    2: {Fc: 0.6, Fv: 0.004}
    3: {Fc: 0.5, Fv: 0.003}
    4: {Fc: 0.25, Fv: 0.0015}
    5: {Fc: 0.2, Fv: 0.0012}
    6: {Fc: 0.15, Fv: 0.001}
joint_torques:
  # Torque the A2 motors need in addition to M qdd + H + Ffr: minus the compensator torque on the
  # link, l = strut length.  Positive at q2 = 0 where G2 is -9.0 kN*m (see geometry.Cmp_*).
  2: "Cmp_a*Cmp_b*cos(q2)*(Cmp_F0 + Cmp_k*(sqrt(Cmp_a**2 + Cmp_b**2 + 2*Cmp_a*Cmp_b*sin(q2)) - Cmp_l0))/sqrt(Cmp_a**2 + Cmp_b**2 + 2*Cmp_a*Cmp_b*sin(q2))"
