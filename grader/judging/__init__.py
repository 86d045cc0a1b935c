"""Judging, in the grader's process: the hidden cases planned (``cases``), what a kernel sent decoded
through a whitelist (``codec``), compared and named (``verdicts``), costly values under a bound (``bounded``)."""
