# Cutting coefficients of Al7075-T6.
#
# The set widely attributed to the worked example of Altintas,
# Manufacturing Automation (helical end mill, Al7075-T6), as quoted in many
# papers; identified by orthogonal-to-oblique transformation.
#
# Units: cutting coefficients K?c in N/mm^2, edge coefficients K?e in N/mm
# (flexmill converts to SI on reading).  t tangential, r radial, a axial.
name: Al7075-T6
stand_in: false
source: "Altintas, Manufacturing Automation (2nd ed.), ch. 2 example, as widely quoted"
Ktc: 796
Krc: 168.8
Kac: 222
Kte: 27.7
Kre: 30.8
Kae: 1.4
# edge coefficients per unit axial length dz (not per edge length ds)
edge_per: dz
