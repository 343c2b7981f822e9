"""STriDER, the three-legged robot, as a 3-SRRR in-parallel manipulator: inverse and forward
displacement, Pinocchio tripod constraints, stability."""
