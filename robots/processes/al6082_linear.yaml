# A linear axial-force model (eq. 4.30) with the stiffness and damping of eq. 4.52 linearised at
# 9 kN (dp = 2.3 mm): Ke = alpha*Fz/dp, fe = Fz*beta, and the offset C that makes Fz(2.3 mm) = 9 kN.
model: linear
Ke: 3.4e6           # N/m
fe: 3.8e6           # N s/m
C: 1170.0           # N
surface:
  z0: start
spindle:
  rpm: 1100
  amplitude: 1250.0 # N: Az at Fz0 = 9000 N, thesis §5.7 (Fig. 5.27-5.28)
force_scale: 20000
