"""gfimu_design: requirements for gyro-free (accelerometer-only) inertial measurement units."""
__version__ = "0.1.0"
