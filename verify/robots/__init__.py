"""The planar parallel robot domain (format kinecert.robot/1): the model of Bamberger, Shoham & Wolf and
its claim checker. Imports verify.arith, verify.solve and the claim interface, never another domain."""
