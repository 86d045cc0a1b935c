"""Kept for old imports only: the wire format and its ``encode`` live in ``exercises/wire.py``."""

from exercises.wire import encode

__all__ = ["encode"]
