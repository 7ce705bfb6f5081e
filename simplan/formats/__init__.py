"""The multi-agent path-finding community's file formats, in and out.

- `movingai`: MovingAI benchmark `.map` grids and `.scen` task lists (read and write).
- `gridworld`: a grid map as a simplan Scenario (blocked cells merged into exact boxes, border walls,
  cell centres in metres) and the frame that converts cells ↔ metres.
- `solution`: grid solutions (one cell per agent per step) as text, CSV or YAML → Plan, and back.
- `departure`: where a physical execution departs from the grid solution's timing.

Axis convention everywhere: a cell is (x, y) = (column, row) as in MovingAI files, row 0 is the
map's first (top) line. In metres x points east (growing with the column) and y points NORTH, i.e.
UP the page: row 0 has the largest y, so a top-down picture looks like the map file.
"""
