"""The grader: runs a student's notebook in its own kernel and judges the answers outside it."""

__version__ = "0.2.0"
