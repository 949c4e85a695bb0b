"""The world: ground truth (SUMO, vehicle physics, scripted actors) and the sensors."""
