"""`make bench`: what slt's runs cost in time, measured with the real runner (see run.py)."""
