"""Side panels of the web app (VLIP/HZD, analysis)."""
