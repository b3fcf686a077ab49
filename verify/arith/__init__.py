"""Certified and exact arithmetic: exact numbers and their grammar, rational boxes, polynomial systems and
their Arb evaluation, precision and rounding mode, towers of quadratic extensions, the vectorised
outward-rounded float64 interval engine. Imports nothing of kinecert but verify.errors and the
certificate serialiser."""
