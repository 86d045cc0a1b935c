"""Gradescope: the autograder zip (``build``), its configuration (``config``), and the grading inside it (``autograder``)."""
