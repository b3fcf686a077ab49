"""kinecert: certified interval arithmetic that proves or refutes claims about mechanism designs."""

__version__ = "0.1.0"
__all__ = ["__version__"]
