"""Untrusted heuristics: fast floating-point searchers whose candidates verify/ then proves or refutes."""
