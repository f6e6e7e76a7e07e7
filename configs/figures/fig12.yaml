# Karpouzian & Librescu, Fig. 12
# Goland wing (GW) of configs/goland.yaml, equivalent plate H* = 0.2, nu = 0.3, K^2 = 1.
title: "Fig. 12: effect of transverse shear on divergence, forward- (-15 deg) and back-swept (+15 deg) GW, FW and WR"
base: ../goland.yaml
sweep:
  - {param: R, values: "0:150:16"}
  - {param: sweep, values: "-15,15"}
  - {param: warping, values: "free,restrained"}
plot:
  y: lambda_div
  curves: [sweep, warping]
  legend_title: "sweep [deg], warping"
