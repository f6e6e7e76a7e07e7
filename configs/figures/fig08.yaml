# Karpouzian & Librescu, Fig. 8
# Goland wing (GW) of configs/goland.yaml, equivalent plate H* = 0.2, nu = 0.3, K^2 = 1.
title: "Fig. 8: effect of sweep on flutter speed parameter, classical (R = 0) and shear-deformable GW, FW"
base: ../goland.yaml
sweep:
  - {param: sweep, values: "0:45:10"}
  - {param: R, values: "0,50,100"}
plot:
  y: lambda_F
  curves: R
  legend_title: "R = E/G'"
