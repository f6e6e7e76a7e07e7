# Karpouzian & Librescu, Fig. 10
# Goland wing (GW) of configs/goland.yaml, equivalent plate H* = 0.2, nu = 0.3, K^2 = 1.
title: "Fig. 10: effect of pitch-axis position on flutter speed parameter, GW, sweep -30 deg, FW"
base: ../goland.yaml
set:
  geometry.sweep: -30
sweep:
  - {param: x0, values: "-0.5:0.2:15"}
  - {param: R, values: "0,50,100"}
plot:
  y: lambda_F
  curves: R
  legend_title: "R = E/G'"
