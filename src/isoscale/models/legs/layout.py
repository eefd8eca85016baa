"""Where the ``legs`` kernel finds each value in its options array (shared by the model and the kernel).

``options = [n_given, symmetry, m, rows[0..m), records...]``: ``rows`` are the task's rows
(indices into ``[f_x f_y f_z tau_x tau_y tau_z]``, in task order), then one record of
:data:`RECORD` floats per given leg. An entry is three floats ``(column, factor, offset)``: the
value ``offset + factor * design[column]``, or ``offset`` where the column is -1. A point is a
flag (1: polar ``radius, angle (deg), z``) and three entries.
"""

KIND = 0  # 0 a rod, 1 a crank, 2 a slider
BRANCH = 1  # +1 "out" or "+", -1 "in" or "-"
BASE = 2  # a point: flag, then 3 entries
PLATFORM = 12
VECTOR = 22  # the crank's unit axis or the slider's unit direction
ZERO = 25  # a unit vector normal to the axis, and
SIDE = 28  # the axis x ZERO: the plane the crank turns in
CRANK = 31
ROD = 34
LOWER = 37  # the actuator coordinate's limits (a slider's stroke, a rod's length)
UPPER = 40
RECORD = 43
HEADER = 3

ROD_LEG, CRANK_LEG, SLIDER_LEG = 0, 1, 2
