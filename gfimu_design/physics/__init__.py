"""The paper's physics: the accelerometer array, the reading model (1), the estimator (2),
the motion envelope, the accuracy relations (3)–(7), the installation bound (10) and the
sensor error model.

SI floats and numpy arrays only: no files, no pandas, no solvers. Imports nothing of the
package above :mod:`gfimu_design.errors`.
"""
