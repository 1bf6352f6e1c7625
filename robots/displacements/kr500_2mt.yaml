# The KR500-2MT's measured displacement model Zd -> Zc (thesis Table 5.2, §5.4): second-order
# process models G_R(s) = Kdis / (1 + 2 xi TR s + TR^2 s^2) (eq. 5.26) fitted to the real robot's
# responses to 2 mm steps of the RSI tool-position correction in x, y and z. K. Wang,
# Modelisation d'un robot manipulateur en vue de la commande robuste en force utilise en soudage
# FSW, Arts et Metiers ParisTech, 2016, Table 5.2. The real position loop is about four times
# slower than the simulated cell's (TR 0.095 s against 0.023 s): design on this model for a real
# KR500 (fswgen design-force --displacement robots/displacements/kr500_2mt.yaml).
format: fswgen-displacement/1
source: thesis Table 5.2 (measured on the KR500-2MT)
z: {Kdis: 0.9876, TR: 0.0952, xi: 0.6811}
y: {Kdis: 0.9890, TR: 0.0916, xi: 0.7109}
x: {Kdis: 0.9888, TR: 0.0954, xi: 0.6921}
