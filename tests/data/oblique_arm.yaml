# An INVENTED 4-axis arm whose constant angles are not multiples of pi/2, for the tests of the
# cos^2 + sin^2 = 1 reduction (fswgen/dynamics/constant_angles.py): a twist of 1 rad (cos and sin
# both named constants), one of pi/3 (cos = 1/2 exact, sin named), a joint offset of pi/4 and a
# fixed-frame gamma of 0.3 rad (which makes no generator: fixed frames carry no mass). All values
# are CHOSEN; none are published data.
name: oblique_arm
gravity: [0.0, 0.0, -9.81]
frames:
  - {j: 1, ant: 0, sigma: 0, mu: 1, alpha: 0, d: 0, theta: q1, r: H1}
  - {j: 2, ant: 1, sigma: 0, mu: 1, alpha: 1, d: A1, theta: "q2 + pi/4", r: 0}
  - {j: 3, ant: 2, sigma: 0, mu: 1, alpha: "pi/3", d: A2, theta: q3, r: R3}
  - {j: 4, ant: 3, sigma: 0, mu: 1, alpha: "-pi/2", d: 0, theta: q4, r: R4}
  - {j: 5, ant: 4, sigma: 2, mu: 0, alpha: 0, d: 0, theta: 0, r: 0.1, gamma: 0.3, b: 0}
geometry: {H1: 0.6, A1: 0.3, A2: 0.5, R3: 0.1, R4: 0.35}
inertia:
  1: {XX: 0.9, XY: 0.01, XZ: 0.05, YY: 1.1, YZ: 0.02, ZZ: 0.7, MX: 0.4, MY: 0.1, MZ: 1.2, M: 9.0}
  2: {XX: 0.3, XY: 0.02, XZ: 0.04, YY: 0.5, YZ: 0.01, ZZ: 0.45, MX: 1.1, MY: 0.2, MZ: 0.3, M: 6.0}
  3: {XX: 0.12, XY: 0.01, XZ: 0.02, YY: 0.15, YZ: 0.03, ZZ: 0.1, MX: 0.5, MY: 0.1, MZ: 0.2, M: 4.0}
  4: {XX: 0.02, XY: 0.001, XZ: 0.002, YY: 0.025, YZ: 0.001, ZZ: 0.015, MX: 0.05, MY: 0.02, MZ: 0.1, M: 1.5}
friction:
  1: {Fc: 2.0, Fv: 1.0}
  2: {Fc: 2.0, Fv: 1.0}
  3: {Fc: 1.0, Fv: 0.5}
  4: {Fc: 0.5, Fv: 0.2}
limits:
  q: [[-3.0, 3.0], [-2.0, 2.0], [-2.5, 2.5], [-3.0, 3.0]]
  qd: [[-2.0, 2.0], [-2.0, 2.0], [-3.0, 3.0], [-4.0, 4.0]]
  qdd: [[-10.0, 10.0], [-10.0, 10.0], [-10.0, 10.0], [-10.0, 10.0]]
