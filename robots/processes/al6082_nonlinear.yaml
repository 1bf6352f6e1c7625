# FSW of Al6082 with the COR-12-6 tool on the KR500-2MT (thesis §4.4, Table 4.1): the nonlinear
# axial-force model identified in eq. 4.52, read in SI units (dp in m, dp_rate in m/s), which
# gives Fz = 9 kN at dp = 2.3 mm. Spindle 1100 rpm; the spindle-frequency oscillation of §5.7:
# Fz = Fz0 + Az sin(wr t + phi_z) with Fz0 = 9000 N, Az = 1250 N, wr = 115.19 rad/s (Fig. 5.27-5.28).
model: nonlinear
A: 1.781e6          # N/m^alpha
alpha: 0.870
beta: 423.1         # s/m
surface:
  z0: start         # contact begins at the trajectory's first point
  amplitude: 0.0    # m
  omega: 0.0        # rad/s
spindle:
  rpm: 1100
  amplitude: 1250.0 # N: Az at Fz0 = 9000 N, thesis §5.7 (Fig. 5.27-5.28)
  phase: 0.0
force_scale: 20000  # N
