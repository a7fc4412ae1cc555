"""Our own session generator (tuning set for the detector); see session.py."""

from .session import OwnSession, generate_session

__all__ = ["OwnSession", "generate_session"]
