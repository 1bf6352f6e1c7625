# FSW of Al6082 with the COR-12-6 tool on the KR500-2MT (thesis §4.4, Table 4.1): the nonlinear
# axial-force model identified in eq. 4.52, read in SI units (dp in m, dp_rate in m/s), which
# gives Fz = 9 kN at dp = 2.3 mm. Spindle 1100 rpm; the spindle-frequency oscillation amplitude
# (Az) is an estimate (the thesis' Fig. 5.28 spectrum shows a peak at Omega/60, not its size).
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
  amplitude: 150.0  # N (estimate)
  phase: 0.0
force_scale: 20000  # N
