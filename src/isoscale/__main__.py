"""``python -m isoscale`` runs the command line, as the ``isoscale`` console script does."""

from _isoscale_entry import run

run()
