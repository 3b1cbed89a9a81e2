"""Tests of threelp.vlip (seed 002: the (V)LIP, HZD, Poincaré maps, stability maps)."""
