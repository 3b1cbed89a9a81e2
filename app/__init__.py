"""walk3lp web app (viser)."""
