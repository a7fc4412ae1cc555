"""MOLADIS server: FastAPI app storing athletes, squads, sessions and throws."""

__version__ = "0.1.0"
