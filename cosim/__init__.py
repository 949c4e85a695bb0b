"""cosim: co-simulation of automated urban vehicles (cybercars) with Eclipse SUMO."""

__version__ = "0.1.0"
