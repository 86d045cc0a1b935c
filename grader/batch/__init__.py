"""Many submissions: ``run`` finds them and writes each result once; they are graded by ``local``
(in turn, or a pool of workers) or ``cluster`` (Dask), each through ``jobs``; ``command`` is ``jgrade grade``."""
