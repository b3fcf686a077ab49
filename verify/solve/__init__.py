"""Solvers and proof engines over verify.arith: Krawczyk, branch-and-prune, parametric branches, exclusion,
range bounds, connectivity, identities, exact rank, float hints, and the certificate builders of their
results (proofs, composite). Imports verify.arith (and verify.errors), never a domain."""
