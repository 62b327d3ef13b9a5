"""quickhull-lab."""
