"""MOLADIS: discus throw capture, kinematics and coaching server."""

__version__ = "0.1.0"
