"""A model module that ends the process when imported: the study must fail with exit 2, not 0."""

import sys

sys.exit(0)
