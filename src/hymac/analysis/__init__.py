"""Inverse analysis: crank motion, torques, the split into inputs, servo requirements."""
