"""The STriDER model: geometry and DH tables, the robot in Pinocchio, its leg chains, body poses, the
closed-loop tripod, the stability criteria and the paper's printed numbers.

The lowest floor of :mod:`stridyn.strider`: every stage above (inverse and forward displacement, the
workspace maps, the paper's checks) reads the robot from here, and nothing here imports them.
"""
