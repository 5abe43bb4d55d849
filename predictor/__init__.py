"""ProMP intention prediction: learn, recognise, time modulation, condition, online."""

__version__ = "0.1.0"
