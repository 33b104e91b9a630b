%
(jobs/face-milling.yaml's pass as a G-code program: with)
(  path: {start: [0, -8, 10], gcode: face-milling.nc})
(it cuts exactly as the inline move does)
G21 G90 G17
S11250 M3
G0 X0 Y-8 Z-2          ; down beside the block, 3 mm clear of it
G1 Y108 F2925          ; 0.13 mm/tooth * 2 teeth * 11250 rpm = 2925 mm/min
G0 Z10
M5
%
