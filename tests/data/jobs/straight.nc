%
(straight.yaml's pass: down milling along +y, a_e 5, a_p 2)
G21 G90 G17
S11250 M3
G0 X0 Y-6 Z-2        ; rapid down beside the block
G1 Y36 F2925         ; 0.13 mm/tooth * 2 teeth * 11250 rpm
G0 Z10
M5
%
