"""Proof certificates: the kinecert.certificate/1 format, its canonical bytes, and the independent checker.

``kinecert.certificates.canonical`` (standard library only) serialises and seals documents;
``kinecert.certificates.check`` re-verifies them and imports nothing beyond the standard library,
mpmath and ``canonical``. This package module imports neither, so importing one stays cheap.
"""
