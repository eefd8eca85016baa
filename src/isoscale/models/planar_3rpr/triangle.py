"""The 3-RPR's attachment triangles: the one constant its model, kernel and enclosures share."""

import math

# The paper's 0.866 (120 deg between attachment points). A module of its own so that the kernel
# and the enclosures need not import the model's package (no import circle).
_H = math.sqrt(3.0) / 2.0
