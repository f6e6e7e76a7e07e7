# Karpouzian & Librescu, Fig. 2
# Goland wing (GW) of configs/goland.yaml, equivalent plate H* = 0.2, nu = 0.3, K^2 = 1.
title: "Fig. 2: flutter speed vs transverse shear, unswept GW (AR = 6.67), FW and WR"
base: ../goland.yaml
sweep:
  - {param: R, values: "0:150:16"}
  - {param: warping, values: "free,restrained"}
plot:
  y: lambda_F
  curves: warping
  labels: {free: FW (free warping), restrained: WR (warping restraint)}
