# Karpouzian & Librescu, Fig. 4
# Goland wing (GW) of configs/goland.yaml, equivalent plate H* = 0.2, nu = 0.3, K^2 = 1.
title: "Fig. 4: effect of aspect ratio on flutter speed, unswept GW, chord fixed, FW"
base: ../goland.yaml
sweep:
  - {param: AR, values: "4:14:11"}
  - {param: R, values: "0,50,100"}
plot:
  y: flutter_speed
  curves: R
  legend_title: "R = E/G'"
