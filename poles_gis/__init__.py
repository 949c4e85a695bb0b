"""poles_gis: reflective-pole layouts along roads, their coverage, and the GIS pole database."""
