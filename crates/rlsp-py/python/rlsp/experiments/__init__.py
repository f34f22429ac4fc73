"""The experiments that run through the Python package (``rlsp reproduce
minigrid``, ``rlsp reproduce nonlinear``): each a module with a ``main``
(``python -m rlsp.experiments.<name> --out DIR``)."""
