#!/usr/bin/env python3
"""Writes simulator/maps/large/office_100x60.txt: a 20 m x 12 m office of 100 x 60 cells (0.2 m),
for the robot-count experiment (a map of 80 x 50 cells or more). Two corridors cross in
the middle; 16 rooms open onto them through 0.6 m doors; tables stand in some rooms. Deterministic:
the same file every run (no randomness). Usage: make_office.py [OUT]"""
import sys

W, H = 100, 60
grid = [["." for _ in range(W)] for _ in range(H)]


def wall(x0, y0, x1, y1):
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            grid[y][x] = "#"


def free(x0, y0, x1, y1):
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            grid[y][x] = "."


# Outer walls.
wall(0, 0, W - 1, 0)
wall(0, H - 1, W - 1, H - 1)
wall(0, 0, 0, H - 1)
wall(W - 1, 0, W - 1, H - 1)
# Corridors: rows 27..32 across, columns 47..52 down; walls along them, with doors cut later.
cy0, cy1, cx0, cx1 = 27, 32, 47, 52
wall(1, cy0 - 1, W - 2, cy0 - 1)
wall(1, cy1 + 1, W - 2, cy1 + 1)
wall(cx0 - 1, 1, cx0 - 1, H - 2)
wall(cx1 + 1, 1, cx1 + 1, H - 2)
free(1, cy0, W - 2, cy1)
free(cx0, 1, cx1, H - 2)
# Rooms: each quadrant split into 4 rooms (2 x 2) by walls, each with a door onto a corridor.
quadrants = [(1, 1, cx0 - 2, cy0 - 2, "up"), (cx1 + 2, 1, W - 2, cy0 - 2, "up"),
             (1, cy1 + 2, cx0 - 2, H - 2, "down"), (cx1 + 2, cy1 + 2, W - 2, H - 2, "down")]
for qi, (x0, y0, x1, y1, side) in enumerate(quadrants):
    xm = (x0 + x1) // 2
    ym = (y0 + y1) // 2
    wall(xm, y0, xm, y1)
    wall(x0, ym, x1, ym)
    rooms = [(x0, y0, xm - 1, ym - 1), (xm + 1, y0, x1, ym - 1), (x0, ym + 1, xm - 1, y1), (xm + 1, ym + 1, x1, y1)]
    for ri, (rx0, ry0, rx1, ry1) in enumerate(rooms):
        near_corridor_row = ry1 + 1 if side == "up" else ry0 - 1
        if near_corridor_row in (cy0 - 1, cy1 + 1):
            # A door onto the horizontal corridor.
            dx = (rx0 + rx1) // 2
            free(dx - 1, near_corridor_row, dx + 1, near_corridor_row)
        else:
            # Inner rooms open onto the room in front of them (then through its door).
            door_row = ym
            dx = (rx0 + rx1) // 2 + (3 if ri % 2 == 0 else -3)
            free(dx - 1, door_row, dx + 1, door_row)
        # A door onto the vertical corridor for the rooms beside it.
        if rx1 + 1 == cx0 - 1 or rx0 - 1 == cx1 + 1:
            col = rx1 + 1 if rx1 + 1 == cx0 - 1 else rx0 - 1
            dy = (ry0 + ry1) // 2
            free(col, dy - 1, col, dy + 1)
        # A table in every other room (2 x 3 cells, away from the doors).
        if (qi + ri) % 2 == 0:
            tx, ty = rx0 + 3, ry0 + 3
            wall(tx, ty, tx + 2, ty + 1)

out = sys.argv[1] if len(sys.argv) > 1 else "simulator/maps/large/office_100x60.txt"
with open(out, "w") as f:
    for row in grid:
        f.write("".join(row) + "\n")
