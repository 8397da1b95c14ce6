"""slt: semi-analytical lookup table (SLT) calibration of contact-bond rock models on YADE."""

__version__ = "0.1.0"
