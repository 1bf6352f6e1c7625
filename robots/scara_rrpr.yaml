# SCARA-like RRPR test robot: two revolute arms about vertical axes, a prismatic quill parallel to
# axis 1 (and to gravity), and a revolute wrist about the quill.  An INVENTED robot for the tests
# of every stage (prismatic joints, a prismatic axis parallel to axis 1 - the case openSYMORO
# crashes on - and regrouping with gravity along the joint axes).  All values are CHOSEN, sized
# like a 20 kg-payload SCARA; none are published data.
name: scara_rrpr
gravity: [0.0, 0.0, -9.81]
frames:
  - {j: 1, ant: 0, sigma: 0, mu: 1, alpha: 0, d: 0,  theta: q1, r: H1}
  - {j: 2, ant: 1, sigma: 0, mu: 1, alpha: 0, d: A1, theta: q2, r: 0}
  - {j: 3, ant: 2, sigma: 1, mu: 1, alpha: 0, d: A2, theta: 0,  r: q3}
  - {j: 4, ant: 3, sigma: 0, mu: 1, alpha: 0, d: 0,  theta: -q4, r: 0}
  - {j: 5, ant: 4, sigma: 2, mu: 0, alpha: pi, d: 0, theta: 0,  r: Lt}    # tool tip Lt below frame 4, z down
geometry: {H1: 0.8, A1: 0.45, A2: 0.40, Lt: 0.12}
inertia:
  1: {XX: 1.2, XY: 0.0, XZ: 0.15, YY: 3.1, YZ: 0.0, ZZ: 2.6, MX: 3.6, MY: 0.0, MZ: 0.8, M: 16.0}
  2: {XX: 0.25, XY: 0.01, XZ: 0.06, YY: 1.45, YZ: 0.0, ZZ: 1.38, MX: 2.2, MY: 0.05, MZ: 0.5, M: 11.0}
  3: {XX: 0.35, XY: 0.0, XZ: 0.0, YY: 0.35, YZ: 0.0, ZZ: 0.01, MX: 0.0, MY: 0.0, MZ: -0.6, M: 3.0, Ia: 0.8}
  4: {XX: 0.006, XY: 0.0, XZ: 0.0, YY: 0.006, YZ: 0.0, ZZ: 0.004, MX: 0.01, MY: 0.0, MZ: -0.05, M: 1.2, Ia: 0.02}
friction:
  1: {Fc: 8.0, Fv: 3.0}
  2: {Fc: 5.0, Fv: 2.0}
  3: {Fc: 20.0, Fv: 60.0}
  4: {Fc: 0.8, Fv: 0.3}
limits:
  q: [[-2.6, 2.6], [-2.5, 2.5], [-0.35, 0.0], [-6.2, 6.2]]   # rad, rad, m, rad
  qd: [[-3.0, 3.0], [-4.0, 4.0], [-1.0, 1.0], [-8.0, 8.0]]
  qdd: [[-15.0, 15.0], [-20.0, 20.0], [-8.0, 8.0], [-40.0, 40.0]]
