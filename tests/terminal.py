"""A fake terminal for tests of the progress display, and what a terminal shows of its output."""

import io


class Terminal(io.StringIO):
    """A text stream that says it is a terminal (``isatty()``), as stderr is in a shell."""

    def isatty(self):
        return True


def screen(text):
    """The lines a terminal shows after ``text``: a carriage return moves back to the start of
    the line, later characters overwrite earlier ones, a newline starts the next line."""
    lines, line, column = [], [], 0
    for char in text:
        if char == "\r":
            column = 0
        elif char == "\n":
            lines.append("".join(line))
            line, column = [], 0
        else:
            if column < len(line):
                line[column] = char
            else:
                line.append(char)
            column += 1
    lines.append("".join(line))
    return [shown.rstrip() for shown in lines]
