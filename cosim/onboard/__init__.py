"""The cybercar's embedded software: it sees only measurement messages, the path sent by
central management and its own GIS pole database, and answers with actuator commands.

Nothing here imports the world (SUMO, the true vehicle state, the true pole positions).
"""
