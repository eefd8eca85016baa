"""Numerical kernels: scaling matrices, extreme singular values, isotropy."""
