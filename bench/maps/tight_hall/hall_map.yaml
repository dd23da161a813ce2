# A 6.4 x 4 m hall as map_server writes it (10 cm pixels): walls round it
# and a 0.8 x 1 m box in its middle. A layout the system fails on
# (bench/maps/README.md).
image: "hall.pgm"
mode: "trinary"
resolution: 0.1
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
