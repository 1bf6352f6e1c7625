# The FSW spindle head of the thesis' cell (spindle, its motor and housing, the tool holder) as a
# payload on the KR500-2MT's flange:  fswgen <command> --payload robots/payloads/fsw_spindle.yaml
#
# CHOSEN: the thesis gives neither the spindle's mass nor its inertia.  A solid cylinder of radius
# 0.2 m and length 0.5 m on the flange axis, its centre of mass 0.25 m beyond the flange (z6 =
# -0.25 m; the tool tip is at -0.387 m).  The mass is the one that gives M44 the span of the
# thesis' interval [76.0, 195.3] kg*m^2 (eq. 3.34: 119.3 kg*m^2 as q5 spans its range): 390 kg,
# within the KR500's 500 kg rating.  What each figure comes to (docs/robot-data.md, "The FSW
# spindle"): M44 [11.8, 131.0] kg*m^2 (span 119.2; the thesis' lower bound would need 64 kg*m^2
# more inertia about the flange axis than any 390 kg spindle has); MRz along the linear seam
# 639-642 kg (Fig. 5.3: 1400-1700 kg, which no rigid payload within the rating reaches: a rigid
# payload adds its mass).
#
# The simulated cell needs other cascade poles with it: the 0.5 ms velocity loop feeds back
# Me(qd) (eq. 5.74) and diverges near Kv T lambda = 2, lambda the largest eigenvalue of
# (N^T Ia N)^-1 Me(q); with the spindle lambda reaches 32.9 in the box (the bare arm 11.4), so with
# the default poles (-15, -50, -80), Kv = 145 /s, the cell diverges (the identification trajectory
# at 4.7 s).  --poles=-20,-19+51j,-19-51j (Kv = 58 /s, Kv T lambda <= 0.96 in the whole box; the
# complex pair makes the position loop underdamped; no real pole slower than the bare arm's 15 rad/s,
# since a slow one, e.g. -4, makes the axial force creep after a load change) hold it, and with
# them tune-cell fits Table 5.2 (z: TR -0.3 %, xi +0.5 %; x, y within 7 %; real poles with this Kv
# leave the cell overdamped, xi 2.1):
#   fswgen tune-cell --payload robots/payloads/fsw_spindle.yaml --poles=-20,-19+51j,-19-51j \
#       --displacement robots/displacements/kr500_2mt.yaml --out kr500_spindle_tuned.yaml
payload:
  frame: 6
  mass: 390.0
  com: [0, 0, -0.25]
  inertia: [12.025, 12.025, 7.8, 0, 0, 0]   # about the com: m(3r^2 + L^2)/12, m(3r^2 + L^2)/12, m r^2/2
