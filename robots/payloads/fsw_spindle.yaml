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
# at 4.7 s).  --poles=-10,-24+24.5j,-24-24.5j (Kv = 58 /s, Kv T lambda <= 0.96 in the whole box)
# hold it: the complex pair makes the position loop underdamped (real poles with this Kv leave the
# cell overdamped, xi 2.1), the real pole is fast enough that the axial force does not creep after a
# load change (-4, -27+-20j: the slow/soft design's step still 1.5 % low 2 s after it, twice the bare arm's), and the linearised cell keeps its
# lightly damped 24 rad/s mode damped (-2.0 /s; -0.5 /s with the joint and workpiece stiffness
# halved), which less damped pairs lose (-20, -19+-51j: +0.16 /s, unstable).  With them tune-cell
# fits Table 5.2 in z (TR -3.0 %, xi -1.4 %; x, y: TR within 10 %, xi 23 % low):
#   fswgen tune-cell --payload robots/payloads/fsw_spindle.yaml --poles=-10,-24+24.5j,-24-24.5j \
#       --displacement robots/displacements/kr500_2mt.yaml --out kr500_spindle_tuned.yaml
# With the spindle the deflection compensation needs simulate --compensation-bandwidth 10.
payload:
  frame: 6
  mass: 390.0
  com: [0, 0, -0.25]
  inertia: [12.025, 12.025, 7.8, 0, 0, 0]   # about the com: m(3r^2 + L^2)/12, m(3r^2 + L^2)/12, m r^2/2
