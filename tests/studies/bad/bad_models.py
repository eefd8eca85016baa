"""Models that study files in this folder name, found beside them (no PYTHONPATH needed)."""

from isoscale import get_model, model_factory


@model_factory
def raises():
    raise RuntimeError("this factory always fails")


@model_factory
def not_a_model():
    return "a string"


@model_factory
def with_gain(gain="1"):
    return get_model("planar-3rpr")


def unmarked():
    return get_model("planar-3rpr")
