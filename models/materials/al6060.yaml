# Cutting coefficients for the paper's Al6060 block.
#
# STAND-IN: no published mechanistic coefficients for Al6060 were at hand.
# These are the values for Al6082-T6, a close 6xxx-series alloy (Mg-Si,
# similar hardness class), from a review of cutting-force coefficients
# (Chinese Journal of Mechanical Engineering, 2021, Table 5).  Replace them
# with identified values for the real stock when available.
#
# Units: cutting coefficients K?c in N/mm^2, edge coefficients K?e in N/mm
# (flexmill converts to SI on reading).  t tangential, r radial, a axial.
name: Al6060 (stand-in, Al6082-T6 coefficients)
stand_in: true
source: "Al6082-T6, CJME 2021 review of milling force coefficients, Table 5"
Ktc: 631
Krc: 99
Kac: 273
Kte: 13
Kre: 10
Kae: 2.8
# edge coefficients per unit axial length dz (not per edge length ds)
edge_per: dz
