"""The ``isoscale`` command line: a thin layer of small command classes over the library."""
