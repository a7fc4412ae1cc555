"""A discus training-session generator written blind, from a physical description of a real
session (README.md beside this file), for judging a throw detector it has never seen.

    from moladis_bench.sessions.blind import generate_session
    session = generate_session(seed=3, minutes=20, throws=10, hand="left")
    session.write("out/")          # session.csv (capture CSV columns) + truth.json
"""

from .session import Session, generate_session

__all__ = ["Session", "generate_session"]
