"""aeroflut."""
