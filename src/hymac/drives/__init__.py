"""Drives: dc motors (armature circuits) and their controllers."""
