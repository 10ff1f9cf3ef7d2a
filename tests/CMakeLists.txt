# Numerical regression tests. Each asserts numbers that can fail.
