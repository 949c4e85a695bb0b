"""Metrics: truth compared with the plan and with belief, after the fact, from the records."""
