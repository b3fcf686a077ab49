"""``kinecert plot``: one module per domain (linkages, robots), drawn with matplotlib (imported lazily)."""
