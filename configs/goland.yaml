# The Goland wing (Goland 1945; Goland & Luke 1948): unswept, metallic, classical beam.
# Exact strip-theory flutter: 136.95 m/s, 70.02 rad/s. All values SI.
name: Goland wing
geometry:
  semispan: 6.096          # m, l, along the reference axis
  chord: 1.8288            # m, c, normal to the reference axis
  sweep: 0.0               # deg, positive aft
  elastic_axis: -0.34      # a = x0/b, semichords aft of midchord (33 % chord)
structure:
  warping: free            # free (FW, St Venant) | restrained (WR)
  beam:
    EI: 9.77e6             # N m^2
    GJ: 0.987e6            # N m^2
    EGamma: null           # N m^4, warping stiffness; null means EI c^2/12
  shear:                   # absent or R: 0 means rigid in transverse shear
    R: 0.0                 # E/G' [-]
    thickness_ratio: 0.2   # H* = H/b [-]
    poisson: 0.3           # nu [-]
    kappa2: 1.0            # K^2 [-], shear correction
inertia:
  mass: 35.71              # kg/m
  cg_offset: 0.2           # x_alpha, centre of mass aft of the elastic axis, semichords
  pitch_inertia: 8.64      # kg m, I_alpha per unit span about the elastic axis
flow:
  density: 1.225           # kg/m^3
