"""Run outputs: atomic writers for summaries, trajectories and events."""
