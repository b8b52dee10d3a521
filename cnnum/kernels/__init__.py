"""Numerical kernels (numba). Nothing here validates input: the API layer does that.

All jitted code of the package lives here, with its numba settings from :mod:`.config`
only. A module's public kernels are its ``__all__``: the names the rest of the package
uses. Each public kernel ``X`` has a slow, obviously correct numpy twin ``X`` in
``tests/naive.py``, compared with it by a test (tests/test_kernels_twins.py checks all
three rules).
"""
