"""``python -m isoscale`` runs the command line, as the ``isoscale`` console script does."""

import sys

from _isoscale_entry import main

sys.exit(main())
