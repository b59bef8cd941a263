"""Collision types and query categories of the world's shapes, and the filters that pick
them out of a query.

Every solid carries a pymunk collision type (which `Space.on_collision` handlers see
it: contacts.py) and a `ShapeFilter` category bit (which queries see it: queries.py,
tunnelling.py). The filters are also kept as Chipmunk structs, converted once, for the
direct calls of chipmunk.py.
"""

from __future__ import annotations

import pymunk

from pathfollow.sim.chipmunk import shape_filter

# Collision types, one per kind of body.
WALL, OBSTACLE, FOLLOWER, PLAYER = 1, 2, 3, 4
# Query categories. The player shares the followers' category: no query looks for either.
CAT_WALL, CAT_OBSTACLE, CAT_FOLLOWER = 0b001, 0b010, 0b100
CAT_QUERY = 0b1000  # the category of clearance queries
SOLID_FILTER = pymunk.ShapeFilter(mask=CAT_WALL | CAT_OBSTACLE)
WALL_FILTER = pymunk.ShapeFilter(mask=CAT_WALL)
OBSTACLE_FILTER = pymunk.ShapeFilter(mask=CAT_OBSTACLE)
SOLID_STRUCT = shape_filter(SOLID_FILTER)  # the same filters as Chipmunk structs
WALL_STRUCT = shape_filter(WALL_FILTER)
