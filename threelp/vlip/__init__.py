"""Seed 002: the (variable-length) 3D linear inverted pendulum, HZD and Poincaré analysis."""
