# An 18 x 12 m warehouse floor as Nav2's map_server reads it (and map_saver
# writes it): 5 cm per pixel, 254 free, 0 occupied, 205 unknown (a corner
# at the top right never mapped). Walls round the hall, two shelf rows 8 m
# long with 3.0-3.2 m aisles, a pillar and a short slanted wall.
image: warehouse_floor.pgm
mode: trinary
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.25
