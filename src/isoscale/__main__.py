"""``python -m isoscale`` runs the command line."""

import sys

try:
    from .cli.main import main
except KeyboardInterrupt:  # Ctrl-C while the command line is imported: no traceback
    print("isoscale: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
