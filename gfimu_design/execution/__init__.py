"""Where the tasks of a big sweep or verification run: local processes or a Dask cluster.

The layers below take any object with ``map(func, items)`` (or none: then the tasks run in
this process); this layer provides the ones that run elsewhere.
"""
