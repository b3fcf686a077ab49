"""The planar-linkage domain (format kinecert.linkage/1): the bar-and-joint model, the dyad construction,
the exact straight-line prover, certified deviation bounds, symbolic families, line inference and the
claim checker. Imports verify.arith, verify.solve and the claim interface, never another domain."""
