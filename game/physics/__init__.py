"""The headless simulation: chunk queries, sphere and ray tests against the track's triangles,
the car, the race rules and the autopilot. Pure numpy: no pygame, no OpenGL, no esper."""
