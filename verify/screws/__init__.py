"""Screw systems: twists and wrenches in Pluecker coordinates, exact linear algebra over Q(sqrt m1, ...),
the c-xi type of Kong & Gosselin, and the claims of format kinecert.mechanism/1 (docs/mechanisms.md)."""
