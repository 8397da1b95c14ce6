"""A fake YADE for tests: an interpreter stand-in that writes valid result files.

``fake_yade.py`` is run in place of Debian's python3.11 (through a wrapper that
execs the venv's python on it); ``formulas.py`` holds the known macro formulas its
results obey, so fits can be tested against known coefficients.
"""
