# PUMA 560, Armstrong / Corke consensus parameters as carried by the Robotics Toolbox for Python
# (rtb.models.DH.Puma560, 26.45 in pedestal), converted from standard DH with CoM-referenced
# inertia to Khalil-Kleinfinger modified DH with SYMORO origin-referenced parameters
# (docs/robot-data.md in the fswgen repository).  Ia = Jm*G^2 (motor inertia reflected to the joint, on the
# link side); friction: Fv = B*G^2, Fc = |G|*(Tc+ - Tc-)/2 (the toolbox's Coulomb friction is
# asymmetric; mean magnitude here).  Body 1 has M = 0 and only ZZ1 = 0.35 (as published); bodies 1
# and 3 violate the triangle inequality as published -> expected warnings, harmless.
# limits.q = toolbox qlim; limits.qd / qdd are CHOSEN (+-3 rad/s, +-10 rad/s^2), not published.
# Check value: at qn = (0, pi/4, -pi, 1, pi/4, 0) the toolbox gives gravity torques
# [0, 31.6334, 6.0286, -0.0119, 0.0218, 0].
name: puma560
gravity: [0.0, 0.0, -9.81]        # in base frame 0
frames:
  - {j: 1, ant: 0, sigma: 0, mu: 1, alpha: 0, d: 0, theta: q1, r: D1}
  - {j: 2, ant: 1, sigma: 0, mu: 1, alpha: pi/2, d: 0, theta: q2, r: 0}
  - {j: 3, ant: 2, sigma: 0, mu: 1, alpha: 0, d: A2, theta: q3, r: D3}
  - {j: 4, ant: 3, sigma: 0, mu: 1, alpha: -pi/2, d: A3, theta: q4, r: D4}
  - {j: 5, ant: 4, sigma: 0, mu: 1, alpha: pi/2, d: 0, theta: q5, r: 0}
  - {j: 6, ant: 5, sigma: 0, mu: 1, alpha: -pi/2, d: 0, theta: q6, r: 0}
  - {j: 7, ant: 6, sigma: 2, mu: 0, alpha: 0, d: 0, theta: 0, r: 0}
geometry: {D1: 0.6718299999999999, A2: 0.4318, D3: 0.15005, A3: 0.0203, D4: 0.4318}
inertia:      # per body j: standard params about origin O_j, in frame j (SYMORO convention)
  1: {XX: 0, XY: 0, XZ: 0, YY: 0, YZ: 0, ZZ: 0.35, MX: 0, MY: 0, MZ: 0, M: 0, Ia: 0.784029968642}
  2: {XX: 1.0311851499999998, XY: -0.0070992, XZ: -0.269178, YY: 1.50501635, YZ: -0.023751, ZZ: 0.620084, MX: 1.1832, MY: 0.10439999999999999, MZ: 3.9585, M: 17.4, Ia: 2.324814845}
  3: {XX: 0.090474288, XY: 0, XZ: 0, YY: 0.013454288, YZ: -0.0047376, ZZ: 0.10951999999999999, MX: 0, MY: 0.336, MZ: 0.06767999999999999, M: 4.8, Ia: 0.576873331938}
  4: {XX: 0.00209602, XY: 0, XZ: 0, YY: 0.00209602, YZ: 0, ZZ: 0.0013, MX: 0, MY: 0, MZ: 0.015579999999999998, M: 0.82, Ia: 0.19079062612368}
  5: {XX: 0.0003, XY: 0, XZ: 0, YY: 0.0003, YZ: 0, ZZ: 0.0004, MX: 0, MY: 0, MZ: 0, M: 0.34, Ia: 0.17070629165700002}
  6: {XX: 0.00024216, XY: 0, XZ: 0, YY: 0.00024216, YZ: 0, ZZ: 4e-05, MX: 0, MY: 0, MZ: 0.0028799999999999997, M: 0.09, Ia: 0.19406450566800004}
friction:     # per joint: Ffr = Fc*sign(qd) + Fv*qd
  1: {Fc: 25.983606500000004, Fv: 5.801821767950799}
  2: {Fc: 10.6197775, Fv: 9.496868641825}
  3: {Fc: 6.36419655, Fv: 3.9804259903721997}
  4: {Fc: 1.06831142, Fv: 0.411645229697152}
  5: {Fc: 0.85444524, Fv: 0.4272830209354}
  6: {Fc: 0.55443978, Fv: 0.2158232532732}
limits:       # interval box
  q: [[-2.792526803190927, 2.792526803190927], [-0.7853981633974483, 3.9269908169872414], [-3.9269908169872414, 0.7853981633974483], [-1.9198621771937625, 2.9670597283903604], [-1.7453292519943295, 1.7453292519943295], [-4.642575810304916, 4.642575810304916]]   # rad
  qd: [[-3.0, 3.0], [-3.0, 3.0], [-3.0, 3.0], [-3.0, 3.0], [-3.0, 3.0], [-3.0, 3.0]]   # rad/s (CHOSEN)
  qdd: [[-10.0, 10.0], [-10.0, 10.0], [-10.0, 10.0], [-10.0, 10.0], [-10.0, 10.0], [-10.0, 10.0]]   # rad/s^2 (CHOSEN)
