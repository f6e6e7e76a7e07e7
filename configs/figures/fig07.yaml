# Karpouzian & Librescu, Fig. 7
# Goland wing (GW) of configs/goland.yaml, equivalent plate H* = 0.2, nu = 0.3, K^2 = 1.
title: "Fig. 7: effect of sweep on flutter frequency parameter, GW, R = 50, FW and WR"
base: ../goland.yaml
set:
  structure.shear.R: 50
sweep:
  - {param: sweep, values: "-45:45:19"}
  - {param: warping, values: "free,restrained"}
plot:
  y: Omega_F
  curves: warping
  labels: {free: FW (free warping), restrained: WR (warping restraint)}
