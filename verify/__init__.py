"""The trusted base: certified arithmetic, solvers and claim checkers over Arb balls (python-flint).

Verdicts and enclosures come only from here; floats appear only as hints that a ball test confirms.
"""
