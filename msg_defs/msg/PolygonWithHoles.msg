# A simple polygon with holes in the world frame (map), in m.
# Outer ring counter-clockwise, holes clockwise (shapely's orient(polygon, 1.0)).
Ring outer
Ring[] holes
