"""The car's physics: chunk queries, sphere and ray tests against the track's triangles, the
car itself, how each road surface drives (surfaces) and the autopilot. Pure numpy: no pygame,
no OpenGL, no esper. (The race rules are gforce.race; the simulation that steps both is
gforce.sim.)"""
